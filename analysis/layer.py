"""Layer measures from a strip profile: heights, bulk averages, v_avg, slip (Sections IV, V).

Definitions (written down in analysis/OUTPUTS.md too):

* ``h_max``  -- free-surface height: the largest ``y + r`` over flowing disks, averaged over
  the snapshots of the window (the dense series gives the per-snapshot value).
* ``h_bulk`` -- mass-equivalent height of the bulk: the total area of the flowing disks per
  unit length, divided by the bulk solids fraction, ``h_bulk = sum(pi r^2) / (L phi_bulk)``.
  A layer at the bulk solids fraction holding all the flowing disks would be ``h_bulk``
  thick; it ignores the dilute saltating top that inflates ``h_max`` at high angles.
* bulk averages -- mean over the strips whose centre lies in ``[0.2 h, 0.8 h]`` (h = h_max).
* ``v_avg = (1/h) int_0^h v_x dy`` over the whole layer (h = h_max), slip included.
* ``v_slip`` -- the mass-weighted velocity of the first strip above the base ``[0, t)``.
* slip law -- ``v_slip(t) = v_ss (1 - exp(-t / t_s))`` (Fig. 8), fitted to the DEM's dense
  base-strip series (series.dat ``v_slip``: disks by centre in ``[0, 1]``, every 0.1) when the
  case has it (:func:`fit_slip_dense`), else to the report windows' strip 0 (:func:`fit_slip`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import OptimizeWarning, curve_fit

from chuteflow.definitions import BULK_BAND

from . import uncertainty

BULK_RANGE = BULK_BAND


def check_bulk_range(lo: float, hi: float) -> None:
    if not (0.0 <= lo < hi <= 1.0):
        raise ValueError(
            f"bulk range must satisfy 0 <= lo < hi <= 1 (fractions of h), got {lo}, {hi}"
        )


def h_max_of_snapshots(y: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Per-snapshot free-surface height: max over flowing disks of y + r; input (S, N)."""
    return np.max(np.asarray(y) + np.asarray(radius), axis=-1)


def bulk_mask(
    profile: pd.DataFrame, h: float, bulk: tuple[float, float] = BULK_RANGE,
    allow_empty: bool = False,
) -> np.ndarray:
    """Strips whose centre lies in [lo h, hi h]; raises if none does (layer too thin), unless
    ``allow_empty`` (a layer of a few disks: its bulk measures are then undefined)."""
    lo, hi = bulk
    check_bulk_range(lo, hi)
    y_mid = profile["y_mid"].to_numpy()
    mask = (y_mid >= lo * h) & (y_mid <= hi * h)
    if not mask.any() and not allow_empty:
        raise ValueError(f"no strip centre lies in the bulk [{lo} h, {hi} h] with h = {h:.3g}")
    return mask


#: a bulk strip holding less than this fraction of the densest bulk strip's solids is
#: near-empty: its stress is a few disk fragments, and its I (gdot / sqrt(P)) can be 100x the
#: layer's
SPARSE_STRIP_FRACTION = 0.1


def has_sparse_strip(profile: pd.DataFrame, mask: np.ndarray,
                     fraction: float = SPARSE_STRIP_FRACTION) -> bool:
    """True when a strip of the bulk band ``mask`` is near-empty: its phi below ``fraction``
    of the largest phi in the band (a window left out of the case's bulk means)."""
    phi = profile["phi"].to_numpy()[np.asarray(mask, dtype=bool)]
    return bool(phi.size) and float(np.min(phi)) < fraction * float(np.max(phi))


def bulk_average(
    profile: pd.DataFrame, column: str, h: float, bulk: tuple[float, float] = BULK_RANGE
) -> float:
    """Mean of ``column`` over the bulk strips (paper: 0.2 h <= y <= 0.8 h)."""
    return float(profile.loc[bulk_mask(profile, h, bulk), column].mean())


