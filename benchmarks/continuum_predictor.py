"""Where Newton starts, side by side: the degree k - 1 extrapolation (k past points, the old
start) against the degree k one (k + 1 points, the default) on the accuracy study's scenes
(continuum/NUMERICS.md, "Where Newton starts"). A benchmark: prints a table.

Per scene, grid and rtol: steps, rejected steps, Newton iterations, the best wall time over
``--rounds`` (the two starts alternating, so both see the same load) and the largest relative
change of v_avg over the report times between the two (the result moves within the
tolerance, not more).

    python benchmarks/continuum_predictor.py [--grids 100 400] [--tols 1e-4 1e-6 2e-7]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from continuum.accuracy import STUDY_SCENES, study_scene
from continuum.stepping import Integrator, layer_average


def run(scene, extra: int):
    """(v_avg at the report times, steps, rejected, Newton iterations, wall s)."""
    integ = Integrator(scene)
    integ.predictor_extra = extra
    start = time.perf_counter()
    result = integ.run()
    wall = time.perf_counter() - start
    curve = np.array([layer_average(result.layer, s.v) for s in result.snapshots])
    return curve, result.steps, result.rejected, result.newton_iterations, wall


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=sorted(STUDY_SCENES))
    parser.add_argument("--grids", type=int, nargs="+", default=[100, 400])
    parser.add_argument("--tols", type=float, nargs="+", default=[1e-4, 1e-6, 2e-7])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    print(f"{'scene':8s} {'N':>4s} {'rtol':>7s}  {'steps old/new':>14s} {'rejected':>9s} "
          f"{'newton old/new':>15s} {'old s':>7s} {'new s':>7s} {'ratio':>6s} {'dv_avg/v':>9s}")
    for name in args.scenes:
        for n in args.grids:
            for tol in args.tols:
                scene = study_scene(name, n, tol)
                best = {0: None, 1: None}
                for _ in range(args.rounds):
                    for extra in (0, 1):
                        out = run(scene, extra)
                        if best[extra] is None or out[4] < best[extra][4]:
                            best[extra] = out
                old, new = best[0], best[1]
                change = float(np.max(np.abs(new[0] - old[0]) / np.abs(old[0])))
                print(f"{name:8s} {n:4d} {tol:7.0e}  {old[1]:6d}/{new[1]:<7d} "
                      f"{old[2]:4d}/{new[2]:<4d} {old[3]:7d}/{new[3]:<7d} {old[4]:7.4f} "
                      f"{new[4]:7.4f} {old[4] / new[4]:5.2f}x {change:9.1e}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
