"""Errors of time averages from the correlation time, the start of a steady state, and a
trend test with a stated false-alarm rate.

* Statistical inefficiency ``g`` (samples per independent one, ``1 + 2 sum (1 - k/n) rho_k``
  up to the first non-positive rho_k): ``pymbar.timeseries.statistical_inefficiency``
  (Chodera et al., J. Chem. Theory Comput. 3, 26, 2007). The mean of ``n`` samples has the
  1-sigma ``s sqrt(g / n)`` and ``n_eff = n / g`` independent samples. A series with fewer
  than :data:`MIN_EFFECTIVE` of them is *too short for its own correlation time*: its ``g``
  is itself unreliable (it comes out too small), so its mean gets no error at all
  ("not determined: too short (n_eff = x)").
* Independent windows (the report windows of a case, further apart than the dense series'
  correlation time): their mean's 1-sigma is ``t_{0.84, n-1} s / sqrt(n)``, the Student-t
  factor that keeps a 1-sigma interval a 68 % interval for a handful of windows; at least
  :data:`MIN_WINDOWS` of them.
* Start of the steady part: ``pymbar.timeseries.detect_equilibration`` (Chodera, J. Chem.
  Theory Comput. 12, 1799, 2016): the start ``t0`` that maximises ``n_eff`` of ``[t0, end]``;
  a transient inflates ``g``, so the start moves past it.
* Trend: the least-squares straight line over the steady part; the change it makes over that
  part and the change's 1-sigma, the least-squares error times ``sqrt(g)`` of the residuals
  (for AR(1)-like noise the slope's variance is inflated by the same factor as the mean's).
  A trend is *significant* when ``|change| > z err`` with ``z`` the two-sided normal quantile
  of the false-alarm rate per quantity (:func:`trend_z`); tests/test_uncertainty.py and
  benchmarks/error_coverage.py measure the rates on AR(1) series.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import stats

#: fewest independent samples a correlated series needs for its error (else not determined)
MIN_EFFECTIVE = 20.0
#: fewest independent windows whose scatter gives an error
MIN_WINDOWS = 3
#: the 1-sigma coverage of a normal distribution
ONE_SIGMA = stats.norm.cdf(1.0) - stats.norm.cdf(-1.0)


@lru_cache(maxsize=1)
def _timeseries():
    """pymbar.timeseries, imported once and quietly (pymbar logs a banner at import and a
    caution at every call; our outputs state the method instead)."""
    logging.getLogger("pymbar").setLevel(logging.ERROR)
    from pymbar import timeseries  # lazy: 1 s of scipy.stats, after its logger is quietened

    return timeseries


def varies(x: np.ndarray) -> bool:
    """True for a series with more than one distinct value (a straight line varies too)."""
    scale = float(np.max(np.abs(x))) if x.size else 0.0
    return x.size > 1 and float(np.ptp(x)) > 1e-12 * max(scale, 1e-300)


def statistical_inefficiency(x: np.ndarray) -> float:
    """Samples per independent sample of ``x`` (>= 1; 1 for a series without variance)."""
    x = np.asarray(x, dtype=float)
    if x.size < 4 or not varies(x):
        return 1.0
    return max(1.0, float(_timeseries().statistical_inefficiency(x, fast=False)))


@dataclass(frozen=True)
class Mean:
    """A mean with its 1-sigma, or the reason it has none (``err`` is NaN then)."""

    value: float
    err: float
    n: int  # samples
    n_eff: float  # independent samples
    reason: str = "determined"

    @property
    def determined(self) -> bool:
        return math.isfinite(self.err)


def time_mean(x: np.ndarray, min_effective: float = MIN_EFFECTIVE) -> Mean:
    """Mean of a correlated series and its 1-sigma ``s sqrt(g / n)`` (module docstring)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return Mean(math.nan, math.nan, 0, 0.0, "not determined: no samples")
    mean = float(np.mean(x))
    if not varies(x):
        return Mean(mean, 0.0, x.size, float(x.size), "determined (no variance)")
    g = statistical_inefficiency(x)
    n_eff = x.size / g
    if n_eff < min_effective:
        return Mean(mean, math.nan, x.size, n_eff,
                    f"not determined: too short (n_eff = {n_eff:.1f} < {min_effective:g})")
    return Mean(mean, float(np.std(x, ddof=1) * math.sqrt(g / x.size)), x.size, n_eff)