def layer_average_velocity(profile: pd.DataFrame, h: float) -> float:
    """v_avg = (1/h) int_0^h v_x dy with the strip profile piecewise constant."""
    if not h > 0:
        raise ValueError(f"layer height must be > 0, got {h}")
    y_lo = profile["y_lo"].to_numpy()
    thickness = float(profile["y_mid"].iloc[0] - y_lo[0]) * 2.0
    overlap = np.clip(np.minimum(y_lo + thickness, h) - np.maximum(y_lo, 0.0), 0.0, None)
    return float(np.sum(profile["vx"].to_numpy() * overlap) / h)


def bulk_height(total_disk_area: float, box_length: float, phi_bulk: float) -> float:
    """h_bulk = sum(pi r^2) / (L phi_bulk): mass-equivalent thickness at the bulk density."""
    if not phi_bulk > 0:
        raise ValueError(f"bulk solids fraction must be > 0 to define h_bulk, got {phi_bulk}")
    return float(total_disk_area / (box_length * phi_bulk))


def slip_velocity(profile: pd.DataFrame) -> float:
    """Velocity of the strip next to the base, [y0, y0 + t)."""
    return float(profile["vx"].iloc[0])


@dataclass(frozen=True)
class SlipFit:
    """v_slip(t) = v_ss (1 - exp(-t / t_s)) with 1-sigma errors and the scatter band.

    ``determined`` is False (with the reason in ``reason``) when the data do not fix both
    parameters; then the numbers are the optimiser's and must not be reported (steady.csv
    leaves them empty, analysis/OUTPUTS.md).
    """

    v_ss: float
    t_s: float
    v_ss_err: float
    t_s_err: float
    scatter: float  # 95th percentile of |v - fit| / v_ss over the fitted points
    determined: bool = True
    reason: str = "determined"
    corr: float = 0.0  # correlation coefficient of (v_ss, t_s) from the covariance
    n_points: int = 0  # points fitted
    #: factor by which the covariance was inflated for correlated residuals (1: white)
    inflation: float = 1.0


def slip_law(t: np.ndarray, v_ss: float, t_s: float) -> np.ndarray:
    """Exponential approach of the slip velocity to its steady value (Fig. 8)."""
    return v_ss * (1.0 - np.exp(-np.asarray(t) / t_s))


def slip_undetermined_reason(v_ss: float, t_s: float, v_ss_err: float, t_s_err: float,
                             t_last: float) -> str | None:
    """Why a slip fit does not determine (v_ss, t_s), or None if it does.

    Not determined: a parameter or error that is not finite, a 1-sigma error at least the
    value itself, or t_s beyond the last report time (the growth is still nearly linear
    there, and only v_ss / t_s is fixed by the data: a fit then returns e.g. v_ss = 2768,
    t_s = 1e6).
    """
    values = {"v_ss": v_ss, "t_s": t_s, "v_ss_err": v_ss_err, "t_s_err": t_s_err}
    bad = [k for k, v in values.items() if not np.isfinite(v)]
    if bad:
        return f"not determined: {', '.join(bad)} not finite (singular covariance)"
    if t_s > t_last:
        return (f"not determined: t_s = {t_s:.4g} beyond the last report time {t_last:g} "
                "(the slip still grows about linearly; only v_ss / t_s = "
                f"{v_ss / t_s:.4g} is fixed)")
    loose = [f"{k} = {v:.4g} +- {e:.4g}" for k, v, e in (("v_ss", v_ss, v_ss_err),
                                                         ("t_s", t_s, t_s_err))
             if not e < abs(v)]
    if loose:
        return f"not determined: 1-sigma >= value ({'; '.join(loose)})"
    return None


