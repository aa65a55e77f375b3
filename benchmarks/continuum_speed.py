"""Continuum solver speed, two checkouts side by side on the default scenes (a benchmark).

Every run of ``config/config.yaml``'s ``continuum.runs`` (paper parameters, from rest to steady
state or t_final, as ``python -m continuum run`` does) is timed in a worker process per
checkout, the workers alternating old, new, old, new, ... so both see the same load on a
shared machine; each run's best time over the rounds is kept. Per run: the wall time of
``Integrator(scene).run()`` (construction included, after one warm-up run per process, so the
one-off numba cache load is excluded and reported apart as the first run), steps, Newton
iterations, and the final v_avg and bulk I, whose old/new difference is the change in result.
Then the cost of one Newton iteration at 50 elements: the run's wall time per iteration, and
``Integrator.solve_stage`` (the same public call in both checkouts) on a fixed stage.

    python benchmarks/continuum_speed.py --old ../wt-old [--new .] [--rounds 3]
    (without --old the checkout is timed against itself; runs are paired by label, and a run
    only one checkout's config lists is named and left out)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()


def default_scenes(root: Path):
    """(label, scene) for every run of the checkout's config (its own loader and scenes)."""
    import yaml  # lazy: in the worker: from the checkout it measures

    from continuum.scene import load_scene  # lazy: in the worker: from the checkout it measures

    config = yaml.safe_load((root / "config" / "config.yaml").read_text())
    out = []
    for run in config["continuum"]["runs"]:
        for angle in run["angles"]:
            label = f"{run['scene']} e_n={run['e_n']} {angle}deg"
            scene = load_scene(root / "config" / "scenes" / f"{run['scene']}.yaml",
                               [f"angle={angle}", f"e_n={run['e_n']}", "parameters=paper",
                                "outputs.progress=false"])
            out.append((label, scene))
    return out


def _stage_cost(scene, repeats: int) -> float:
    """us per Newton iteration of ``solve_stage`` on a stage mid-way through the start-up."""
    from continuum.stepping import Integrator  # lazy: in the worker: from the checkout it measures

    warm = Integrator(scene)
    result = warm.run()
    snap = result.snapshots[min(3, len(result.snapshots) - 1)]
    dt = 0.5
    integ = Integrator(scene)
    integ.solve_stage(1.0 / dt, -snap.v / dt, snap.t + dt, snap.v, snap.q)  # its first call
    # loads the compiled stage (a run may not have called it: attempt.py), kept out of the time
    before = integ.newton_iterations
    start = time.perf_counter()
    for _ in range(repeats):
        integ.solve_stage(1.0 / dt, -snap.v / dt, snap.t + dt, snap.v, snap.q)
    wall = time.perf_counter() - start
    return 1e6 * wall / (integ.newton_iterations - before)


def worker(root: Path) -> None:
    import numpy as np  # lazy: in the worker: from the checkout it measures

    from continuum.stepping import (  # lazy: in the worker: from the checkout it measures
        Integrator,
        bulk_average,
        layer_average,
    )

    t0 = time.perf_counter()
    scenes = default_scenes(root)
    first = time.perf_counter()
    Integrator(scenes[0][1]).run()
    first = time.perf_counter() - first
    runs = []
    for label, scene in scenes:
        start = time.perf_counter()
        result = Integrator(scene).run()
        wall = time.perf_counter() - start
        last = result.snapshots[-1]
        runs.append({"label": label, "wall": wall, "steps": result.steps,
                     "newton": result.newton_iterations,
                     "v_avg": layer_average(result.layer, last.v),
                     "I_bulk": bulk_average(result.layer, last.state.I)})
    full = next(s for label, s in scenes if label.startswith("mk_n1 e_n=0.5 36"))
    linear = next(s for label, s in scenes if label.startswith("linear"))
    info = {"runs": runs, "first_run": first, "setup": t0,
            "stage_us_full": _stage_cost(full, 300), "stage_us_linear": _stage_cost(linear, 300),
            "module": str(Path(sys.modules["continuum.stepping"].__file__).parent)}
    assert all(np.isfinite(r["v_avg"]) for r in runs)
    print(json.dumps(info))


