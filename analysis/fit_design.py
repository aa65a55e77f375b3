"""Which steady angles can determine each law's fit: the linearised 1-sigma of every parameter
before any DEM runs (the planning side of analysis.fits, Tables I-IV).

A weighted least-squares fit of y_i = f(I_i; p) with absolute sigmas s_i (what
:func:`analysis.fits.fit_rheology` does with steady.csv's standard errors) has, near its
optimum, the parameter covariance

    C = (J^T W J)^-1,   J_ik = d f(I_i; p) / d p_k,   W = diag(1 / s_i^2),

the inverse Fisher information of Gaussian errors, and what ``curve_fit`` reports for data on
the curve. Evaluated at the paper's parameters and at the I the paper's model reaches at each
planned angle, its diagonal says whether a set of steady angles can determine each parameter
by the fits' own test (1-sigma below the value's magnitude). It assumes the DEM follows the
law's shape; a fitted law far from the paper's has another Jacobian (compare the real fit).
With the I's own 1-sigmas (and their covariances with the values) given, s_i is the
effective sigma the fits use (:func:`analysis.fits.effective_sigma`, at the law's slope for
the paper's parameters).

The N1 law is fitted in two pieces as :func:`analysis.fits._n1_law` does: the quadratic
(A, B, C) to the points above I*, K the weighted mean of those at or below it (or, with none
there, the quadratic at I*). The linear law sees only angles up to its ``fit_max_theta``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from continuum.laws import LAWS, Law, get_law

from . import laws as n1_laws
from .fits import effective_sigma

#: relative step of the central differences of the Jacobian (absolute for a zero parameter)
JACOBIAN_STEP = 1e-6


def jacobian(law: Law, params: Mapping[str, float], inertial: np.ndarray) -> np.ndarray:
    """d law(I_i) / d p_k by central differences, rows over ``inertial``, columns over the
    law's parameters."""
    inertial = np.asarray(inertial, dtype=float)
    columns = []
    for name in law.parameters:
        step = JACOBIAN_STEP * max(abs(float(params[name])), 1.0)
        up, down = dict(params), dict(params)
        up[name] = float(params[name]) + step
        down[name] = float(params[name]) - step
        columns.append((law.curve(inertial, up) - law.curve(inertial, down)) / (2.0 * step))
    return np.column_stack(columns)


