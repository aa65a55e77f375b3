"""What accuracy costs in the continuum solver: error against a fine reference versus wall time.

One study scene (``STUDY_SCENES``: MK + N1 + dilatancy + layer dilation + exponential base
slip, h_min = 25, from rest to steady state) is solved on a grid x tolerance x method table:

* ``bdf3`` / ``bdf5``: this package's variable-step, variable-order BDF with its order capped
  at 3 or 5 (``numerics.order``; 5 is the default),
* ``ivp``: scipy ``solve_ivp`` BDF on the same P1 discretisation (method of lines, lumped mass
  so that it is an ODE, q = phi_avg projected onto the mass constraint in the right-hand side,
  the analytic tridiagonal Jacobian as a sparse ``jac``), right-hand side from the same compiled
  kernel as ours, so the comparison is of the integrators,
* ``be0.1``: fixed-step backward Euler with the paper's dt = 0.1 and Algorithm 1's exit
  criterion ||v_next - v|| < 1e-5 (the same Newton; a step whose Newton fails is split).

Error: the largest relative deviation of v_avg(t) over the report times and, separately, of the
bulk inertial number at the last report time, from a reference run (800 elements, rtol 1e-8).
Cost: the wall time of the run (best of ``repeats``, for ours and ``ivp`` alike; ``be0.1``
once); ``steps`` counts time steps (right-hand
side evaluations for ``ivp``). A row is on the Pareto front when no
other row of the scene is both cheaper and at least as accurate. Speed-up over ``ivp`` at equal
error (``matched_speedups``): per grid, our wall time at each ivp run's error, read off our
error-against-wall-time front of that grid by log-log interpolation between the two front runs
that bracket it (the cheapest front run when even that one is as accurate; none when no run of
ours is), divided into the ivp run's wall time.

    python -m continuum.accuracy measure --scene steep --out results/accuracy/continuum_steep.csv
    python -m continuum.accuracy figure results/accuracy/continuum_*.csv --out fig.png
    python -m continuum.accuracy speedup results/accuracy/continuum_*.csv [--method bdf5]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.atomic_io import check_output_target, write_csv_atomic
from chuteflow.readers import read_csv_checked
from chuteflow.yaml_text import settings_block

from .choose import choose_cli
from .kernel import E_PHI, J_DIAG, J_LOW, J_RES, J_UP
from .plots_accuracy import figure_continuum
from .scene import Scene, load_scene
from .slip import slip_velocity
from .stepping import Integrator, NewtonFailure, SolverError, bulk_average, layer_average

REPORT_TIMES = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000]
T_FINAL = 10000.0
#: name -> (angle, e_n): a gentle, a steep and a high-I scene
STUDY_SCENES = {"gentle": (24.0, 0.5), "steep": (36.0, 0.5), "high_i": (42.0, 0.1)}
METHODS = ("bdf3", "bdf5", "ivp", "be0.1")
DEFAULT = {"method": "bdf5", "elements": 50, "rtol": 1e-4}  # config/scenes/*.yaml numerics
COLUMNS = ("scene", "angle", "e_n", "method", "elements", "rtol", "wall_s", "error_v_avg",
           "error_I_bulk", "steps", "pareto", "default", "reference")


class BudgetExceeded(RuntimeError):
    """A baseline run took longer than its wall-time budget."""


def study_scene(name: str, elements: int = 50, rtol: float = 1e-4, atol: float | None = None,
                order: int = 5, stop: bool = True, angle: float | None = None,
                effects: dict | None = None) -> Scene:
    """The study scene ``name`` (a key of STUDY_SCENES) at the given numerics; ``angle`` and
    ``effects`` (merged into the study's) vary it (benchmarks/continuum_accuracy_cost.py)."""
    if name not in STUDY_SCENES:
        raise ValueError(f"scene '{name}': allowed {', '.join(STUDY_SCENES)}")
    study_angle, e_n = STUDY_SCENES[name]
    study_effects = {"rheology": "mk", "n1": True, "dilatancy": True, "dilation": True,
                     "slip": {"exponential": {"v_ss": 10.0, "t_s": 50.0}}}
    study_effects.update(effects or {})
    return load_scene({
        "name": f"accuracy_{name}", "angle": study_angle if angle is None else angle,
        "e_n": e_n, "bed": {"h_min": 25}, "effects": study_effects,
        "numerics": {"elements": elements, "rtol": rtol,
                     "atol": rtol * 1e-2 if atol is None else atol, "t_final": T_FINAL,
                     "report_times": REPORT_TIMES, "stop_at_steady": stop, "order": order},
        "outputs": {"progress": False},
    })


def run_bdf(scene: Scene):
    """(v_avg at the report times, bulk I at the last, wall s, steps) of our integrator."""
    start = time.perf_counter()
    result = Integrator(scene).run()
    wall = time.perf_counter() - start
    curve = np.array([layer_average(result.layer, s.v) for s in result.snapshots])
    last = result.snapshots[-1]
    return curve, bulk_average(result.layer, last.state.I), wall, result.steps


def run_ivp(scene: Scene, budget: float = 60.0):
    """The solve_ivp BDF baseline (see the module docstring); None curve when over budget."""
    from scipy.integrate import solve_ivp  # lazy: scipy, only for the solve_ivp baseline
    from scipy.sparse import diags  # lazy: scipy, only for the solve_ivp baseline

    integ = Integrator(scene)
    if integ.kernel is None:
        raise ValueError("the baseline needs a law of the compiled kernel")
    kernel, layer, n = integ.kernel, integ.layer, integ.layer.elements
    m_row = layer.mass_local.sum(axis=2)
    zero = np.zeros(n + 1)
    v = np.zeros(n + 1)
    lumped = np.zeros(n + 1)
    state = {"q": scene.phi_max, "start": time.perf_counter()}

    def evaluate(t, v_free):
        if time.perf_counter() - state["start"] > budget:
            raise BudgetExceeded(f"over {budget:g} s")
        v[0] = slip_velocity(scene.slip, t)
        v[1:] = v_free
        q = integ.project_q(v, state["q"])
        state["q"] = q
        _, _, h = kernel.assemble(v, q, 0.0, zero)
        hphi = h * kernel.E[E_PHI]
        lumped[:] = 0.0
        lumped[:-1] += hphi * m_row[:, 0]
        lumped[1:] += hphi * m_row[:, 1]
        return lumped[1:]

    def rhs(t, v_free):
        m = evaluate(t, v_free)
        return -kernel.J[J_RES] / m

    def jac(t, v_free):
        m = evaluate(t, v_free)
        J = kernel.J
        jm = diags([J[J_LOW, :-1], J[J_DIAG], J[J_UP, :-1]], [-1, 0, 1], shape=(n, n),
                   format="csc")
        return -diags(1.0 / m) @ jm

    state["start"] = time.perf_counter()
    try:
        sol = solve_ivp(rhs, (0.0, T_FINAL), np.zeros(n), method="BDF", t_eval=REPORT_TIMES,
                        rtol=scene.numerics["rtol"], atol=scene.numerics["atol"], jac=jac)
    except BudgetExceeded:
        return None, math.nan, time.perf_counter() - state["start"], 0
    wall = time.perf_counter() - state["start"]
    if not sol.success:
        return None, math.nan, wall, 0
    curve = []
    for k, t in enumerate(sol.t):
        v[0] = slip_velocity(scene.slip, t)
        v[1:] = sol.y[:, k]
        curve.append(layer_average(layer, v))
    q = integ.project_q(v, state["q"])
    kernel.assemble(v, q, 0.0, zero)
    i_bulk = bulk_average(layer, kernel.E[0])
    return np.array(curve), i_bulk, wall, int(sol.nfev)


def run_fixed_be(scene: Scene, dt: float = 0.1, eps: float = 1e-5):
    """Backward Euler with the paper's dt and Algorithm 1's exit ||v_next - v|| < eps."""
    integ = Integrator(scene)
    n = integ.layer.elements + 1
    v = np.zeros(n)
    v[0] = slip_velocity(scene.slip, 0.0)
    q = integ.project_q(v, scene.phi_max)
    t, steps = 0.0, 0
    reports = list(REPORT_TIMES)
    curve = []
    start = time.perf_counter()

    def be_step(v0, q0, t0, step, depth=0):
        try:
            v1, q1, a1 = integ.solve_stage(1.0 / step, -v0 / step, t0 + step, v0, q0)
            return v1, q1, a1, 1
        except NewtonFailure:
            if depth > 8:
                raise
            va, qa, _, na = be_step(v0, q0, t0, 0.5 * step, depth + 1)
            vb, qb, ab, nb = be_step(va, qa, t0 + 0.5 * step, 0.5 * step, depth + 1)
            return vb, qb, ab, na + nb

    a = None
    while reports:
        v_new, q_new, a, taken = be_step(v, q, t, dt)
        steps += taken
        t = round(t + dt, 10)
        done = np.linalg.norm(v_new - v) < eps
        v, q = v_new, q_new
        while reports and (t >= reports[0] - 1e-9 or done):
            curve.append(layer_average(integ.layer, v))
            reports.pop(0)
    wall = time.perf_counter() - start
    return np.array(curve), bulk_average(integ.layer, a.state.I), wall, steps


def relative_error(curve: np.ndarray, reference: np.ndarray) -> float:
    """Largest relative deviation over the report times."""
    return float(np.max(np.abs(curve - reference) / np.abs(reference)))


def reference_run(name: str, elements: int = 800, rtol: float = 1e-8):
    """The fine reference of a study scene: (v_avg curve, bulk I, wall s, which).

    Our BDF (default order) at ``elements`` and ``rtol``; where it cannot finish, solve_ivp on
    the same grid and tolerance (``which`` says so). They differed by 7e-6 at 36 deg while
    our first step from rest went unchecked, which alone moved our reference by 8e-6 at t = 1.
    """
    scene = study_scene(name, elements, rtol, atol=rtol * 1e-2, stop=False)
    try:
        curve, i_bulk, wall, _ = run_bdf(scene)
        return curve, i_bulk, wall, f"bdf{scene.numerics['order']} N={elements} rtol={rtol:g}"
    except SolverError:
        curve, i_bulk, wall, _ = run_ivp(scene, budget=600.0)
        if curve is None:
            raise
        return curve, i_bulk, wall, f"ivp N={elements} rtol={rtol:g}"


def pareto_front(cost: Iterable[float], error: Iterable[float]) -> list[bool]:
    """True where no other point is cheaper (or as cheap) and at least as accurate (strictly
    better in one of the two)."""
    pts = list(zip(cost, error, strict=True))
    out = []
    for i, (c, e) in enumerate(pts):
        if not (math.isfinite(c) and math.isfinite(e)):
            out.append(False)
            continue
        dominated = any(
            j != i and math.isfinite(c2) and math.isfinite(e2) and c2 <= c and e2 <= e
            and (c2 < c or e2 < e)
            for j, (c2, e2) in enumerate(pts))
        out.append(not dominated)
    return out


def measure(name: str, grids: list[int], tols: list[float], methods: list[str],
            repeats: int = 2, ref_elements: int = 800, ref_rtol: float = 1e-8,
            budget: float = 60.0, progress: bool = True,
            be_grids: list[int] | None = None,
            method_tols: dict[str, list[float]] | None = None) -> list[dict]:
    """Every (method, grid, tolerance) of a study scene: one row each (see COLUMNS).

    Grid by grid, every method on a grid before the next grid (so that methods compared on a
    grid see the same load of a shared machine). ``method_tols`` gives a method its own
    tolerances instead of ``tols``. ``be0.1`` (one fixed dt, tens of thousands of steps) runs
    only on ``be_grids`` (default: every grid)."""
    unknown = sorted(set(methods) - set(METHODS))
    if unknown:
        raise ValueError(f"methods {unknown}: allowed {', '.join(METHODS)}")
    ref, ref_i, ref_wall, which = reference_run(name, ref_elements, ref_rtol)
    if progress:
        print(f"[accuracy {name}] reference ({which}): {ref_wall:.2f} s", file=sys.stderr,
              flush=True)
    angle, e_n = STUDY_SCENES[name]
    rows = []
    method_tols = method_tols or {}
    plan = [(n, method) for n in grids for method in methods
            if method != "be0.1" or be_grids is None or n in be_grids]
    for n, method in plan:
        for tol in (method_tols.get(method, tols) if method != "be0.1" else [0.1]):
            best = None
            for _ in range(repeats if method != "be0.1" else 1):
                try:
                    if method == "be0.1":
                        out = run_fixed_be(study_scene(name, n))
                    elif method == "ivp":
                        out = run_ivp(study_scene(name, n, tol), budget)
                    else:
                        out = run_bdf(study_scene(name, n, tol, order=int(method[-1])))
                except (SolverError, NewtonFailure) as err:
                    out = (None, math.nan, math.nan, 0)
                    if progress:
                        print(f"[accuracy {name}] {method} N = {n} rtol {tol:g} failed: "
                              f"{err}", file=sys.stderr, flush=True)
                if best is None or (out[0] is not None and out[2] < best[2]):
                    best = out
                if out[0] is None:
                    break
            curve, i_bulk, wall, steps = best
            ok = curve is not None
            row = {"scene": name, "angle": angle, "e_n": e_n, "method": method,
                   "elements": n, "rtol": tol, "wall_s": wall,
                   "error_v_avg": relative_error(curve, ref) if ok else math.nan,
                   "error_I_bulk": abs(i_bulk - ref_i) / abs(ref_i) if ok else math.nan,
                   "steps": steps, "reference": which,
                   "default": (method == DEFAULT["method"] and n == DEFAULT["elements"]
                               and tol == DEFAULT["rtol"])}
            rows.append(row)
            if progress:
                print(f"[accuracy {name}] {method:6s} N = {n:4d} rtol {tol:7.0e}: error "
                      f"{row['error_v_avg']:.2e} in {wall:.3f} s", file=sys.stderr,
                      flush=True)
    front = pareto_front([r["wall_s"] for r in rows], [r["error_v_avg"] for r in rows])
    for row, on in zip(rows, front, strict=True):
        row["pareto"] = on
    return rows


def write_rows(rows: list[dict], path: Path) -> None:
    """CSV of the study (a run that failed has no error: the row is dropped, and said so)."""

    kept = [r for r in rows if math.isfinite(r["error_v_avg"])]
    for r in rows:
        if r not in kept:
            print(f"[accuracy] {r['method']} N = {r['elements']} rtol {r['rtol']:g}: no result "
                  f"(failed or over budget), not written", file=sys.stderr)
    frame = pd.DataFrame(kept, columns=list(COLUMNS))
    frame["pareto"] = frame["pareto"].astype(int)
    frame["default"] = frame["default"].astype(int)
    write_csv_atomic(frame, path, index=False)


def read_rows(paths: Iterable[str | Path]) -> list[dict]:
    """The rows of study CSVs (``write_rows``), as dicts."""
    frames = [read_csv_checked(p) for p in paths]
    return [dict(r) for f in frames for r in f.to_dict("records")]


def speedups(rows: list[dict], method: str = "bdf5") -> list[tuple]:
    """Per grid: for every ivp run, the cheapest ``method`` run with error <= the ivp run's;
    (elements, ivp rtol, ivp error, ivp wall, our rtol, our error, our wall) or None parts."""
    out = []
    for r in rows:
        if r["method"] != "ivp" or not math.isfinite(r["error_v_avg"]):
            continue
        mine = [m for m in rows if m["method"] == method and m["elements"] == r["elements"]
                and m["error_v_avg"] <= r["error_v_avg"]]
        best = min(mine, key=lambda m: m["wall_s"]) if mine else None
        out.append((r["elements"], r["rtol"], r["error_v_avg"], r["wall_s"],
                    best and best["rtol"], best and best["error_v_avg"],
                    best and best["wall_s"]))
    return out


def wall_at_error(points: list[tuple[float, float]], error: float) -> float | None:
    """Wall time at which the error-against-wall-time front through ``points`` ((wall, error)
    pairs of one method on one grid) reaches ``error``: log-log interpolation between the two
    front points that bracket it, the cheapest point when it is already as accurate, None when
    no point is."""
    if not points:
        return None
    walls = [w for w, _ in points]
    errors = [e for _, e in points]
    front = sorted(p for p, on in zip(points, pareto_front(walls, errors), strict=True) if on)
    if not front or error < front[-1][1]:
        return None
    if error >= front[0][1]:
        return front[0][0]
    for (w0, e0), (w1, e1) in zip(front[:-1], front[1:], strict=True):
        if e1 <= error <= e0:
            if e0 == e1:
                return w0
            s = math.log(error / e0) / math.log(e1 / e0)
            return math.exp(math.log(w0) + s * (math.log(w1) - math.log(w0)))
    return None


def matched_speedups(rows: list[dict], method: str = "bdf5") -> list[dict]:
    """Per scene, grid and ivp run: ``method``'s wall time at the ivp run's error
    (``wall_at_error`` on that scene and grid) and the ratio ivp wall / ours (None when no run
    of ours is as accurate)."""
    out = []
    for r in rows:
        if r["method"] != "ivp" or not math.isfinite(r["error_v_avg"]):
            continue
        pts = [(m["wall_s"], m["error_v_avg"]) for m in rows
               if m["method"] == method and m["scene"] == r["scene"]
               and m["elements"] == r["elements"] and math.isfinite(m["error_v_avg"])]
        ours = wall_at_error(pts, r["error_v_avg"])
        out.append({"scene": r["scene"], "elements": r["elements"], "ivp_rtol": r["rtol"],
                    "ivp_error": r["error_v_avg"], "ivp_wall_s": r["wall_s"],
                    "our_wall_s": ours, "ratio": r["wall_s"] / ours if ours else None})
    return out


def speedup_table(rows: list[dict], method: str = "bdf5") -> str:
    """``matched_speedups`` as text, one line per ivp run, and the smallest ratio per grid."""
    lines = [f"{'scene':7s} {'N':>4s} {'ivp rtol':>8s} {'ivp error':>9s} {'ivp s':>7s} "
             f"{method + ' s':>8s} {'ratio':>6s}"]
    worst: dict[tuple, float] = {}
    for m in matched_speedups(rows, method):
        key = (m["scene"], m["elements"])
        ratio = m["ratio"]
        worst[key] = min(worst.get(key, math.inf), ratio if ratio else 0.0)
        ours = f"{m['our_wall_s']:8.4f}" if m["our_wall_s"] else f"{'-':>8s}"
        lines.append(f"{m['scene']:7s} {m['elements']:4d} {m['ivp_rtol']:8.0e} "
                     f"{m['ivp_error']:9.2e} {m['ivp_wall_s']:7.3f} {ours} "
                     f"{(f'{ratio:6.1f}' if ratio else '  none')}")
    lines.append("smallest ratio per scene and grid: " + ", ".join(
        f"{s} N={n}: " + (f"{r:.1f}x" if r > 0 else "none (an ivp error ours never reached)")
        for (s, n), r in sorted(worst.items())))
    return "\n".join(lines)


SETTINGS_KEYS = {"scenes", "grids", "tols", "method_tols", "methods", "be_grids", "repeats",
                 "reference", "budget_s"}


def read_settings(path: str | Path) -> dict:
    """The ``continuum:`` block of the study's settings file, checked (config/accuracy.yaml)."""
    block = settings_block(path, "continuum", SETTINGS_KEYS)
    for key in ("grids", "be_grids"):
        values = block.get(key, [50])
        if not values or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 1
                                 for n in values):
            raise ValueError(f"{path}: continuum.{key} = {values!r}: integers >= 1 required")
    tols = block.get("tols", [1e-4])
    if not tols or not all(isinstance(t, (int, float)) and 0 < t < 1 for t in tols):
        raise ValueError(f"{path}: continuum.tols = {tols!r}: numbers in (0, 1) required")
    methods = block.get("methods", list(METHODS))
    method_tols = block.get("method_tols") or {}
    if not isinstance(method_tols, dict):
        raise ValueError(f"{path}: continuum.method_tols = {method_tols!r}: a mapping method -> "
                         "tolerances required")
    for method, values in method_tols.items():
        if method not in METHODS or method == "be0.1":
            raise ValueError(f"{path}: continuum.method_tols.{method}: unknown method; allowed "
                             f"{', '.join(m for m in METHODS if m != 'be0.1')}")
        if not values or not all(isinstance(t, (int, float)) and not isinstance(t, bool)
                                 and 0 < t < 1 for t in values):
            raise ValueError(f"{path}: continuum.method_tols.{method} = {values!r}: numbers in "
                             "(0, 1) required")
    bad = sorted(set(methods) - set(METHODS))
    if bad:
        raise ValueError(f"{path}: continuum.methods: {bad} unknown; allowed "
                         f"{', '.join(METHODS)}")
    scenes = block.get("scenes", list(STUDY_SCENES))
    bad = sorted(set(scenes) - set(STUDY_SCENES))
    if bad:
        raise ValueError(f"{path}: continuum.scenes: {bad} unknown; allowed "
                         f"{', '.join(STUDY_SCENES)}")
    ref = block.get("reference", {})
    return {"scenes": scenes, "grids": block.get("grids", [50]), "tols": [float(t) for t in tols],
            "method_tols": {m: [float(t) for t in v] for m, v in method_tols.items()},
            "methods": methods, "be_grids": block.get("be_grids", [50]),
            "repeats": int(block.get("repeats", 2)),
            "ref_elements": int(ref.get("elements", 800)), "ref_rtol": float(ref.get("rtol", 1e-8)),
            "budget": float(block.get("budget_s", 60.0))}


