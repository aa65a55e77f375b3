"""Global time series: steady-state detection on KE, amplitude spectra, dominant peak (Sec. V).

* Steady state: if the last half still drifts (linear trend over it larger than ``tol`` of
  the mean) the series is declared not steady. Otherwise the KE series is cut into blocks;
  the steady window starts at the first block from which every later block mean stays
  within ``tol`` (relative) of the mean of the last quarter of the series, and at the latest
  at the middle of the series: the drift test has just passed on the last half. (Without
  that bound, a bed whose KE fluctuates by more than ``tol`` over one block, as the 500-disk
  bed's does, got a window of one or two report times from the block test alone, and bulk
  means with no standard error.) A flow that stopped (KE per
  disk below ``rest_ke`` over the whole last quarter) is *at rest*: not a steady flow, and
  not a drift either. The drift comes with its 1-sigma error: the least-squares slope error
  times the square root of the residuals' integrated autocorrelation time
  (:func:`analysis.layer.correlation_inflation`), so a verdict within noise of ``tol`` shows
  as one (the verdict itself is the drift against ``tol``).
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar

from analysis.layer import correlation_inflation

NO_PEAK = "no dominant peak"
PEAK = "dominant peak"
#: KE per flowing disk (m g d) below which a flow is at rest: v_rms ~ 1.4e-3 sqrt(g d), a
#: creep of < 0.2 d over 100 time units (a flowing layer has KE >= 0.1)
REST_KE = 1e-6
#: relative variation below which a series has no variance: series.dat prints %.10g
VARIANCE_RTOL = 1e-10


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
    t_start: float  # start of the steady window (end of series if not steady)
    mean: float  # mean KE over the steady window (or last quarter)
    reason: str
    at_rest: bool = False  # the flow stopped (then is_steady is False)
    drift: float = 0.0  # signed change of KE over the last half (its straight line) / mean
    drift_err: float = 0.0  # 1-sigma error of ``drift`` (correlated residuals)


def check_steady_knobs(block: float, tol: float, rest_ke: float = REST_KE) -> None:
    """Refuse unusable steady-test settings, naming them (before any work)."""
    if not (math.isfinite(block) and block > 0):
        raise ValueError(f"steady block length must be > 0 and finite, got {block!r}")
    if not 0 < tol < 1:
        raise ValueError(f"steady tolerance must be in (0, 1), got {tol!r}")
    if not (math.isfinite(rest_ke) and rest_ke >= 0):
        raise ValueError(f"rest KE threshold must be >= 0 and finite, got {rest_ke!r}")


def last_half_drift(t: np.ndarray, ke: np.ndarray, scale: float) -> tuple[float, float]:
    """Change of ``ke`` over the last half of the series by its least-squares straight
    line, relative to ``scale``, and that change's 1-sigma error.

    The slope's least-squares variance ``s^2 / sum (t - mean t)^2`` treats the samples as
    independent; it is multiplied by the residuals' integrated autocorrelation time in
    samples (dense samples 0.1 apart are correlated over hundreds of them).
    """
    half = t >= t[-1] - 0.5 * (t[-1] - t[0])
    th, kh = t[half], ke[half]
    if th.size < 3:
        raise ValueError(f"drift needs at least 3 samples in the last half, got {th.size}")
    slope, intercept = np.polyfit(th, kh, 1)
    residuals = kh - (slope * th + intercept)
    spread = float(np.sum((th - th.mean()) ** 2))
    variance = float(np.dot(residuals, residuals)) / (th.size - 2) / spread
    slope_err = math.sqrt(variance * correlation_inflation(residuals))
    length = 0.5 * (t[-1] - t[0])
    return float(slope) * length / scale, slope_err * length / scale


def detect_steady(
    t: np.ndarray, ke: np.ndarray, block: float = 20.0, tol: float = 0.05,
    rest_ke: float = REST_KE,
) -> Steady:
    """Steady window of a KE series (see module docstring)."""
    t = np.asarray(t, dtype=float)
    ke = np.asarray(ke, dtype=float)
    if t.size < 8:
        raise ValueError(f"steady detection needs at least 8 samples, got {t.size}")
    check_steady_knobs(block, tol, rest_ke)
    span = t[-1] - t[0]
    ref_mask = t >= t[-1] - 0.25 * span
    ref = float(np.mean(ke[ref_mask]))
    scale = max(abs(ref), 1e-300)
    drift, drift_err = last_half_drift(t, ke, scale)
    if float(np.max(ke[ref_mask])) < rest_ke:
        moving = np.nonzero(ke >= rest_ke)[0]
        t_rest = float(t[moving[-1] + 1]) if moving.size else float(t[0])
        return Steady(False, float(t[-1]), ref,
                      f"at rest: KE per disk < {rest_ke:g} m g d from t = {t_rest:g} "
                      "(the flow stopped)", at_rest=True, drift=drift, drift_err=drift_err)
    if abs(drift) > tol:
        return Steady(False, float(t[-1]), ref,
                      f"KE still drifts: {drift:+.1%} +- {drift_err:.1%} over last half",
                      drift=drift, drift_err=drift_err)
    edges = np.arange(t[0], t[-1] + 1e-9 * span, block)
    n_blocks = max(len(edges) - 1, 1)
    ids = np.clip(((t - t[0]) // block).astype(int), 0, n_blocks - 1)
    sums = np.bincount(ids, weights=ke, minlength=n_blocks)
    counts = np.bincount(ids, minlength=n_blocks)
    means = sums / np.maximum(counts, 1)
    good = np.abs(means - ref) <= tol * scale
    # first block from which all later blocks are good
    bad_after = np.nonzero(~good)[0]
    first = int(bad_after[-1] + 1) if bad_after.size else 0
    if first >= n_blocks:
        return Steady(False, float(t[-1]), ref, "last KE block differs from the late mean",
                      drift=drift, drift_err=drift_err)
    t_start = min(float(t[0] + first * block), float(t[0] + 0.5 * span))
    return Steady(True, t_start, float(np.mean(ke[t >= t_start])),
                  f"KE block means within tol (drift {drift:+.1%} +- {drift_err:.1%} over "
                  "last half)", drift=drift, drift_err=drift_err)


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
        return Peak(NO_PEAK, 0.0, 0.0, 0.0)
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
    return Peak(verdict, f_best, a_best, ratio)