def _inverse_information(j: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """(J^T W J)^-1; infinite where the data do not fix a parameter combination."""
    information = (j / sigma[:, None] ** 2).T @ j
    k = information.shape[0]
    if j.shape[0] < k or np.linalg.matrix_rank(information) < k:
        return np.full((k, k), np.inf)
    return np.linalg.inv(information)


def _check_points(inertial: np.ndarray, sigma: np.ndarray) -> None:
    if inertial.shape != sigma.shape or inertial.ndim != 1:
        raise ValueError(f"one sigma per point needed: {inertial.shape} I against "
                         f"{sigma.shape} sigmas")
    if not (np.isfinite(inertial).all() and (inertial > 0).all()):
        raise ValueError(f"I must be finite and > 0, got {inertial.tolist()}")
    if not (np.isfinite(sigma).all() and (sigma > 0).all()):
        raise ValueError(f"sigmas must be finite and > 0, got {sigma.tolist()}")


def linearised_covariance(name: str, params: Mapping[str, float], inertial: Sequence[float],
                          sigma: Sequence[float], i_star: float = n1_laws.I_STAR,
                          inertial_sigma: Sequence[float] | None = None,
                          inertial_cov: Sequence[float] | None = None) -> np.ndarray:
    """The covariance of the fitted parameters of law ``name`` (order: the law's parameters)
    for points at ``inertial`` with 1-sigma ``sigma`` (and I's own 1-sigma
    ``inertial_sigma`` and covariance ``inertial_cov`` with the value: effective sigmas); see
    the module docstring."""
    law = get_law(name)
    inertial, sigma = np.asarray(inertial, dtype=float), np.asarray(sigma, dtype=float)
    _check_points(inertial, sigma)
    if inertial_sigma is not None:
        inertial_sigma = np.asarray(inertial_sigma, dtype=float)
        if inertial_sigma.shape != inertial.shape or not (
                np.isfinite(inertial_sigma).all() and (inertial_sigma >= 0).all()):
            raise ValueError(f"one finite I sigma >= 0 per point needed, got "
                             f"{inertial_sigma.tolist()} for {inertial.size} points")
        inertial_cov = np.zeros_like(inertial) if inertial_cov is None else \
            np.asarray(inertial_cov, dtype=float)
        if inertial_cov.shape != inertial.shape or not np.isfinite(inertial_cov).all():
            raise ValueError(f"one finite I covariance per point needed, got "
                             f"{inertial_cov.tolist()} for {inertial.size} points")
    missing = [p for p in law.parameters if p not in params]
    if missing:
        raise ValueError(f"{name}: parameters {', '.join(missing)} missing from {dict(params)}")
    if law.kind != "n1":
        if inertial_sigma is not None:  # the registry's analytic df/dI at the given law
            slope = law.derivative(inertial, **{p: params[p] for p in law.parameters})
            sigma = effective_sigma(slope, sigma, inertial_sigma, inertial_cov)
        return _inverse_information(jacobian(law, params, inertial), sigma)
    high = inertial > i_star
    # A I^2 + B I + C is linear in its parameters: its Jacobian is exact
    j = np.column_stack([inertial[high] ** 2, inertial[high], np.ones(high.sum())])
    sigma_high = sigma[high]
    if inertial_sigma is not None:
        slope = 2.0 * params["A"] * inertial[high] + params["B"]
        sigma_high = effective_sigma(slope, sigma_high, inertial_sigma[high],
                                     inertial_cov[high])
    cov = np.zeros((4, 4))
    cov[:3, :3] = _inverse_information(j, sigma_high)
    if (~high).any():
        cov[3, 3] = 1.0 / np.sum(1.0 / sigma[~high] ** 2)
    else:
        grad = np.array([i_star**2, i_star, 1.0])
        cov[3, :3] = cov[:3, 3] = grad @ cov[:3, :3]
        cov[3, 3] = float(grad @ cov[:3, :3] @ grad)
    return cov


@dataclass(frozen=True)
class ParameterForecast:
    """One parameter of one law: the value assumed, its predicted 1-sigma, and the fits'
    test (1-sigma below |value|)."""

    law: str
    parameter: str
    value: float
    sigma: float
    n_points: int

    @property
    def relative(self) -> float:
        return self.sigma / abs(self.value) if self.value else np.inf

    @property
    def determined(self) -> bool:
        return bool(np.isfinite(self.sigma) and self.sigma < abs(self.value))


def forecast(laws_params: Mapping[str, Mapping[str, float]], theta_deg: Sequence[float],
             inertial: Sequence[float], sigma: Mapping[str, Sequence[float]] | None,
             i_star: float = n1_laws.I_STAR, inertial_sigma: Sequence[float] | None = None,
             inertial_cov: Mapping[str, Sequence[float]] | None = None
             ) -> list[ParameterForecast]:
    """Predicted 1-sigma of every parameter of every law in ``laws_params`` (name ->
    parameters) for steady points at angles ``theta_deg`` with inertial numbers ``inertial``;
    ``sigma[kind]`` (kind: mu, phi, n1) the 1-sigma of each point's value of that kind, and
    optionally ``inertial_sigma`` each point's 1-sigma of I and ``inertial_cov[kind]`` its
    covariance with the value (then effective sigmas; a kind absent there: covariance 0).
    ``sigma=None``: no sigma to forecast with, every 1-sigma NaN (the points still counted)."""
    theta = np.asarray(theta_deg, dtype=float)
    inertial = np.asarray(inertial, dtype=float)
    rows = []
    for name, params in laws_params.items():
        law = LAWS[name]
        if sigma is not None and law.kind not in sigma:
            raise ValueError(f"no sigmas of kind {law.kind!r} for law {name}")
        keep = np.ones(theta.size, bool) if law.fit_max_theta is None \
            else theta <= law.fit_max_theta + 1e-9
        if sigma is None:
            cov = np.full((len(law.parameters),) * 2, np.nan)
        elif keep.sum() == 0:
            cov = np.full((len(law.parameters),) * 2, np.inf)
        else:
            s = np.asarray(sigma[law.kind], dtype=float)
            s_i, c_i = inertial_sigma, (inertial_cov or {}).get(law.kind)
            cov = linearised_covariance(
                name, params, inertial[keep], s[keep], i_star,
                None if s_i is None else np.asarray(s_i, dtype=float)[keep],
                None if c_i is None else np.asarray(c_i, dtype=float)[keep])
        err = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        rows += [ParameterForecast(name, p, float(params[p]), float(e), int(keep.sum()))
                 for p, e in zip(law.parameters, err, strict=True)]
    return rows
