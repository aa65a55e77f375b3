"""Fits of the rheological laws to steady bulk data over all angles of one e_n (Sec. III-IV).

Input: one row per angle with ``theta_deg, I_bulk, mu_bulk, phi_bulk, N1_over_P_bulk`` and
optional standard errors ``*_err`` (columns of steady.csv). Each fit uses
``scipy.optimize.curve_fit``; with errors given they are used as absolute sigmas, otherwise
the parameter covariance is scaled by the residuals. The abscissa I_bulk is measured too: with
``I_bulk_err`` given, each point's sigma is its effective sigma (:func:`effective_sigma`):
the error of the residual y - f(I), with I's error carried through the law's slope and its
covariance with y (``<column>_I_cov``, 0 where absent). Output follows the ``rheology:``
section of chuteflow/data/paper_values.yaml, plus a parallel ``uncertainty:`` section
(1-sigma), the full parameter ``covariance:`` of each law (what the comparison's uncertainty
bands sample, compare/bands.py) and ``fit_info:``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import OptimizeWarning, curve_fit

from continuum.laws import LAWS, Law, LawDomainError, get_law

from . import laws

#: the paper fits the linear law to theta <= 28 deg only (Fig. 3a; the registry's entry)
LINEAR_MAX_THETA = LAWS["linear"].fit_max_theta
NEEDED = ("theta_deg", "I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk")
#: the steady.csv column each kind of law is fitted to
KIND_COLUMNS = {"mu": "mu_bulk", "phi": "phi_bulk", "n1": "N1_over_P_bulk"}
#: significant digits of the covariance entries written (variances can be far below 1e-6)
COVARIANCE_DIGITS = 8
#: the steady.csv column of each kind's covariance with I_bulk (window means)
KIND_COVARIANCES = {k: f"{c}_I_cov" for k, c in KIND_COLUMNS.items()}
#: an effective sigma is at least this fraction of the value's own: a residual variance near 0
#: (I and y of ~10 windows lying on one line) is sampling noise, not a point to lean on
EFFECTIVE_SIGMA_FLOOR = 0.25
#: refits at most, each with the sigmas from the slope of the previous fit (effective variance)
EFFECTIVE_VARIANCE_PASSES = 8
#: change of every parameter, in its 1-sigmas, below which the effective-variance refits stop
EFFECTIVE_VARIANCE_TOL = 1e-4
#: relative step of the central difference of a law's slope d f / d I
SLOPE_STEP = 1e-6


@dataclass(frozen=True)
class LawFit:
    """One fitted law: values, 1-sigma errors, fit notes and the parameter covariance
    (rows and columns in the order of ``value``)."""

    value: dict
    error: dict
    info: dict
    covariance: np.ndarray = field(repr=False)

    def covariance_entry(self) -> dict:
        """The ``covariance:`` entry of fit.yaml: parameter order and the symmetric matrix."""
        cov = 0.5 * (self.covariance + self.covariance.T)
        return {"parameters": list(self.value),
                "matrix": [[float(f"{c:.{COVARIANCE_DIGITS}g}") for c in row] for row in cov]}


def _sigma(frame: pd.DataFrame, column: str) -> np.ndarray | None:
    err = f"{column}_err"
    if err in frame.columns:
        values = frame[err].to_numpy(dtype=float)
        if np.all(values > 0):
            return values
    return None


def effective_sigma(slope: np.ndarray, sigma: np.ndarray, sigma_inertial: np.ndarray,
                    covariance: np.ndarray | None = None) -> np.ndarray:
    """The 1-sigma of the residual y_i - f(I_i) when y_i and I_i are both measured:
    sqrt(s_y^2 + f'^2 s_I^2 - 2 f' c_yI), linearised in I (the effective-variance method,
    Orear, Am. J. Phys. 50, 912, 1982, with the covariance c_yI of the two means). A window
    that flows faster is also more dilute: its (I, phi) moves along the law, not off it.
    At least :data:`EFFECTIVE_SIGMA_FLOOR` times s_y."""
    cov = 0.0 if covariance is None else covariance
    variance = sigma**2 + (slope * sigma_inertial) ** 2 - 2.0 * slope * cov
    return np.maximum(np.sqrt(np.clip(variance, 0.0, None)), EFFECTIVE_SIGMA_FLOOR * sigma)


def law_slope(law: Callable[..., np.ndarray], inertial: np.ndarray, params) -> np.ndarray:
    """d law / d I at each point (central differences, relative step :data:`SLOPE_STEP`)."""
    step = SLOPE_STEP * np.abs(inertial)
    return (law(inertial + step, *params) - law(inertial - step, *params)) / (2.0 * step)


def _covariance(frame: pd.DataFrame, column: str) -> np.ndarray | None:
    """A ``*_I_cov`` column, 0 in rows where it is blank (a steady.csv of an older version);
    None where no row has it."""
    if column not in frame.columns:
        return None
    return np.nan_to_num(frame[column].to_numpy(dtype=float), nan=0.0)


class TooFewPoints(ValueError):
    """A law has no more points (angles) than parameters."""


def _fit(
    law: Callable[..., np.ndarray],
    x: np.ndarray,
    y: np.ndarray,
    sigma: np.ndarray | None,
    p0: list[float],
    names: tuple[str, ...],
    what: str,
    bounds: tuple = (-np.inf, np.inf),
    sigma_x: np.ndarray | None = None,
    cov_xy: np.ndarray | None = None,
) -> LawFit:
    """A least-squares fit of ``law`` with its 1-sigmas, notes and covariance. With both
    ``sigma`` and ``sigma_x`` (the abscissa's errors; ``cov_xy`` their covariance with y) the
    fit is refitted with the effective sigmas at the previous fit's slope until its parameters
    settle; unweighted fits (``sigma=None``) scale by the residuals, which hold the abscissa's
    scatter already."""
    if x.size < len(p0) + 1:
        raise TooFewPoints(
            f"{what} fit needs more than {len(p0)} points (angles), got {x.size}"
        )

    def weighted(start, s):
        with warnings.catch_warnings():  # a singular covariance is a skip reason, below
            warnings.simplefilter("ignore", OptimizeWarning)
            return curve_fit(law, x, y, p0=start, sigma=s, absolute_sigma=s is not None,
                             bounds=bounds, maxfev=20000)

    params, cov = weighted(p0, sigma)
    info: dict = {"n_points": int(x.size)}
    if sigma is not None and sigma_x is not None and np.isfinite(params).all():
        sigma_y = sigma
        info["effective_variance_passes"] = 0
        while info["effective_variance_passes"] < EFFECTIVE_VARIANCE_PASSES:
            info["effective_variance_passes"] += 1
            sigma = effective_sigma(law_slope(law, x, params), sigma_y, sigma_x, cov_xy)
            previous, (params, cov) = params, weighted(params, sigma)
            if not np.isfinite(params).all():
                break
            step = np.abs(params - previous)
            scale = np.sqrt(np.clip(np.diag(cov), 0.0, None))
            settled = np.where(np.isfinite(scale) & (scale > 0),
                               step <= EFFECTIVE_VARIANCE_TOL * scale,
                               step <= 1e-9 * np.maximum(np.abs(params), 1.0))
            if settled.all():
                break
        else:
            info["effective_variance_note"] = (
                f"parameters still moving after {EFFECTIVE_VARIANCE_PASSES} refits")
    err = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    if not np.isfinite(params).all():
        raise ValueError(f"{what} fit: parameters not finite: {params.tolist()}")
    resid = (y - law(x, *params)) / (sigma if sigma is not None else 1.0)
    dof = max(x.size - len(p0), 1)
    loose = [n for n, v, e in zip(names, params, err, strict=True) if not e < abs(v)]
    if loose:
        # 1-sigma at least the value itself: these data do not determine the parameter
        info["poorly_determined"] = loose
    if sigma is not None:
        info["chi2_per_dof"] = float(np.sum(resid**2) / dof)
    else:
        info["rms_residual"] = float(np.sqrt(np.mean(resid**2)))
    return LawFit(
        {n: round(float(v), 6) for n, v in zip(names, params, strict=True)},
        {n: round(float(v), 6) for n, v in zip(names, err, strict=True)},
        info, np.asarray(cov, dtype=float),
    )


def _n1_law(inertial, ratio, s_n1, i_star, s_inertial=None, cov_inertial=None):
    """N1/P = K below I*, quadratic above (Eq. 12). K is estimated from other points than
    A, B, C, so its covariance with them is zero (or K is the quadratic at I*: then K is
    given the quadratic's variance there and the covariances that follow from it). The
    quadratic's sigmas are effective ones with ``s_inertial``; K's law has no slope."""
    high = inertial > i_star
    sel = None if s_n1 is None else s_n1[high]
    quad_fit = _fit(
        laws.n1_quadratic, inertial[high], ratio[high], sel, [0.1, 0.4, -0.1],
        ("A", "B", "C"), f"N1/P quadratic (I > {i_star:g})",
        sigma_x=None if s_inertial is None else s_inertial[high],
        cov_xy=None if cov_inertial is None else cov_inertial[high],
    )
    quad, quad_err, info = quad_fit.value, quad_fit.error, quad_fit.info
    cov = np.zeros((4, 4))
    cov[:3, :3] = quad_fit.covariance
    below = ~high
    if below.any():
        w = None if s_n1 is None else 1.0 / s_n1[below] ** 2
        k = float(np.average(ratio[below], weights=w))
        if w is not None:
            k_err = float(np.sqrt(1.0 / np.sum(w)))
        elif below.sum() > 1:
            k_err = float(np.std(ratio[below], ddof=1) / np.sqrt(below.sum()))
        else:
            k_err = 0.0
        cov[3, 3] = k_err**2
        info["K_from"] = f"mean of {int(below.sum())} point(s) with I <= {i_star:g}"
    else:
        k = float(laws.n1_quadratic(i_star, *quad.values()))
        grad = np.array([i_star**2, i_star, 1.0])  # dK / d(A, B, C) of A I*^2 + B I* + C
        cov[3, :3] = cov[:3, 3] = grad @ quad_fit.covariance
        cov[3, 3] = float(grad @ quad_fit.covariance @ grad)
        k_err = float(np.sqrt(max(cov[3, 3], 0.0)))
        info["K_from"] = f"no point with I <= {i_star:g}: K set to the quadratic at I*"
    return LawFit({**quad, "K": round(k, 6)}, {**quad_err, "K": round(k_err, 6)}, info, cov)


def check_admissible(name: str, value: dict, i_star: float = laws.I_STAR) -> None:
    """Refuse fitted parameters the continuum model cannot use (its domain in the law
    registry, ``continuum.laws``: Eqs. 8-10, 13).

    A least-squares fit over a handful of angles can wander off (mu_s < 0, a friction that
    falls from I = 0, an N1 law that never reaches 2): such a law is reported, not written.
    """
    law = get_law(name)
    params = dict(value)
    if "I_star" in law.optional:
        params.setdefault("I_star", i_star)
    try:
        law.check_domain(params)
    except LawDomainError as err:
        if err.key is None:  # the law's own check (N1: reaches f = 2 at finite I)
            raise ValueError(f"fitted {law.short} law {value} is outside its domain: "
                             f"{err}") from None
        broken = ", ".join(allowed for _, _, allowed in law.violations(params))
        raise ValueError(f"fitted {law.short} parameters {value} are outside the law's "
                         f"domain: {broken}") from None


def check_determined(name: str, value: dict, error: dict) -> None:
    """Refuse a fit whose covariance could not be estimated (an infinite 1-sigma).

    E.g. two angles at the same I: the data fix a combination, not each parameter; such a
    law is reported with its reason, never written with ``.inf`` errors.
    """
    loose = [k for k, e in error.items() if not np.isfinite(e)]
    if loose:
        raise ValueError(f"{name} fit: parameter(s) {', '.join(loose)} not determined (singular "
                         f"covariance; values {value})")


@dataclass(frozen=True)
class FitData:
    """The steady bulk data of one e_n, sorted by I: values and sigmas per kind of law."""

    inertial: np.ndarray
    theta: np.ndarray
    values: dict[str, np.ndarray]
    sigma: dict[str, np.ndarray | None]
    sigma_inertial: np.ndarray | None = None
    cov_inertial: dict[str, np.ndarray | None] = field(default_factory=dict)


def _fit_law(law: Law, data: FitData, i_star: float) -> LawFit:
    """Fit one registered law: its start values and bounds from the registry; the N1 law by
    its two pieces (Eq. 13)."""
    y, sigma, sigma_x = data.values[law.kind], data.sigma[law.kind], data.sigma_inertial
    cov_xy = data.cov_inertial.get(law.kind)
    if law.kind == "n1":
        return _n1_law(data.inertial, y, sigma, i_star, sigma_x, cov_xy)
    if law.fit_start is None:
        raise ValueError(f"{law.name}: the registry gives no fit start values")
    x, what = data.inertial, law.fit_label or law.short
    if law.fit_max_theta is not None:
        keep = data.theta <= law.fit_max_theta
        x, what = x[keep], f"{what} (theta <= {law.fit_max_theta:g} deg)"
        y_fit, sigma = y[keep], None if sigma is None else sigma[keep]
        sigma_x = None if sigma_x is None else sigma_x[keep]
        cov_xy = None if cov_xy is None else cov_xy[keep]
    else:
        y_fit = y

    def model(inertial, *params):
        return law.curve(inertial, dict(zip(law.parameters, params, strict=True)))

    return _fit(model, x, y_fit, sigma, law.fit_start(data.inertial, y), law.parameters, what,
                bounds=law.fit_bounds(data.inertial, y), sigma_x=sigma_x, cov_xy=cov_xy)


def fit_rheology(
    frame: pd.DataFrame, e_n: str, i_star: float = laws.I_STAR, partial: bool = False
) -> dict:
    """A fit of every registered law for one restitution coefficient; the YAML-ready dict.

    With ``partial=True`` a law that cannot be fitted (too few angles, none at all, no
    convergence, parameters not determined or outside the law's domain) is left out and the
    reason recorded under ``fit_info.<law>.skipped``, even if that leaves no law: the fit file
    then says why each law is missing (a config with too few angles still runs).
    """
    missing = [c for c in NEEDED if c not in frame.columns]
    if missing:
        raise ValueError(f"steady data lack column(s) {', '.join(missing)}; need {NEEDED}")
    if len(frame) == 0:
        if not partial:
            raise ValueError("no steady rows to fit")
        reason = "no case to fit (every case was left out, see fit_info.left_out)"
        return {"rheology": {}, "uncertainty": {}, "covariance": {},
                "fit_info": {"e_n": e_n, "angles_deg": [],
                             **{law: {"skipped": reason} for law in LAWS}}}
    frame = frame.sort_values("I_bulk")
    inertial = frame["I_bulk"].to_numpy(dtype=float)
    values = frame[list(NEEDED)].to_numpy(dtype=float)
    if not np.isfinite(values).all():
        raise ValueError(f"steady data hold non-finite values in {NEEDED}")
    if np.any(inertial <= 0):
        raise ValueError("I_bulk must be > 0 for the fits")
    data = FitData(
        inertial=inertial, theta=frame["theta_deg"].to_numpy(dtype=float),
        values={k: frame[c].to_numpy(dtype=float) for k, c in KIND_COLUMNS.items()},
        sigma={k: _sigma(frame, c) for k, c in KIND_COLUMNS.items()},
        sigma_inertial=_sigma(frame, "I_bulk"),
        cov_inertial={k: _covariance(frame, c) for k, c in KIND_COVARIANCES.items()},
    )
    info: dict = {"e_n": e_n, "angles_deg": sorted(float(t) for t in data.theta)}
    if data.sigma_inertial is None:
        info["effective_variance"] = "off: no I_bulk_err, or one <= 0 (I taken as exact)"
    rheology: dict = {}
    uncertainty: dict = {}
    covariance: dict = {}
    for name, law in LAWS.items():
        try:
            result = _fit_law(law, data, i_star)
            info[name] = result.info
            check_admissible(name, result.value, i_star)
            check_determined(name, result.value, result.error)
        except (ValueError, RuntimeError) as exc:
            if not partial:
                raise
            info[name] = {"skipped": str(exc)}
            if isinstance(exc, TooFewPoints):
                info[name]["too_few_points"] = True
            continue
        rheology[name] = {e_n: result.value}
        uncertainty[name] = {e_n: result.error}
        covariance[name] = {e_n: result.covariance_entry()}
    if not rheology and not partial:
        raise ValueError(f"no law could be fitted: {info}")
    for name in rheology:  # the switch of Eq. 13 is the law's, not one e_n's
        if "I_star" in LAWS[name].optional:
            rheology[name] = {"I_star": i_star, **rheology[name]}
    return {"rheology": rheology, "uncertainty": uncertainty, "covariance": covariance,
            "fit_info": info}
