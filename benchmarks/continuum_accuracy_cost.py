"""Accuracy against cost of the continuum solver (a benchmark, not a test).

Scene: MK + N1 + dilatancy + layer dilation + exponential base slip at 36 deg, e_n = 0.5,
h_min = 25, started from rest and run to its steady state (t ~ 8000). Error: the largest
relative deviation of v_avg(t) over the report times from a fine reference (800 elements,
rtol 1e-8). Methods on the same grid:

* ``bdf3``: this package as configured by default (variable-step BDF of order <= 3, exact
  bordered Jacobian, error control); ``bdf5``: the same with ``numerics.order: 5``,
* ``ivp``: scipy ``solve_ivp`` BDF method of lines (the MATLAB pdepe analogue) on the same P1
  discretisation with the mass lumped (so that it is an ODE), q = phi_avg projected onto the
  mass constraint inside the right-hand side, and the analytic tridiagonal Jacobian as ``jac``
  (a run over its 60 s budget is reported as failed),
* ``be0.1``: fixed-step backward Euler with the paper's dt = 0.1 and Algorithm 1's exit
  criterion ||v_next - v|| < 1e-5 (same Newton solver; a step whose Newton fails is split in
  halves, counted in ``steps``).

Then the cost of each effect: the same run with effects switched off.

    .venv/bin/python benchmarks/continuum_accuracy_cost.py [--quick] [--png PATH]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.sparse import diags

from continuum.fem import assemble
from continuum.scene import load_scene
from continuum.slip import slip_velocity
from continuum.stepping import Integrator, NewtonFailure, layer_average

REPORT_TIMES = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000]
T_FINAL = 10000.0


def make_scene(elements=50, rtol=1e-4, atol=1e-6, stop=True, angle=36, order=3, **effects):
    eff = {"rheology": "mk", "n1": True, "dilatancy": True, "dilation": True,
           "slip": {"exponential": {"v_ss": 10.0, "t_s": 50.0}}}
    eff.update(effects)
    return load_scene({
        "name": f"bench{angle}", "angle": angle, "e_n": 0.5, "bed": {"h_min": 25},
        "effects": eff,
        "numerics": {"elements": elements, "rtol": rtol, "atol": atol, "t_final": T_FINAL,
                     "report_times": REPORT_TIMES, "stop_at_steady": stop, "order": order},
        "outputs": {"progress": False},
    })


def run_bdf(scene):
    start = time.perf_counter()
    result = Integrator(scene).run()
    wall = time.perf_counter() - start
    curve = np.array([layer_average(result.layer, s.v) for s in result.snapshots])
    return curve, wall, {"steps": result.steps, "newton": result.newton_iterations,
                         "steady_t": result.t_steady}


class BudgetExceeded(RuntimeError):
    """A baseline run took longer than its wall-time budget."""


def run_ivp(scene, budget=60.0):
    """solve_ivp BDF baseline on the same mesh: lumped mass (an ODE), q projected onto the mass
    constraint in the right-hand side, and the analytic tridiagonal Jacobian (d(F - b)/dv of
    the weak form, row-scaled by the lumped mass) as a sparse ``jac``."""
    integ = Integrator(scene)
    layer, n = integ.layer, integ.layer.elements
    m_row = layer.mass_local.sum(axis=2)  # (nel, 2) lumped unit mass per element node
    state = {"q": scene.phi_max, "nfev": 0, "start": time.perf_counter()}
    zero = np.zeros(n + 1)

    def evaluate(t, v_free):
        if time.perf_counter() - state["start"] > budget:
            raise BudgetExceeded(f"over {budget:g} s")
        state["nfev"] += 1
        v = np.concatenate(([slip_velocity(scene.slip, t)], v_free))
        q = integ.project_q(v, state["q"])
        state["q"] = q
        a = assemble(layer, integ.closure, integ.geometry, integ.sin, v, q, zero, 0.0, False)
        lumped = np.zeros(n + 1)
        lumped[:-1] += a.h * a.state.phi * m_row[:, 0]
        lumped[1:] += a.h * a.state.phi * m_row[:, 1]
        return a, lumped[1:]

    def rhs(t, v_free):
        a, m = evaluate(t, v_free)
        return -a.residual / m

    def jac(t, v_free):
        a, m = evaluate(t, v_free)
        lower, diag, upper = a.bands[2, :-1], a.bands[1], a.bands[0, 1:]
        jm = diags([lower, diag, upper], [-1, 0, 1], shape=(n, n), format="csr")
        return -diags(1.0 / m) @ jm

    state["start"] = time.perf_counter()
    try:
        sol = solve_ivp(rhs, (0.0, T_FINAL), np.zeros(n), method="BDF", t_eval=REPORT_TIMES,
                        rtol=scene.numerics["rtol"], atol=scene.numerics["atol"], jac=jac)
    except BudgetExceeded as err:
        return None, time.perf_counter() - state["start"], {"failed": str(err)}
    wall = time.perf_counter() - state["start"]
    if not sol.success:
        return None, wall, {"message": sol.message}
    curve = []
    for k, t in enumerate(sol.t):
        v = np.concatenate(([slip_velocity(scene.slip, t)], sol.y[:, k]))
        curve.append(layer_average(layer, v))
    return np.array(curve), wall, {"nfev": state["nfev"], "njev": int(sol.njev),
                                   "nlu": int(sol.nlu)}


def run_fixed_be(scene, dt=0.1, eps=1e-5):
    """Backward Euler with the paper's dt and Algorithm 1's exit ||v_next - v|| < eps."""
    integ = Integrator(scene)
    n = integ.layer.elements + 1
    v = np.zeros(n)
    q = integ.project_q(v, scene.phi_max)
    t, steps = 0.0, 0
    reports = list(REPORT_TIMES)
    curve = []
    start = time.perf_counter()
    def be_step(v0, q0, t0, step, depth=0):
        """One backward-Euler step; where Newton fails, two half steps (counted)."""
        try:
            v1, q1, _ = integ.solve_stage(1.0 / step, -v0 / step, t0 + step, v0, q0)
            return v1, q1, 1
        except NewtonFailure:
            if depth > 8:
                raise
            va, qa, na = be_step(v0, q0, t0, 0.5 * step, depth + 1)
            vb, qb, nb = be_step(va, qa, t0 + 0.5 * step, 0.5 * step, depth + 1)
            return vb, qb, na + nb

    while reports:
        v_new, q_new, taken = be_step(v, q, t, dt)
        steps += taken
        t = round(t + dt, 10)
        done = np.linalg.norm(v_new - v) < eps
        v, q = v_new, q_new
        while reports and (t >= reports[0] - 1e-9 or done):
            curve.append(layer_average(integ.layer, v))
            reports.pop(0)
    wall = time.perf_counter() - start
    return np.array(curve), wall, {"steps": steps, "newton": integ.newton_iterations}


def error(curve, ref):
    return float(np.max(np.abs(curve - ref) / np.abs(ref)))


def best_time(fn, scene, repeats):
    out = None
    for _ in range(repeats):
        res = fn(scene)
        if out is None or res[1] < out[1]:
            out = res
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer grids and tolerances")
    parser.add_argument("--png", default="results/benchmarks/continuum_accuracy_cost.png")
    parser.add_argument("--no-be", action="store_true", help="skip the slow fixed-step run")
    args = parser.parse_args()
    grids = [25, 50, 100] if args.quick else [25, 50, 100, 200, 400]
    tols = [1e-3, 1e-4, 1e-5] if args.quick else [1e-3, 1e-4, 1e-5, 1e-6]

    print("reference: 800 elements, rtol 1e-8, atol 1e-10 ...", flush=True)
    ref, ref_wall, _ = run_bdf(make_scene(800, 1e-8, 1e-10, stop=False))
    print(f"  done in {ref_wall:.2f} s; v_avg at t = {REPORT_TIMES[-1]:g}: {ref[-1]:.6g}\n")

    rows = []
    header = f"{'method':8s} {'N':>4s} {'rtol':>7s} {'error':>9s} {'wall s':>8s}  detail"
    print(header)
    print("-" * len(header))
    for n in grids:
        for tol in tols:
            for name, fn, order in (("bdf3", run_bdf, 3), ("bdf5", run_bdf, 5),
                                    ("ivp", run_ivp, 3)):
                repeats = 1 if name == "ivp" else 2
                scene = make_scene(n, tol, tol * 1e-2, order=order)
                curve, wall, info = best_time(fn, scene, repeats)
                err = error(curve, ref) if curve is not None else math.nan
                rows.append((name, n, tol, err, wall))
                print(f"{name:8s} {n:4d} {tol:7.0e} {err:9.2e} {wall:8.3f}  {info}", flush=True)
    if not args.no_be:
        for n in (50,):
            curve, wall, info = run_fixed_be(make_scene(n))
            err = error(curve, ref)
            rows.append(("be0.1", n, 0.1, err, wall))
            print(f"{'be0.1':8s} {n:4d} {'dt=0.1':>7s} {err:9.2e} {wall:8.3f}  {info}",
                  flush=True)

    for method in ("bdf3", "bdf5"):
        print(f"\nspeed-up at equal or better error (same grid): cheapest {method} run with "
              "error <= the ivp run's error, against that ivp run")
        for name, n, tol, err, wall in rows:
            if name != "ivp" or not math.isfinite(err):
                continue
            mine = [r for r in rows if r[0] == method and r[1] == n and r[3] <= err * 1.0001]
            if mine:
                best = min(mine, key=lambda r: r[4])
                print(f"  N = {n:4d}, ivp rtol {tol:.0e} (error {err:.2e}, {wall:.3f} s) vs "
                      f"{method} rtol {best[2]:.0e} (error {best[3]:.2e}, {best[4]:.3f} s): "
                      f"{wall / best[4]:.1f}x")
            else:
                print(f"  N = {n:4d}, ivp rtol {tol:.0e} (error {err:.2e}): no {method} run "
                      "as accurate")

    print("\ncost of the effects (28 deg, where every variant has a steady state and is "
          "well-posed;\n50 elements, rtol 1e-4, default order, best of 3)")
    variants = [
        ("full: mk+N1+dilatancy+dilation+slip", {}),
        ("no slip", {"slip": "none"}),
        ("no N1", {"n1": False}),
        ("no dilation (h = h_min)", {"dilation": False}),
        ("no dilatancy, no dilation", {"dilatancy": False, "dilation": False}),
        ("linear mu, nothing else", {"rheology": "linear", "n1": False, "dilatancy": False,
                                     "dilation": False, "slip": "none"}),
    ]
    print(f"  {'variant':40s} {'wall s':>8s} {'steps':>6s} {'newton':>7s} {'us/newton':>10s}")
    for label, eff in variants:
        curve, wall, info = best_time(run_bdf, make_scene(50, 1e-4, 1e-6, angle=28, **eff), 3)
        assert curve is not None
        print(f"  {label:40s} {wall:8.3f} {info['steps']:6d} {info['newton']:7d} "
              f"{1e6 * wall / info['newton']:10.1f}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    markers = {"bdf3": "o-", "bdf5": "^-", "ivp": "s--", "be0.1": "k*"}
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(grids)))
    for name in ("bdf3", "bdf5", "ivp"):
        for n, colour in zip(grids, colours, strict=True):
            pts = [(r[4], r[3]) for r in rows if r[0] == name and r[1] == n
                   and math.isfinite(r[3])]
            if pts:
                w, e = zip(*pts, strict=True)
                ax.plot(w, e, markers[name], color=colour, label=f"{name} N={n}")
    for r in rows:
        if r[0] == "be0.1":
            ax.plot(r[4], r[3], markers["be0.1"], ms=12, label=f"backward Euler dt=0.1 N={r[1]}")
    ax.set(xscale="log", yscale="log", xlabel="wall time per run to steady state (s)",
           ylabel="max relative error of v_avg(t) vs reference",
           title="MK+N1+dilation+slip, 36 deg: error against cost")
    ax.axhline(1e-3, color="grey", lw=0.8, ls=":")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.png, dpi=110)
    print(f"\nfigure: {args.png}")


if __name__ == "__main__":
    main()