def student_factor(n_eff: float) -> float:
    """``t_{0.84, n_eff - 1}``: the Student-t multiple of ``s / sqrt(n)`` that covers the
    mean 68 % of the time for ``n_eff`` normal samples (1.32 at 3, 1.05 at 20)."""
    return float(stats.t.ppf(0.5 + 0.5 * ONE_SIGMA, max(n_eff - 1.0, 1.0)))


def window_mean(values: np.ndarray, n_eff: float | None = None,
                min_windows: int = MIN_WINDOWS) -> Mean:
    """Mean of per-window values and its 1-sigma ``t s / sqrt(n_eff)`` (module docstring).

    ``n_eff`` (at most the number of windows) is how many of them are independent; by
    default all.
    """
    v = np.asarray(values, dtype=float)
    n = int(v.size)
    if n == 0:
        return Mean(math.nan, math.nan, 0, 0.0, "not determined: no window")
    n_eff = float(n if n_eff is None else min(max(n_eff, 1.0), n))
    mean = float(np.mean(v))
    if n_eff < min_windows:
        return Mean(mean, math.nan, n, n_eff,
                    f"not determined: too few independent windows ({n_eff:.1f} < "
                    f"{min_windows})")
    err = student_factor(n_eff) * float(np.std(v, ddof=1)) / math.sqrt(n_eff)
    return Mean(mean, err, n, n_eff)


def window_covariance(x: np.ndarray, y: np.ndarray, n_eff: float) -> float:
    """Covariance of two window means (same windows), on the footing of :func:`window_mean`:
    the sample covariance over ``n_eff`` times the Student factor squared."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size < 2 or n_eff < MIN_WINDOWS:
        return 0.0
    n_eff = min(n_eff, x.size)
    return float(np.cov(x, y, ddof=1)[0, 1] / n_eff * student_factor(n_eff) ** 2)


def equilibration_start(x: np.ndarray) -> int:
    """Index where the steady part of ``x`` starts (pymbar's detect_equilibration, start
    candidates every 1 % of the series)."""
    x = np.asarray(x, dtype=float)
    if x.size < 8 or not varies(x):
        return 0
    start, _, _ = _timeseries().detect_equilibration(x, fast=True, nskip=max(1, x.size // 100))
    return int(start)


@dataclass(frozen=True)
class Trend:
    """The straight line's change over a series and its 1-sigma (correlated residuals)."""

    change: float
    err: float
    n_eff: float

    @property
    def z(self) -> float:
        if self.err > 0:
            return abs(self.change) / self.err
        return 0.0 if self.change == 0 else math.inf


def trend(t: np.ndarray, x: np.ndarray) -> Trend:
    """Change of the least-squares line of ``x(t)`` over ``[t_0, t_end]`` and its 1-sigma."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    if t.size < 3:
        raise ValueError(f"a trend needs at least 3 samples, got {t.size}")
    if not varies(x):
        return Trend(0.0, 0.0, float(t.size))
    slope, intercept = np.polyfit(t, x, 1)
    residuals = x - (slope * t + intercept)
    spread = float(np.sum((t - t.mean()) ** 2))
    g = statistical_inefficiency(residuals)
    variance = float(np.dot(residuals, residuals)) / (t.size - 2) / spread * g
    length = float(t[-1] - t[0])
    return Trend(float(slope) * length, math.sqrt(variance) * length, t.size / g)


def trend_z(alpha: float, n_tests: int = 1) -> float:
    """Two-sided normal quantile for a false-alarm rate ``alpha`` over ``n_tests``
    quantities (Bonferroni: ``alpha / n_tests`` each)."""
    if not 0 < alpha < 1:
        raise ValueError(f"false-alarm rate must be in (0, 1), got {alpha!r}")
    return float(stats.norm.isf(0.5 * alpha / max(n_tests, 1)))