def _fit_law(t: np.ndarray, v: np.ndarray, t_guess: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """curve_fit of :func:`slip_law` from (mean of the later half, ``t_guess``)."""
    v_guess = float(np.mean(v[t >= np.median(t)])) or 1e-6
    with warnings.catch_warnings():  # a singular covariance is reported as not determined
        warnings.simplefilter("ignore", OptimizeWarning)
        params, cov = curve_fit(
            slip_law, t, v, p0=(v_guess, t_guess), bounds=([-np.inf, 1e-6], [np.inf, np.inf])
        )
    return params, cov


def _verdict(t: np.ndarray, v: np.ndarray, params: np.ndarray, cov: np.ndarray,
             inflation: float = 1.0) -> SlipFit:
    """The fit's errors, (v_ss, t_s) correlation, scatter and determinacy."""
    err = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = float(cov[0, 1] / (err[0] * err[1])) if err[0] * err[1] > 0 else math.nan
    rel = np.abs(v - slip_law(t, *params)) / max(abs(params[0]), 1e-300)
    reason = slip_undetermined_reason(float(params[0]), float(params[1]), float(err[0]),
                                      float(err[1]), float(t.max()))
    if reason is None and not math.isfinite(corr):
        reason = "not determined: the v_ss-t_s correlation is not finite"
    return SlipFit(
        float(params[0]), float(params[1]), float(err[0]), float(err[1]),
        float(np.percentile(rel, 95)), reason is None, reason or "determined",
        corr, int(t.size), inflation,
    )  # fmt: skip


def fit_slip(t: np.ndarray, v_slip: np.ndarray) -> SlipFit:
    """Least-squares fit of :func:`slip_law` to the report windows' v_slip, with its verdict;
    needs at least 3 points (the fallback for case folders without the dense series)."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(v_slip, dtype=float)
    if t.size < 3:
        raise ValueError(f"slip fit needs at least 3 report times, got {t.size}")
    params, cov = _fit_law(t, v, float(max(np.median(t) / 3.0, 1e-3)))
    return _verdict(t, v, params, cov)


#: fewest dense points (rows with a disk in the base strip) a dense slip fit accepts
MIN_DENSE_POINTS = 20


def _rise_time_guess(t: np.ndarray, v: np.ndarray) -> float:
    """Start value of t_s: where a running mean of v first reaches 1 - 1/e of the late mean."""
    late = float(np.mean(v[t >= np.median(t)]))
    width = max(1, t.size // 100)
    smooth = np.convolve(v, np.ones(width) / width, mode="same")
    reached = np.nonzero(np.sign(late) * smooth >= (1.0 - math.exp(-1.0)) * abs(late))[0]
    spacing = float(np.median(np.diff(t)))
    return float(max(t[reached[0]] if reached.size else np.median(t) / 3.0, spacing))


def fit_slip_dense(t: np.ndarray, v_slip: np.ndarray, n_slip: np.ndarray | None = None
                   ) -> SlipFit:
    """Fit :func:`slip_law` to the dense base-strip series (series.dat ``v_slip``).

    Rows with no disk in the strip (``n_slip = 0``, where v_slip is written as 0) are left
    out. The covariance is inflated by the residuals' statistical inefficiency (samples per
    independent one, :func:`analysis.uncertainty.statistical_inefficiency`: dense samples 0.1
    apart are correlated over many samples, and least squares treats them as independent); the
    scatter is the 95th percentile of ``|v_slip - fit| / v_ss`` over the fitted points.
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(v_slip, dtype=float)
    if n_slip is not None:
        keep = np.asarray(n_slip, dtype=float) > 0
        t, v = t[keep], v[keep]
    if t.size < MIN_DENSE_POINTS:
        raise ValueError(f"dense slip fit needs at least {MIN_DENSE_POINTS} rows with a disk "
                         f"in the base strip, got {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise ValueError("dense slip series holds non-finite values")
    params, cov = _fit_law(t, v, _rise_time_guess(t, v))
    inflation = uncertainty.statistical_inefficiency(v - slip_law(t, *params))
    return _verdict(t, v, params, cov * inflation, inflation)
