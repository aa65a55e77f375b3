"""Global time series: steady-state detection, amplitude spectra, dominant peak (Sec. V).

* Steady state (analysis/uncertainty.py): every series the steady values rest on (KE, the
  centre-of-mass velocity, h_bulk and phi_bulk where the case has them) is tested. The
  steady part starts at the latest of their equilibration starts (pymbar's
  detect_equilibration: the start that maximises the independent samples left), at the
  latest the middle of the run (the steady part is at least its last half). The case is
  steady only if, over that part, no series has a straight-line trend beyond its error
  (|change| / 1-sigma above the two-sided normal quantile of ``alpha / n_series``) and every
  series holds at least
  :data:`analysis.uncertainty.MIN_EFFECTIVE` independent samples there ("too short"
  otherwise). Where a series still drifts from that start (the tail of a slow approach that
  the equilibration start leaves in), later starts are tried every :data:`START_STEP` of the
  run up to its middle. A stationary case is called unsteady with probability at most
  ``alpha`` (measured at alpha = 5 % on 600-unit cases of three AR(1) series: 0.5 % at
  phi = 0.9, 4.5 % at phi = 0.98; tests/test_uncertainty.py, benchmarks/error_coverage.py).
  Its power is that of a straight-line trend: the tail of a slow approach whose change over
  the steady part is within ~2.5 sigma of its error passes, and then biases the steady mean
  by up to about 4 of the mean's own sigmas (measured: KE approaching as 3 sd exp(-t / tau)
  over 600 units passes 99 % / 86 % / 43 % of the time at tau = 60 / 150 / 300, and its
  steady mean covers the asymptote within 2 sigma 92 % / 22 % / 0 % of those times). Runs
  several approach times long are what make a steady mean honest. A flow that stopped (KE
  per disk below ``rest_ke`` over the whole last quarter) is *at rest*: not a steady flow,
  and not a drift either.
* Amplitude spectrum: single-sided ``A(f) = 2 |FFT(x - trend)| / n``, the least-squares
  straight line removed (a sinusoid of
  amplitude a at a bin frequency shows A = a).
* Dominant peak: the largest non-zero-frequency bin, refined by a least-squares sinusoid fit
  within one bin; it is *dominant* only if its power exceeds the white-noise false-alarm
  level ``-ln(p / M)`` times the median-based noise power (Fisher-type test over M bins);
  otherwise the verdict is ``no dominant peak``. A series without variance (constant, zero
  or a straight line, to the 10 digits series.dat is written with) has no peak at all:
  verdict ``no dominant peak`` with frequency, amplitude and power ratio 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats
from scipy.optimize import minimize_scalar

from analysis import uncertainty

NO_PEAK = "no dominant peak"
PEAK = "dominant peak"
#: KE per flowing disk (m g d) below which a flow is at rest: v_rms ~ 1.4e-3 sqrt(g d), a
#: creep of < 0.2 d over 100 time units (a flowing layer has KE >= 0.1)
REST_KE = 1e-6
#: relative variation below which a series has no variance: series.dat prints %.10g
VARIANCE_RTOL = 1e-10
#: false-alarm rate of the steady test: the chance that a stationary case is called unsteady
STEADY_ALPHA = 0.05


def read_series(path: str | Path, required: tuple[str, ...] = ("time", "ke")) -> pd.DataFrame:
    """Read ``series.dat``: whitespace separated, one ``# name name ...`` header line."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"series file not found: {path}")
    header = None
    try:
        with path.open() as handle:
            for line in handle:
                if line.startswith("#"):
                    header = line.lstrip("#").split()
                    break
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file (binary?)") from None
    if not header:
        raise ValueError(f"{path}: no '# name ...' header line naming the columns")
    try:
        frame = pd.read_csv(path, sep=r"\s+", comment="#", header=None, names=header,
                            engine="c", index_col=False)
    except (ValueError, pd.errors.ParserError) as exc:
        raise ValueError(f"{path}: unreadable rows ({exc})") from None
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}; has {header}")
    if len(frame) == 0:
        raise ValueError(f"{path}: no data rows")
    values = frame[list(required)].apply(pd.to_numeric, errors="coerce").to_numpy(dtype=float)
    if not np.isfinite(values).all():
        bad = int(np.argmax(~np.isfinite(values).all(axis=1)))
        raise ValueError(f"{path}: non-numeric, missing or non-finite values in {required} "
                         f"(data row {bad + 1}; a row cut short?)")
    frame[list(required)] = values
    if "time" in required and not np.all(np.diff(values[:, required.index("time")]) > 0):
        raise ValueError(f"{path}: times must increase strictly from row to row")
    return frame


