"""The constitutive laws as the analysis evaluates them on DEM data.

One copy of each law lives in :mod:`continuum.rheology` (equation numbers there), declared
once in the law registry (:mod:`continuum.laws`) that :mod:`analysis.fits` and the figures
read; the fits use exactly the functions the continuum solver evaluates, so a fitted file
plugs into a scene unchanged. Re-exported here for the analysis' users; only the upper
branch of the N1/P law is added, because the fit determines A, B, C from the data above I*
alone (Eq. 13).
"""

from __future__ import annotations

import numpy as np

from continuum.rheology import mu_jfp, mu_linear, mu_mk, n1_ratio, phi_dilatancy

__all__ = ["I_STAR", "mu_jfp", "mu_linear", "mu_mk", "n1_over_p", "n1_quadratic",
           "phi_dilatancy"]

#: The paper fixes the switch of the N1/P law at I* = 0.1 (Eq. 13).
I_STAR = 0.1


def n1_quadratic(inertial: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    """Upper branch of f(I) = N1/P: A I^2 + B I + C for I > I* (Eq. 13)."""
    inertial = np.asarray(inertial, dtype=float)
    return (a * inertial + b) * inertial + c


def n1_over_p(
    inertial: np.ndarray, a: float, b: float, c: float, k: float, i_star: float = I_STAR
) -> np.ndarray:
    """f(I) with the paper's literal switch at I* (Eq. 13), as the DEM data are binned."""
    return n1_ratio(inertial, a, b, c, k, I_star=i_star, continuous=False)
