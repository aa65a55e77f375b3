"""Do the error bars mean what they say? Coverage of 1- and 2-sigma intervals, and the steady
test's false-alarm rate and power, on synthetic series with known answers.

Prints three tables:

* means of AR(1) series (statistical inefficiency g = (1 + phi) / (1 - phi)), with and
  without a slow trend: how often the interval mean +- k sigma covers the true mean, for
  the correlation-time error (analysis/uncertainty.py, pymbar), the naive s / sqrt(n), and
  the block error of 20-unit blocks (the earlier steady test's blocks), nominal 68.3 % / 95.4 %;
* few independent windows (normal values): the Student-factor window error against
  s / sqrt(n);
* the steady test (analysis.series.detect_steady) on stationary cases (false alarms, nominal at
  most alpha = 5 %) and on cases that approach their steady value exponentially (how often
  called steady, and then how often the steady mean covers the asymptote within 2 sigma).

    .venv/bin/python benchmarks/error_coverage.py [--trials 400] [--seed 1]

A coverage fraction measured over N trials has a sampling error sqrt(p (1 - p) / N): 2.3 %
at 68 % and N = 400.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.signal import lfilter

from analysis import series, uncertainty

DT = 0.1  # sampling interval of the dense DEM series


def ar1(rng: np.random.Generator, phi: float, n: int) -> np.ndarray:
    start = rng.normal(0.0, 1.0 / math.sqrt(1.0 - phi ** 2))
    return lfilter([1.0], [1.0, -phi], rng.normal(0.0, 1.0, n), zi=[phi * start])[0]


def block_error(x: np.ndarray, block: int) -> float:
    """Standard error of the mean from non-overlapping block means (the classic estimator)."""
    n_blocks = x.size // block
    means = x[: n_blocks * block].reshape(n_blocks, block).mean(axis=1)
    return float(np.std(means, ddof=1) / math.sqrt(n_blocks))


def coverage_table(rng: np.random.Generator, trials: int) -> None:
    print("means of AR(1) series: coverage of the true mean (nominal 68.3 % / 95.4 %)")
    print(f"{'phi':>5} {'g':>6} {'n':>6} {'trend':>6} {'n_eff':>6} {'undet':>6} | "
          f"{'corr-time 1s':>12} {'2s':>6} | {'naive 1s':>8} {'2s':>6} | "
          f"{'block 1s':>8} {'2s':>6}")
    for phi, n, slope in ((0.5, 1000, 0.0), (0.9, 2000, 0.0), (0.9, 10000, 0.0),
                          (0.98, 3000, 0.0), (0.98, 10000, 0.0), (0.99, 3000, 0.0),
                          (0.9, 3000, 0.3), (0.98, 10000, 0.3)):
        hits = np.zeros((3, 2))
        counted, undetermined, n_eff = 0, 0, []
        t = np.arange(n) * DT
        for _ in range(trials):
            # a trend of ``slope`` noise standard deviations over the series, whose true mean
            # is the line's mean (what a mean over a drifting window estimates)
            noise_sd = 1.0 / math.sqrt(1.0 - phi ** 2)
            x = ar1(rng, phi, n) + slope * noise_sd * (t / t[-1] - 0.5)
            m = uncertainty.time_mean(x)
            if not m.determined:
                undetermined += 1
                continue
            counted += 1
            n_eff.append(m.n_eff)
            errors = (m.err, float(np.std(x, ddof=1) / math.sqrt(n)),
                      block_error(x, int(round(20.0 / DT))))
            for row, err in enumerate(errors):
                hits[row] += [abs(m.value) < err, abs(m.value) < 2.0 * err]
        cover = 100.0 * hits / max(counted, 1)
        g = (1 + phi) / (1 - phi)
        print(f"{phi:5.2f} {g:6.1f} {n:6d} {slope:6.1f} {np.median(n_eff):6.0f} "
              f"{undetermined:6d} | {cover[0, 0]:11.1f}% {cover[0, 1]:5.1f}% | "
              f"{cover[1, 0]:7.1f}% {cover[1, 1]:5.1f}% | {cover[2, 0]:7.1f}% {cover[2, 1]:5.1f}%")
    print()


def window_table(rng: np.random.Generator, trials: int) -> None:
    print("few independent windows (normal values): coverage of the true mean, nominal 68.3 %")
    print(f"{'windows':>7} | {'t s / sqrt(n)':>13} | {'s / sqrt(n)':>11}")
    for n in (3, 4, 6, 10, 20):
        values = rng.normal(0.0, 1.0, (10 * trials, n))
        student = np.mean([abs(m.value) < m.err for m in map(uncertainty.window_mean, values)])
        plain = np.mean(np.abs(values.mean(axis=1)) < values.std(axis=1, ddof=1) / math.sqrt(n))
        print(f"{n:7d} | {100 * student:12.1f}% | {100 * plain:10.1f}%")
    print()


def steady_table(rng: np.random.Generator, trials: int) -> None:
    t = np.arange(0.0, 600.0, DT)
    print(f"steady test (alpha = {series.STEADY_ALPHA:g}) on 600-unit cases of three AR(1) "
          "series (ke, vcom_x, h_bulk)")
    print(f"{'case':>34} | {'called steady':>13} | {'mean covers asymptote (2 sigma)':>31}")
    for label, phi, amplitude, tau in (("stationary, phi 0.9", 0.9, 0.0, 1.0),
                                       ("stationary, phi 0.98", 0.98, 0.0, 1.0),
                                       ("approach 3 sd, tau 60, phi 0.9", 0.9, 3.0, 60.0),
                                       ("approach 3 sd, tau 150, phi 0.9", 0.9, 3.0, 150.0),
                                       ("approach 3 sd, tau 300, phi 0.9", 0.9, 3.0, 300.0)):
        steady, covered = 0, 0
        noise_sd = 1.0 / math.sqrt(1.0 - phi ** 2)
        for _ in range(trials):
            approach = -amplitude * noise_sd * np.exp(-t / tau)
            case = {"ke": 10.0 + approach + ar1(rng, phi, t.size),
                    "vcom_x": 5.0 + ar1(rng, phi, t.size),
                    "h_bulk": 20.0 + ar1(rng, phi, t.size)}
            res = series.detect_steady(t, case)
            if res.is_steady:
                steady += 1
                m = uncertainty.time_mean(case["ke"][t >= res.t_start])
                covered += m.determined and abs(m.value - 10.0) < 2.0 * m.err
        share = f"{100 * covered / steady:30.1f}%" if steady else f"{'-':>31}"
        print(f"{label:>34} | {100 * steady / trials:12.1f}% | {share}")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=400)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    coverage_table(rng, args.trials)
    window_table(rng, args.trials)
    steady_table(rng, max(args.trials // 2, 1))


if __name__ == "__main__":
    main()
