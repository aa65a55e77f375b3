"""Accuracy against cost of the continuum solver (a benchmark, not a test).

A front end of the accuracy study ``continuum.accuracy`` (its scenes, methods, reference and
error; see that module): every chosen study scene on every grid, our BDF and scipy's
``solve_ivp`` BDF on the same compiled right-hand side, grid by grid so that both see the same
load; then solve_ivp's wall time over ours at equal error per scene and grid (our wall time
read off our error-against-time front at each ivp run's error), and the cost of each effect
(the study scene at 28 deg with effects switched off, default numerics).

    .venv/bin/python benchmarks/continuum_accuracy_cost.py [--scenes steep] [--quick]
        [--csv-dir DIR] [--png PATH]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from continuum.accuracy import (  # noqa: E402
    DEFAULT,
    STUDY_SCENES,
    measure,
    speedup_table,
    study_scene,
    write_rows,
)
from continuum.plots_accuracy import figure_continuum  # noqa: E402
from continuum.stepping import Integrator  # noqa: E402

EFFECT_VARIANTS = [
    ("full: mk+N1+dilatancy+dilation+slip", {}),
    ("no slip", {"slip": "none"}),
    ("no N1", {"n1": False}),
    ("no dilation (h = h_min)", {"dilation": False}),
    ("no dilatancy, no dilation", {"dilatancy": False, "dilation": False}),
    ("linear mu, nothing else", {"rheology": "linear", "n1": False, "dilatancy": False,
                                 "dilation": False, "slip": "none"}),
]


def effects_table(repeats: int = 3) -> str:
    """Wall time, steps and Newton iterations of the study scene at 28 deg per effect variant
    (50 elements, rtol 1e-4, default order; best of ``repeats``)."""
    lines = [f"  {'variant':40s} {'wall s':>8s} {'steps':>6s} {'newton':>7s} {'us/newton':>10s}"]
    for label, effects in EFFECT_VARIANTS:
        scene = study_scene("steep", 50, 1e-4, atol=1e-6, angle=28.0, effects=effects)
        best = None
        for _ in range(repeats):
            start = time.perf_counter()
            result = Integrator(scene).run()
            wall = time.perf_counter() - start
            best = wall if best is None else min(best, wall)
        lines.append(f"  {label:40s} {best:8.3f} {result.steps:6d} "
                     f"{result.newton_iterations:7d} {1e6 * best / result.newton_iterations:10.1f}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=["steep"], choices=sorted(STUDY_SCENES))
    parser.add_argument("--quick", action="store_true", help="grids 25-100, fewer tolerances")
    parser.add_argument("--csv-dir", help="write continuum_<scene>.csv here")
    parser.add_argument("--png", help="error against wall time (the study's figure)")
    args = parser.parse_args()
    grids = [25, 50, 100] if args.quick else [25, 50, 100, 200, 400]
    ivp_tols = [1e-3, 1e-4, 1e-5] if args.quick else [1e-3, 1e-4, 1e-5, 1e-6]
    our_tols = [1e-3, 1e-4, 1e-5, 1e-6] if args.quick else [1e-3, 1e-4, 1e-5, 1e-6, 1e-7]
    rows = []
    for name in args.scenes:
        scene_rows = measure(name, grids, ivp_tols, [DEFAULT["method"], "ivp"], repeats=2,
                             method_tols={DEFAULT["method"]: our_tols})
        rows += scene_rows
        if args.csv_dir:
            write_rows(scene_rows, Path(args.csv_dir) / f"continuum_{name}.csv")
    print(f"\nsolve_ivp's wall time over {DEFAULT['method']}'s at equal error (same grid)")
    print(speedup_table(rows, DEFAULT["method"]))
    if args.png and args.csv_dir:
        figure_continuum([str(Path(args.csv_dir) / f"continuum_{n}.csv") for n in args.scenes],
                         args.png)
        print(f"figure: {args.png}")
    print("\ncost of the effects (28 deg, where every variant has a steady state and is "
          "well-posed;\n50 elements, rtol 1e-4, default order, best of 3)")
    print(effects_table())


if __name__ == "__main__":
    main()
