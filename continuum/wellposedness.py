"""1D well-posedness diagnostic: the sign of d tau / d gdot at fixed depth.

Linearising phi v_t = phi sin(theta) + d tau / dy about a state gives a diffusion equation for
the perturbation with coefficient D = d tau / d gdot taken at fixed depth (fixed sigma_yy).
With tau = mu(I) P(I), P = 2 sigma_yy / (2 - f(I)) (Eqs. 11, 16) and I = I(gdot, sigma_yy)
(Eqs. 12, 14):

    D = dI/dgdot * [ mu'(I) P + mu(I) dP/dI ],   dP/dI = 2 sigma_yy f'(I) / (2 - f(I))^2.

D > 0 is forward diffusion (well-posed); D < 0 is backward-parabolic: the linear problem is
ill-posed and results stop converging with the grid. Without N1, D = mu'(I) sqrt(sigma_yy),
so MK without N1 (Eq. 9) turns ill-posed exactly where mu_mk has its maximum,
I_c = -I0 + sqrt(I0^2 + c1 I0 / c2) (0.775 for e_n = 0.5). With N1, the growth of P with I
(f' > 0) adds mu f' / (2 - f) to mu' and keeps D > 0 over 0 < I < I_max for the paper's tables.
At the free surface (sigma_yy = 0) D = 0: a degenerate, not a backward, diffusion; those
points are not flagged.
"""

# ruff: noqa: E741  (I is the paper's inertial number)
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from continuum.inertial import n1_parameters
from continuum.rheology import dn1_ratio_dI, n1_ratio

FloatArray = NDArray[np.float64]
LawOrValues = Callable[[FloatArray], FloatArray] | ArrayLike

__all__ = [
    "dtau_dgdot",
    "critical_inertial_number_mk",
    "ill_posed_region",
    "IllPosedRegion",
]


def _values(law: LawOrValues, I: FloatArray) -> FloatArray:
    out = law(I) if callable(law) else law
    return np.broadcast_to(np.asarray(out, dtype=float), I.shape)


def dtau_dgdot(
    I: ArrayLike,
    dI_dgdot: ArrayLike,
    hydrostatic: ArrayLike,
    mu: LawOrValues,
    dmu_dI: LawOrValues,
    n1: Mapping[str, Any] | None = None,
) -> FloatArray:
    """d tau / d gdot at fixed depth (the diffusion coefficient of the linearised problem).

    ``I`` and ``dI_dgdot`` as returned by ``continuum.inertial.inertial_number`` with the same
    ``n1``; ``mu`` and ``dmu_dI`` are callables of I or their values at ``I``. Where f(I) = 2
    to round-off (I = I_max with N1) the value is +inf, at sigma_yy = 0 it is 0.
    """
    I_arr, dI, s = np.broadcast_arrays(
        np.asarray(I, dtype=float),
        np.asarray(dI_dgdot, dtype=float),
        np.asarray(hydrostatic, dtype=float),
    )
    m = _values(mu, I_arr)
    dm = _values(dmu_dI, I_arr)
    if n1 is None:
        return dI * dm * s
    p = n1_parameters(n1)
    args = (p["A"], p["B"], p["C"], p["K"], p["I_star"], p["continuous"])
    f = n1_ratio(I_arr, *args)
    df = dn1_ratio_dI(I_arr, *args)
    room = 2.0 - f
    with np.errstate(divide="ignore", invalid="ignore"):
        P = 2.0 * s / room
        dP = 2.0 * s * df / room**2
        D = dI * (dm * P + m * dP)
    # at I = I_max to round-off (f = 2: the free-surface limit) P diverges with I while
    # dI/dgdot -> 0; the product is returned as +inf (P grows without bound: not ill-posed)
    return np.where(np.isfinite(D), D, np.where(s > 0, np.inf, 0.0))


def critical_inertial_number_mk(mu_s: float, c1: float, c2: float, I0: float) -> float:
    """Where mu_mk (Eq. 9) has its maximum: I_c = -I0 + sqrt(I0^2 + c1 I0 / c2).

    Returns inf when c2 <= 0 (and c1 > 0): mu_mk then increases for all I.
    """
    if not I0 > 0:
        raise ValueError(f"I0 must be > 0, got {I0}")
    if c2 <= 0:
        if c1 > 0:
            return math.inf
        raise ValueError(f"mu_mk with c1={c1} <= 0 and c2={c2} <= 0 has no maximum at I > 0")
    arg = I0 * I0 + c1 * I0 / c2
    if arg <= I0 * I0:
        return 0.0
    return -I0 + math.sqrt(arg)


@dataclass(frozen=True)
class IllPosedRegion:
    """Where d tau / d gdot <= 0 with sigma_yy > 0, over a profile."""

    mask: NDArray[np.bool_]
    dtau_dgdot: FloatArray
    intervals: tuple[tuple[float, float], ...]  # (y_first, y_last) of each run (or indices)

    @property
    def any(self) -> bool:
        return bool(self.mask.any())

    @property
    def fraction(self) -> float:
        return float(self.mask.mean()) if self.mask.size else 0.0


def ill_posed_region(
    I: ArrayLike,
    dI_dgdot: ArrayLike,
    hydrostatic: ArrayLike,
    mu: LawOrValues,
    dmu_dI: LawOrValues,
    n1: Mapping[str, Any] | None = None,
    y: ArrayLike | None = None,
) -> IllPosedRegion:
    """Flag the points of a 1D profile where d tau / d gdot <= 0 (backward diffusion).

    Points at the free surface (sigma_yy = 0) are degenerate, not flagged. ``intervals`` lists
    each contiguous run as (y of its first point, y of its last point); without ``y`` the
    point indices are used.
    """
    D = dtau_dgdot(I, dI_dgdot, hydrostatic, mu, dmu_dI, n1)
    s = np.broadcast_to(np.asarray(hydrostatic, dtype=float), D.shape)
    if D.ndim != 1:
        raise ValueError("ill_posed_region expects one profile (1D arrays)")
    mask = (D <= 0.0) & (s > 0.0)
    coord = np.arange(D.size, dtype=float) if y is None else np.asarray(y, dtype=float)
    if coord.shape != D.shape:
        raise ValueError(f"y has shape {coord.shape}, the profile has {D.shape}")
    intervals = []
    padded = np.concatenate(([False], mask, [False])).astype(int)
    edges = np.diff(padded)
    for start, stop in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0], strict=True):
        intervals.append((float(coord[start]), float(coord[stop - 1])))
    return IllPosedRegion(mask=mask, dtau_dgdot=D, intervals=tuple(intervals))
