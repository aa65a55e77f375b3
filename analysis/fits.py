"""Fits of the rheological laws to steady bulk data over all angles of one e_n (Sec. III-IV).

Input: one row per angle with ``theta_deg, I_bulk, mu_bulk, phi_bulk, N1_over_P_bulk`` and
optional standard errors ``*_err`` (columns of steady.csv). Each fit uses
``scipy.optimize.curve_fit``; with errors given they are used as absolute sigmas, otherwise
the parameter covariance is scaled by the residuals. Output follows the ``rheology:``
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
) -> LawFit:
    if x.size < len(p0) + 1:
        raise TooFewPoints(
            f"{what} fit needs more than {len(p0)} points (angles), got {x.size}"
        )
    with warnings.catch_warnings():  # a singular covariance is a skip reason, just below
        warnings.simplefilter("ignore", OptimizeWarning)
        params, cov = curve_fit(
            law, x, y, p0=p0, sigma=sigma, absolute_sigma=sigma is not None, bounds=bounds,
            maxfev=20000,
        )
    err = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    if not np.isfinite(params).all():
        raise ValueError(f"{what} fit: parameters not finite: {params.tolist()}")
    resid = (y - law(x, *params)) / (sigma if sigma is not None else 1.0)
    dof = max(x.size - len(p0), 1)
    info: dict = {"n_points": int(x.size)}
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


def _n1_law(inertial, ratio, s_n1, i_star):
    """N1/P = K below I*, quadratic above (Eq. 12). K is estimated from other points than
    A, B, C, so its covariance with them is zero (or K is the quadratic at I*: then K is
    given the quadratic's variance there and the covariances that follow from it)."""
    sel = None if s_n1 is None else s_n1[inertial > i_star]
    high = inertial > i_star
    quad_fit = _fit(
        laws.n1_quadratic, inertial[high], ratio[high], sel, [0.1, 0.4, -0.1],
        ("A", "B", "C"), f"N1/P quadratic (I > {i_star:g})",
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


def _fit_law(law: Law, data: FitData, i_star: float) -> LawFit:
    """Fit one registered law: its start values and bounds from the registry; the N1 law by
    its two pieces (Eq. 13)."""
    y, sigma = data.values[law.kind], data.sigma[law.kind]
    if law.kind == "n1":
        return _n1_law(data.inertial, y, sigma, i_star)
    if law.fit_start is None:
        raise ValueError(f"{law.name}: the registry gives no fit start values")
    x, what = data.inertial, law.fit_label or law.short
    if law.fit_max_theta is not None:
        keep = data.theta <= law.fit_max_theta
        x, what = x[keep], f"{what} (theta <= {law.fit_max_theta:g} deg)"
        y_fit, sigma = y[keep], None if sigma is None else sigma[keep]
    else:
        y_fit = y

    def model(inertial, *params):
        return law.curve(inertial, dict(zip(law.parameters, params, strict=True)))

    return _fit(model, x, y_fit, sigma, law.fit_start(data.inertial, y), law.parameters, what,
                bounds=law.fit_bounds(data.inertial, y))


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
    )
    info: dict = {"e_n": e_n, "angles_deg": sorted(float(t) for t in data.theta)}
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