@dataclass(frozen=True)
class Steady:
    """Result of :func:`detect_steady`."""

    is_steady: bool
    t_start: float  # start of the steady part (end of series if not steady)
    mean: float  # mean KE over the steady part (or last quarter)
    reason: str
    at_rest: bool = False  # the flow stopped (then is_steady is False)
    drift: float = 0.0  # signed change of KE's straight line over the tested part / its mean
    drift_err: float = 0.0  # 1-sigma error of ``drift`` (correlated residuals)
    trend_quantity: str = "none"  # the tested series with the largest trend statistic
    trend_z: float = 0.0  # its |change| / 1-sigma
    z_critical: float = 0.0  # the test's threshold (false-alarm rate alpha over the series)
    n_eff: float = 0.0  # fewest independent samples of a tested series in the tested part
    n_tests: int = 0  # trend tests the threshold is shared over (dense series and windows)
    t_tested: float = 0.0  # start of the part the trends were tested over (t_start if steady)


def check_steady_knobs(alpha: float, rest_ke: float = REST_KE) -> None:
    """Refuse unusable steady-test settings, naming them (before any work)."""
    if not (math.isfinite(alpha) and 0 < alpha < 1):
        raise ValueError(f"steady false-alarm rate (--steady-alpha) must be in (0, 1), "
                         f"got {alpha!r}")
    if not (math.isfinite(rest_ke) and rest_ke >= 0):
        raise ValueError(f"rest KE threshold must be >= 0 and finite, got {rest_ke!r}")


