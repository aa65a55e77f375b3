"""Cost of one stage assembly and one bordered tridiagonal solve of the compiled kernel (a
benchmark: prints a table).

On each accuracy-study scene (continuum/accuracy.py) the state at t = 20 of a run on N
elements is assembled again and again (``StageKernel.assemble``, the residual and Jacobian
of one implicit stage) and its bordered system solved (``kernel.solve_bordered``); best of 7
repeats. Another checkout is measured by putting it first on the path:

    python benchmarks/kernel_speed.py [--grids 50 400]
    PYTHONPATH=../other-checkout python benchmarks/kernel_speed.py
"""

from __future__ import annotations

import argparse
import timeit

import numpy as np

import continuum
from continuum import accuracy
from continuum.kernel import solve_bordered
from continuum.stepping import Integrator


def kernel_costs(name: str, elements: int, number: int = 2000) -> tuple[float, float]:
    """(us per assembly, us per bordered solve) at the scene's state at t = 20."""
    saved = list(accuracy.REPORT_TIMES)
    accuracy.REPORT_TIMES[:] = [20.0]
    try:
        integ = Integrator(accuracy.study_scene(name, elements, 1e-6))
        snap = integ.run().snapshots[-1]
    finally:
        accuracy.REPORT_TIMES[:] = saved
    kernel = integ.kernel
    known = np.zeros(elements + 1)
    v, q = snap.v.copy(), float(snap.q)

    def assemble():
        kernel.assemble(v, q, 100.0, known)

    assemble()
    W, dv = np.zeros_like(kernel.J), np.zeros(elements)

    def solve():
        solve_bordered(kernel.J, 0.1, 1.0, True, W, dv)

    solve()
    per = [min(timeit.repeat(f, number=number, repeat=7)) / number * 1e6
           for f in (assemble, solve)]
    return per[0], per[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[50, 400])
    args = parser.parse_args(argv)
    print(f"checkout: {continuum.__file__.rsplit('/continuum/', 1)[0]}")
    print(f"{'scene':8s} {'N':>4s} {'assembly us':>12s} {'solve us':>9s}")
    for name in sorted(accuracy.STUDY_SCENES):
        for n in args.grids:
            a, s = kernel_costs(name, n)
            print(f"{name:8s} {n:4d} {a:12.2f} {s:9.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