def run_worker(root: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(root))
    out = subprocess.run([sys.executable, str(HERE), "--worker", str(root)], env=env,
                         cwd="/tmp", capture_output=True, text=True, check=True)
    info = json.loads(out.stdout.strip().splitlines()[-1])
    if Path(info["module"]).resolve() != (root / "continuum").resolve():
        raise RuntimeError(f"worker for {root} imported {info['module']}")
    return info


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", type=Path, help="checkout of the code to compare against")
    parser.add_argument("--new", type=Path, default=HERE.parent.parent)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker.resolve())
        return
    if args.old is None:  # one checkout only (make bench): its own numbers, compared with itself
        print("no --old checkout given: timing this checkout against itself", file=sys.stderr)
        args.old = args.new
    sides = {"old": args.old.resolve(), "new": args.new.resolve()}
    best: dict[str, dict] = {}
    for k in range(args.rounds):
        for side, root in sides.items():
            info = run_worker(root)
            print(f"round {k + 1} {side}: {sum(r['wall'] for r in info['runs']):.3f} s",
                  flush=True)
            if side not in best:
                best[side] = info
                continue
            kept = best[side]
            for r_kept, r in zip(kept["runs"], info["runs"], strict=True):
                r_kept["wall"] = min(r_kept["wall"], r["wall"])
            for key in ("stage_us_full", "stage_us_linear", "first_run"):
                kept[key] = min(kept[key], info[key])
    old, new = best["old"], best["new"]
    # the checkouts' configs may list different runs: compare the ones both have, by label
    old_runs = {r["label"]: r for r in old["runs"]}
    new_runs = {r["label"]: r for r in new["runs"]}
    for side, mine, other in (("old", old_runs, new_runs), ("new", new_runs, old_runs)):
        alone = [label for label in mine if label not in other]
        if alone:
            print(f"only in {side} (not compared): {', '.join(alone)}")
    pairs = [(old_runs[label], new_runs[label]) for label in new_runs if label in old_runs]
    old["runs"], new["runs"] = [a for a, _ in pairs], [b for _, b in pairs]
    print(f"\n{'run':28s} {'old s':>8s} {'new s':>8s} {'ratio':>6s} {'steps':>11s} "
          f"{'newton':>11s} {'dv_avg/v':>9s} {'dI/I':>9s}")
    worst_v = worst_i = 0.0
    for a, b in pairs:
        dv = abs(b["v_avg"] - a["v_avg"]) / max(abs(a["v_avg"]), 1e-300)
        di = abs(b["I_bulk"] - a["I_bulk"]) / max(abs(a["I_bulk"]), 1e-300)
        worst_v, worst_i = max(worst_v, dv), max(worst_i, di)
        print(f"{a['label']:28s} {a['wall']:8.4f} {b['wall']:8.4f} {a['wall'] / b['wall']:6.1f} "
              f"{a['steps']:5d}/{b['steps']:<5d} {a['newton']:5d}/{b['newton']:<5d} "
              f"{dv:9.1e} {di:9.1e}")
    t_old = sum(r["wall"] for r in old["runs"])
    t_new = sum(r["wall"] for r in new["runs"])
    print(f"{'all ' + str(len(old['runs'])) + ' runs':28s} {t_old:8.3f} {t_new:8.3f} "
          f"{t_old / t_new:6.1f}   largest change: v_avg {worst_v:.1e}, I_bulk {worst_i:.1e}")
    n_old = sum(r["newton"] for r in old["runs"])
    n_new = sum(r["newton"] for r in new["runs"])
    print(f"\nrun wall time per Newton iteration (all runs): old {1e6 * t_old / n_old:.1f} us, "
          f"new {1e6 * t_new / n_new:.1f} us")
    for key, what in (("stage_us_full", "MK + N1 + dilatancy + dilation, 36 deg"),
                      ("stage_us_linear", "linear law, 20 deg")):
        print(f"solve_stage per Newton iteration, 50 elements, {what}: old {old[key]:.1f} us, "
              f"new {new[key]:.1f} us ({old[key] / new[key]:.1f}x)")
    print(f"first run in a fresh process (numba cache load for new): old "
          f"{old['first_run']:.3f} s, new {new['first_run']:.3f} s")


if __name__ == "__main__":
    main()
