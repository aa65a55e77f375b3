"""Constitutive laws fitted by :mod:`analysis.fits`, as plain numpy functions (Section III).

Equation numbers refer to the paper (../shared/paper/): linear mu(I) of Parez et al.
(Sec. IV A), JFP (Eq. 7), MK (Eq. 8), dilatancy (Eq. 9), N1/P = f(I) (Eq. 12).
"""

from __future__ import annotations

import numpy as np

#: The paper fixes the switch of the N1/P law at I* = 0.1 (Eq. 12).
I_STAR = 0.1


def mu_linear(inertial: np.ndarray, tan_theta_r: float, b: float) -> np.ndarray:
    """mu(I) = tan(theta_r) + b I (Sec. IV A, Fig. 3a)."""
    return tan_theta_r + b * np.asarray(inertial, dtype=float)


def mu_jfp(inertial: np.ndarray, mu_s: float, mu_m: float, i0: float) -> np.ndarray:
    """JFP: mu = mu_s + (mu_m - mu_s) / (1 + I0 / I) (Eq. 7)."""
    inertial = np.asarray(inertial, dtype=float)
    return mu_s + (mu_m - mu_s) * inertial / (inertial + i0)


def mu_mk(inertial: np.ndarray, mu_s: float, c1: float, c2: float, i0: float) -> np.ndarray:
    """MK: mu = mu_s + (c1 - c2 I) / (1 + I0 / I) (Eq. 8)."""
    inertial = np.asarray(inertial, dtype=float)
    return mu_s + (c1 - c2 * inertial) * inertial / (inertial + i0)


def phi_dilatancy(inertial: np.ndarray, phi_max: float, a: float, alpha: float) -> np.ndarray:
    """Dilatancy law phi = phi_max - a I^alpha (Eq. 9)."""
    return phi_max - a * np.power(np.asarray(inertial, dtype=float), alpha)


def n1_quadratic(inertial: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    """Upper branch of f(I) = N1/P: A I^2 + B I + C for I > I* (Eq. 12b)."""
    inertial = np.asarray(inertial, dtype=float)
    return (a * inertial + b) * inertial + c


def n1_over_p(
    inertial: np.ndarray, a: float, b: float, c: float, k: float, i_star: float = I_STAR
) -> np.ndarray:
    """f(I) = K for I <= I*, A I^2 + B I + C above (Eq. 12)."""
    inertial = np.asarray(inertial, dtype=float)
    return np.where(inertial <= i_star, k, n1_quadratic(inertial, a, b, c))