def _measure_cli(args) -> None:
    if args.settings:
        opts = read_settings(args.settings)
        if args.scene not in opts["scenes"]:
            raise ValueError(f"--scene {args.scene} is not in {args.settings}'s scenes")
    else:
        opts = {"grids": args.grids, "tols": args.tols, "methods": args.methods,
                "method_tols": {}, "be_grids": None, "repeats": args.repeats,
                "ref_elements": args.ref_elements, "ref_rtol": args.ref_rtol,
                "budget": args.budget}

    check_output_target(args.out)
    rows = measure(args.scene, opts["grids"], opts["tols"], opts["methods"], opts["repeats"],
                   opts["ref_elements"], opts["ref_rtol"], opts["budget"],
                   be_grids=opts["be_grids"], method_tols=opts["method_tols"])
    write_rows(rows, Path(args.out))
    if {"ivp", DEFAULT["method"]} <= set(opts["methods"]):
        print(speedup_table(rows, DEFAULT["method"]), file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m continuum.accuracy",
                                     description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure", help="one study scene: CSV of error and wall time")
    m.add_argument("--scene", required=True, choices=sorted(STUDY_SCENES))
    m.add_argument("--out", required=True)
    m.add_argument("--settings", help="settings file (config/accuracy.yaml); else the options")
    m.add_argument("--grids", type=int, nargs="+", default=[25, 50, 100, 200, 400])
    m.add_argument("--tols", type=float, nargs="+", default=[1e-3, 1e-4, 1e-5, 1e-6])
    m.add_argument("--methods", nargs="+", default=list(METHODS))
    m.add_argument("--repeats", type=int, default=2)
    m.add_argument("--ref-elements", type=int, default=800)
    m.add_argument("--ref-rtol", type=float, default=1e-8)
    m.add_argument("--budget", type=float, default=60.0, help="wall-time cap of an ivp run")
    f = sub.add_parser("figure", help="error against wall time, Pareto front and default")
    f.add_argument("csv", nargs="+")
    f.add_argument("--out", required=True)
    s = sub.add_parser("speedup", help="solve_ivp's wall time over ours at equal error")
    s.add_argument("csv", nargs="+")
    s.add_argument("--method", choices=("bdf3", "bdf5"), default=DEFAULT["method"])
    c = sub.add_parser("choose", help="the cheapest measured settings reaching a target error")
    c.add_argument("csv", nargs="+", help="accuracy tables (continuum or DEM)")
    c.add_argument("--target", type=float, required=True, help="largest relative error")
    c.add_argument("--quantity", choices=("v_avg", "I_bulk"), default="v_avg")
    c.add_argument("--budget", type=float, default=math.inf,
                   help="largest cost (s: wall for the continuum, core-s for DEM)")
    c.add_argument("--scene", help="only this study scene / DEM case")
    args = parser.parse_args(argv)
    try:
        if args.command == "measure":
            _measure_cli(args)
        elif args.command == "figure":
            figure_continuum(args.csv, args.out)
        elif args.command == "speedup":
            print(speedup_table(read_rows(args.csv), args.method))
        else:
            print(choose_cli(args.csv, args.target, args.quantity, args.budget, args.scene))
    except (ValueError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