def _tested(quantities: Mapping[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """The series of ``quantities`` that vary (a constant one has no trend to test)."""
    out = {}
    for name, values in quantities.items():
        x = np.asarray(values, dtype=float)
        if x.shape != (n,):
            raise ValueError(f"steady test: {name} has {x.size} samples, the times {n}")
        if has_variance(x):
            out[name] = x
    return out


#: a start is taken once no series trends by more than this many sigma from it
START_Z = 1.0
#: later starts tried when the series still drift from the equilibration start: steps of this
#: fraction of the run, up to its middle
START_STEP = 0.05


def _start_candidates(t: np.ndarray, tested: Mapping[str, np.ndarray]) -> list[int]:
    """The equilibration start (the latest over the series; at the latest the middle of the
    run, so a steady part is at least its last half), then later starts every
    :data:`START_STEP` of the run up to its middle."""
    middle = int(np.searchsorted(t, t[0] + 0.5 * (t[-1] - t[0])))
    first = min(max(uncertainty.equilibration_start(x) for x in tested.values()), middle)
    later = np.searchsorted(t, t[0] + (t[-1] - t[0]) * np.arange(START_STEP, 0.5 + 1e-9,
                                                                  START_STEP))
    return [first, *(int(k) for k in later if k > first)]


def _steady_start(t: np.ndarray, tested: Mapping[str, np.ndarray], z_crit: float
                  ) -> tuple[int, dict[str, uncertainty.Trend]]:
    """The earliest candidate start from which no series trends by more than
    :data:`START_Z` sigma; failing that, the earliest from which none trends beyond ``z_crit``;
    failing that, the first candidate. With the trends from it."""
    first = passing = None
    for start in _start_candidates(t, tested):
        trends = {name: uncertainty.trend(t[start:], x[start:]) for name, x in tested.items()}
        z = max(tr.z for tr in trends.values())
        if z <= START_Z:
            return start, trends
        first = first or (start, trends)
        if z <= z_crit:
            passing = passing or (start, trends)
    return passing or first


def detect_steady(
    t: np.ndarray, quantities: Mapping[str, np.ndarray], alpha: float = STEADY_ALPHA,
    rest_ke: float = REST_KE, window_tests: int = 0,
) -> Steady:
    """Steady part of a case's dense series (module docstring); ``quantities`` holds ``ke``
    and every other series the steady values rest on; ``window_tests``: how many window
    series :func:`check_window_trends` will test too (the false-alarm rate is shared)."""
    t = np.asarray(t, dtype=float)
    if t.size < 8:
        raise ValueError(f"steady detection needs at least 8 samples, got {t.size}")
    check_steady_knobs(alpha, rest_ke)
    if "ke" not in quantities:
        raise ValueError("steady detection needs the KE series")
    ke = np.asarray(quantities["ke"], dtype=float)
    ref_mask = t >= t[-1] - 0.25 * (t[-1] - t[0])
    ref = float(np.mean(ke[ref_mask]))
    if float(np.max(ke[ref_mask])) < rest_ke:
        moving = np.nonzero(ke >= rest_ke)[0]
        t_rest = float(t[moving[-1] + 1]) if moving.size else float(t[0])
        return Steady(False, float(t[-1]), ref,
                      f"at rest: KE per disk < {rest_ke:g} m g d from t = {t_rest:g} "
                      "(the flow stopped)", at_rest=True)
    tested = _tested(quantities, t.size)
    if not tested:
        return Steady(True, float(t[0]), float(np.mean(ke)), "no tested series varies")
    n_tests = len(tested) + window_tests
    z_crit = uncertainty.trend_z(alpha, n_tests)
    start, trends = _steady_start(t, tested, z_crit)
    t0 = float(t[start])
    worst = max(trends, key=lambda name: trends[name].z)
    thin = min(trends, key=lambda name: trends[name].n_eff)
    late_ke = float(np.mean(ke[start:]))
    ke_trend = trends.get("ke", uncertainty.Trend(0.0, 0.0, float(t.size - start)))
    ke_scale = max(abs(late_ke), 1e-300)
    common = dict(drift=ke_trend.change / ke_scale, drift_err=ke_trend.err / ke_scale,
                  trend_quantity=worst, trend_z=trends[worst].z, z_critical=z_crit,
                  n_eff=trends[thin].n_eff, n_tests=n_tests, t_tested=t0)
    scale = max(abs(float(np.mean(tested[worst][start:]))), 1e-300)
    drift_text = (f"{worst} changes {trends[worst].change / scale:+.1%} +- "
                  f"{trends[worst].err / scale:.1%} over t >= {t0:g} (z = "
                  f"{trends[worst].z:.2f}, threshold {z_crit:.2f} at false-alarm rate {alpha:g})")
    too_short = (f"too short: {thin} holds n_eff = {trends[thin].n_eff:.1f} < "
                 f"{uncertainty.MIN_EFFECTIVE:g} independent samples after t = {t0:g}"
                 if trends[thin].n_eff < uncertainty.MIN_EFFECTIVE else "")
    if trends[worst].z > z_crit:
        return Steady(False, float(t[-1]), ref, f"still drifts: {drift_text}"
                      + (f"; {too_short}" if too_short else ""), **common)
    if too_short:
        return Steady(False, float(t[-1]), ref, too_short, **common)
    return Steady(True, t0, late_ke, f"steady from t = {t0:g}: {drift_text}", **common)


#: fewest report windows in the steady part for a trend test of the window series
MIN_TREND_WINDOWS = 4


def check_window_trends(steady: Steady, t: np.ndarray, quantities: Mapping[str, np.ndarray],
                        alpha: float = STEADY_ALPHA) -> Steady:
    """The steady verdict, also tested on the report windows' series (the bulk I, mu, N1/P the
    fits use, which have no dense series): not steady if one trends beyond its error over the
    windows of the steady part. Each test at ``alpha / steady.n_tests``, two-sided, on the
    Student t of ``n - 2`` degrees of freedom (a handful of windows); fewer than
    :data:`MIN_TREND_WINDOWS` windows are not tested (the reason says so)."""
    if not steady.is_steady or not quantities:
        return steady
    t = np.asarray(t, dtype=float)
    part = t >= steady.t_start
    n = int(part.sum())
    if n < MIN_TREND_WINDOWS:
        return replace(steady, reason=f"{steady.reason}; window series not tested ({n} "
                                      f"windows < {MIN_TREND_WINDOWS})")
    threshold = float(stats.t.isf(0.5 * alpha / max(steady.n_tests, 1), n - 2))
    trends = {name: uncertainty.trend(t[part], np.asarray(x, dtype=float)[part])
              for name, x in quantities.items()}
    worst = max(trends, key=lambda name: trends[name].z)
    if trends[worst].z <= threshold:
        return replace(steady, reason=f"{steady.reason}; windows: {worst} z = "
                                      f"{trends[worst].z:.2f} (threshold {threshold:.2f})")
    scale = max(abs(float(np.mean(np.asarray(quantities[worst])[part]))), 1e-300)
    return replace(steady, is_steady=False, t_start=float(t.max()), trend_quantity=worst,
                   trend_z=trends[worst].z, z_critical=threshold,
                   reason=f"still drifts: window {worst} changes "
                          f"{trends[worst].change / scale:+.1%} +- {trends[worst].err / scale:.1%}"
                          f" over the {n} windows from t = {steady.t_start:g} (z = "
                          f"{trends[worst].z:.2f}, threshold {threshold:.2f})")


def detrended(x: np.ndarray) -> np.ndarray:
    """``x`` less its least-squares straight line in the sample index.

    A series that still drifts (a window that is not quite steady) would otherwise put its
    trend into the lowest bins as a spurious 'dominant peak'; a steady oscillation keeps
    its frequency and amplitude (its own best-fit line is nearly flat).
    """
    x = np.asarray(x, dtype=float)
    n = np.arange(x.size, dtype=float)
    slope, intercept = np.polyfit(n, x, 1)
    return x - (slope * n + intercept)


def amplitude_spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum of ``x`` sampled every ``dt`` (linear trend removed)."""
    x = np.asarray(x, dtype=float)
    if x.size < 4:
        raise ValueError(f"spectrum needs at least 4 samples, got {x.size}")
    if not dt > 0:
        raise ValueError(f"sampling interval must be > 0, got {dt}")
    amp = 2.0 * np.abs(np.fft.rfft(detrended(x))) / x.size
    return np.fft.rfftfreq(x.size, dt), amp


@dataclass(frozen=True)
class Peak:
    """Dominant frequency of a series, or the verdict that there is none."""

    verdict: str
    frequency: float
    amplitude: float
    power_ratio: float  # peak power / threshold power (> 1 means dominant)
    amplitude_err: float = 0.0  # 1-sigma of the amplitude: the noise amplitude of one bin


def _sinusoid_amplitude(t: np.ndarray, x: np.ndarray, f: float) -> tuple[float, float]:
    design = np.column_stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t)])
    coef, res, *_ = np.linalg.lstsq(design, x, rcond=None)
    resid = float(res[0]) if res.size else float(np.sum((x - design @ coef) ** 2))
    return float(math.hypot(*coef)), resid


def has_variance(x: np.ndarray) -> bool:
    """False for a constant, zero or straight-line series (to :data:`VARIANCE_RTOL`)."""
    x = np.asarray(x, dtype=float)
    scale = float(np.max(np.abs(x))) if x.size else 0.0
    rms = float(np.sqrt(np.mean(detrended(x) ** 2))) if x.size else 0.0
    return scale > 0 and rms > VARIANCE_RTOL * scale


def dominant_peak(x: np.ndarray, dt: float, p_false: float = 1e-3) -> Peak:
    """Dominant frequency and amplitude of ``x``, or ``no dominant peak`` (module docstring)."""
    freq, amp = amplitude_spectrum(x, dt)
    if not has_variance(x):
        return Peak(NO_PEAK, 0.0, 0.0, 0.0, 0.0)
    power = amp[1:] ** 2
    m_bins = power.size
    scale = float(np.max(np.abs(x)))
    # mean power of the exponential distribution; floored at the power of the last printed
    # digit, so a series that is noise-free except one line still has a finite ratio
    noise = max(float(np.median(power)) / math.log(2.0), (VARIANCE_RTOL * scale) ** 2)
    k = int(np.argmax(power))
    threshold = noise * math.log(m_bins / p_false)
    ratio = float(power[k] / threshold)
    t = np.arange(np.asarray(x).size) * dt
    xc = detrended(x)
    df = freq[1] - freq[0]
    f0 = float(freq[k + 1])
    best = minimize_scalar(
        lambda f: _sinusoid_amplitude(t, xc, f)[1],
        bounds=(max(f0 - df, 0.5 * df), f0 + df),
        method="bounded",
        options={"xatol": 1e-6 * df},
    )
    f_best = float(best.x)
    a_best, _ = _sinusoid_amplitude(t, xc, f_best)
    verdict = PEAK if ratio > 1.0 else NO_PEAK
    return Peak(verdict, f_best, a_best, ratio, math.sqrt(0.5 * noise))
