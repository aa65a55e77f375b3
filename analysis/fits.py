"""Fits of the rheological laws to steady bulk data over all angles of one e_n (Sec. III-IV).

Input: one row per angle with ``theta_deg, I_bulk, mu_bulk, phi_bulk, N1_over_P_bulk`` and
optional standard errors ``*_err`` (columns of steady.csv). Each fit uses
``scipy.optimize.curve_fit``; with errors given they are used as absolute sigmas, otherwise
the parameter covariance is scaled by the residuals. Output follows the ``rheology:``
section of chuteflow/data/paper_values.yaml, plus a parallel ``uncertainty:`` section
(1-sigma) and ``fit_info:``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import pandas as pd
from scipy.optimize import OptimizeWarning, curve_fit

from continuum.rheology import validate_n1_parameters

from . import laws

LINEAR_MAX_THETA = 28.0  # the paper fits the linear law to theta <= 28 deg only (Fig. 3a)
NEEDED = ("theta_deg", "I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk")
LAWS = ("linear", "jfp", "mk", "dilatancy", "normal_stress_difference")


def _sigma(frame: pd.DataFrame, column: str) -> np.ndarray | None:
    err = f"{column}_err"
    if err in frame.columns:
        values = frame[err].to_numpy(dtype=float)
        if np.all(values > 0):
            return values
    return None


def _fit(
    law: Callable[..., np.ndarray],
    x: np.ndarray,
    y: np.ndarray,
    sigma: np.ndarray | None,
    p0: list[float],
    names: tuple[str, ...],
    what: str,
    bounds: tuple = (-np.inf, np.inf),
) -> tuple[dict, dict, dict]:
    if x.size < len(p0) + 1:
        raise ValueError(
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
    return (
        {n: round(float(v), 6) for n, v in zip(names, params, strict=True)},
        {n: round(float(v), 6) for n, v in zip(names, err, strict=True)},
        info,
    )


def _n1_law(inertial, ratio, s_n1, i_star):
    """N1/P = K below I*, quadratic above (Eq. 12): (values, errors, info)."""
    sel = None if s_n1 is None else s_n1[inertial > i_star]
    high = inertial > i_star
    quad, quad_err, info = _fit(
        laws.n1_quadratic, inertial[high], ratio[high], sel, [0.1, 0.4, -0.1],
        ("A", "B", "C"), f"N1/P quadratic (I > {i_star:g})",
    )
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
        info["K_from"] = f"mean of {int(below.sum())} point(s) with I <= {i_star:g}"
    else:
        k = float(laws.n1_quadratic(i_star, *quad.values()))
        k_err = 0.0
        info["K_from"] = f"no point with I <= {i_star:g}: K set to the quadratic at I*"
    return {**quad, "K": round(k, 6)}, {**quad_err, "K": round(k_err, 6)}, info


def _require(condition: bool, law: str, what: str, value: dict) -> None:
    if not condition:
        raise ValueError(f"fitted {law} parameters {value} are outside the law's domain: {what}")


def check_admissible(name: str, value: dict, i_star: float = laws.I_STAR) -> None:
    """Refuse fitted parameters the continuum model cannot use (Eqs. 8-10, 13).

    A least-squares fit over a handful of angles can wander off (mu_s < 0, a friction that
    falls from I = 0, an N1 law that never reaches 2): such a law is reported, not written.
    """
    if name == "linear":
        _require(value["b"] > 0, "linear", "b > 0", value)
    elif name == "jfp":
        _require(0 <= value["mu_s"] < value["mu_m"] and value["I0"] > 0, "JFP",
                 "0 <= mu_s < mu_m, I0 > 0", value)
    elif name == "mk":
        _require(value["mu_s"] >= 0 and value["c1"] > 0 and value["I0"] > 0, "MK",
                 "mu_s >= 0, c1 > 0, I0 > 0", value)
    elif name == "dilatancy":
        _require(0 < value["phi_max"] <= 1 and value["a"] > 0 and value["alpha"] > 0,
                 "dilatancy", "0 < phi_max <= 1, a > 0, alpha > 0", value)
    elif name == "normal_stress_difference":
        try:
            validate_n1_parameters(value["A"], value["B"], value["C"], value["K"], i_star)
        except ValueError as exc:
            raise ValueError(f"fitted N1 law {value} is outside its domain: {exc}") from None


def check_determined(name: str, value: dict, error: dict) -> None:
    """Refuse a fit whose covariance could not be estimated (an infinite 1-sigma).

    E.g. two angles at the same I: the data fix a combination, not each parameter; such a
    law is reported with its reason, never written with ``.inf`` errors.
    """
    loose = [k for k, e in error.items() if not np.isfinite(e)]
    if loose:
        raise ValueError(f"{name} fit: parameter(s) {', '.join(loose)} not determined (singular "
                         f"covariance; values {value})")


def fit_rheology(
    frame: pd.DataFrame, e_n: str, i_star: float = laws.I_STAR, partial: bool = False
) -> dict:
    """All five fits for one restitution coefficient; returns the YAML-ready dict.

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
        return {"rheology": {}, "uncertainty": {},
                "fit_info": {"e_n": e_n, "angles_deg": [],
                             **{law: {"skipped": reason} for law in LAWS}}}
    frame = frame.sort_values("I_bulk")
    inertial = frame["I_bulk"].to_numpy(dtype=float)
    values = frame[list(NEEDED)].to_numpy(dtype=float)
    if not np.isfinite(values).all():
        raise ValueError(f"steady data hold non-finite values in {NEEDED}")
    if np.any(inertial <= 0):
        raise ValueError("I_bulk must be > 0 for the fits")
    mu = frame["mu_bulk"].to_numpy(dtype=float)
    phi = frame["phi_bulk"].to_numpy(dtype=float)
    ratio = frame["N1_over_P_bulk"].to_numpy(dtype=float)
    theta = frame["theta_deg"].to_numpy(dtype=float)
    s_mu, s_phi, s_n1 = (_sigma(frame, c) for c in ("mu_bulk", "phi_bulk", "N1_over_P_bulk"))
    info: dict = {"e_n": e_n, "angles_deg": sorted(float(t) for t in theta)}
    low = theta <= LINEAR_MAX_THETA
    mu_lo, mu_hi = float(mu.min()), float(mu.max())
    jobs = {
        "linear": lambda: _fit(
            laws.mu_linear, inertial[low], mu[low], None if s_mu is None else s_mu[low],
            [mu_lo, 1.0], ("tan_theta_r", "b"),
            f"linear mu(I) (theta <= {LINEAR_MAX_THETA:g} deg)",
        ),
        "jfp": lambda: _fit(
            laws.mu_jfp, inertial, mu, s_mu, [mu_lo, mu_hi, 0.3], ("mu_s", "mu_m", "I0"), "JFP",
            bounds=([-np.inf, -np.inf, 1e-6], [np.inf, np.inf, np.inf]),
        ),
        "mk": lambda: _fit(
            laws.mu_mk, inertial, mu, s_mu, [mu_lo, mu_hi - mu_lo, 0.1, 0.3],
            ("mu_s", "c1", "c2", "I0"), "MK",
            bounds=([-np.inf, -np.inf, -np.inf, 1e-6], [np.inf, np.inf, np.inf, np.inf]),
        ),
        "dilatancy": lambda: _fit(
            laws.phi_dilatancy, inertial, phi, s_phi, [float(phi.max()) + 0.01, 0.3, 1.0],
            ("phi_max", "a", "alpha"), "dilatancy",
            bounds=([0.0, -np.inf, 1e-3], [1.0, np.inf, 10.0]),
        ),
        "normal_stress_difference": lambda: _n1_law(inertial, ratio, s_n1, i_star),
    }
    rheology: dict = {}
    uncertainty: dict = {}
    for name, job in jobs.items():
        try:
            value, error, info[name] = job()
            check_admissible(name, value, i_star)
            check_determined(name, value, error)
        except (ValueError, RuntimeError) as exc:
            if not partial:
                raise
            info[name] = {"skipped": str(exc)}
            continue
        rheology[name] = {e_n: value}
        uncertainty[name] = {e_n: error}
    if not rheology and not partial:
        raise ValueError(f"no law could be fitted: {info}")
    if "normal_stress_difference" in rheology:
        rheology["normal_stress_difference"] = {"I_star": i_star, **rheology[
            "normal_stress_difference"]}
    return {"rheology": rheology, "uncertainty": uncertainty, "fit_info": info}
