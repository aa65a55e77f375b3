"""Exact steady, uniform chute flow of every model of Section III (a reference for the solver).

Dimensionless (d = g = rho_p = 1). At steady state the momentum balance (Eq. 1) gives
tau = phi sin(theta) (h - y), and with tau = mu(I) P, P = 2 phi cos(theta) (h - y) / (2 - f(I))
(Eqs. 5, 11, 16) the depth cancels: the inertial number is uniform and solves

    2 mu(I) / (2 - f(I)) = tan(theta)        (mu(I) = tan(theta) without N1).

phi = phi(I) (Eq. 10) is then uniform too, the layer height follows from the integral mass
balance h = h_min phi_max / phi(I) (Algorithm 1) when layer dilation is on, and the shear rate
gdot = I sqrt(P) = I sqrt(2 phi cos(theta) (h - y) / (2 - f)) integrates to the Bagnold profile

    v(y) = v_slip + (2/3) I sqrt(2 phi cos(theta) / (2 - f)) (h^1.5 - (h - y)^1.5),

so v_surface = v_slip + (2/3) k h^1.5 and v_avg = v_slip + (2/5) k h^1.5 with
k = I sqrt(2 phi cos(theta) / (2 - f)).

Root choice. The balance is solved on I in [0, I_max) (I_max: f(I_max) = 2 with N1, else 1e6)
by scanning a geometric grid for the first sign change of 2 mu / (2 - f) - tan(theta) from
below and refining it with ``scipy.optimize.brentq``. That first root is on a branch where the
stress grows with I; further roots (e.g. MK without N1 on the falling side of its maximum,
where the 1D problem is ill-posed) are listed in ``SteadyState.other_roots`` but not used.
"""

# ruff: noqa: E741  (I is the paper's inertial number)
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

FloatArray = NDArray[np.float64]
LawOfI = Callable[[FloatArray], FloatArray]

__all__ = ["NoSteadyState", "SteadyState", "steady_state", "I_SEARCH_MAX"]

I_SEARCH_MAX = 1.0e6


class NoSteadyState(ValueError):
    """The steady balance 2 mu(I) / (2 - f(I)) = tan(theta) has no (usable) root; see the text."""


@dataclass(frozen=True)
class SteadyState:
    """Exact steady uniform state: bulk values and the Bagnold profile (``velocity``)."""

    theta_deg: float
    I: float
    phi: float
    h: float
    P_over_depth: float  # P / (h - y) = 2 phi cos(theta) / (2 - f(I))
    v_surface: float
    v_avg: float
    v_slip: float
    mu: float = math.nan
    f: float = 0.0
    other_roots: tuple[float, ...] = field(default=())

    def shear_rate(self, y: ArrayLike) -> FloatArray:
        """gdot(y) = I sqrt(P(y)) with y the height above the base, 0 <= y <= h."""
        depth = self.h - self._check_y(y)
        return self.I * np.sqrt(self.P_over_depth * depth)

    def velocity(self, y: ArrayLike) -> FloatArray:
        """Bagnold profile v(y) = v_slip + (2/3) k (h^1.5 - (h - y)^1.5), y above the base."""
        depth = self.h - self._check_y(y)
        k = self.I * math.sqrt(self.P_over_depth)
        return self.v_slip + (2.0 / 3.0) * k * (self.h**1.5 - depth**1.5)

    def _check_y(self, y: ArrayLike) -> FloatArray:
        arr = np.asarray(y, dtype=float)
        tol = 1e-12 * self.h
        if np.any(arr < -tol) or np.any(arr > self.h + tol):
            raise ValueError(f"y must lie in [0, h] = [0, {self.h}]")
        return np.clip(arr, 0.0, self.h)


def _check_angle(theta_deg: float) -> None:
    if not (math.isfinite(theta_deg) and 0.0 < theta_deg < 90.0):
        raise ValueError(f"theta_deg must lie in (0, 90), got {theta_deg}")


def _ratio(mu: LawOfI, f: LawOfI | None, I: FloatArray) -> FloatArray:
    m = np.asarray(mu(I), dtype=float)
    if f is None:
        return m
    return 2.0 * m / (2.0 - np.asarray(f(I), dtype=float))


def _search_grid(f: LawOfI | None) -> tuple[FloatArray, float]:
    grid = np.concatenate(([0.0], np.geomspace(1e-10, I_SEARCH_MAX, 4001)))
    if f is None:
        return grid, I_SEARCH_MAX
    room = 2.0 - np.asarray(f(grid), dtype=float)
    if room[0] <= 0:
        raise NoSteadyState("f(0) >= 2: the pressure of Eq. 11 is not positive")
    bad = np.nonzero(room <= 0)[0]
    if bad.size == 0:
        return grid, I_SEARCH_MAX
    k = bad[0]
    i_max = brentq(lambda x: 2.0 - float(f(np.asarray(x))), grid[k - 1], grid[k], xtol=1e-15)
    below = grid[grid < i_max]
    near = i_max * (1.0 - np.geomspace(1e-1, 1e-13, 60))
    grid = np.unique(np.concatenate((below, near[near > below[-1]])))
    return grid, i_max


def _balance_roots(mu: LawOfI, f: LawOfI | None, tan_t: float
                   ) -> tuple[float, tuple[float, ...]]:
    """The inertial number of the steady balance 2 mu(I) / (2 - f(I)) = tan(theta): the first
    root from below on the search grid, and the other exact roots (see the module text);
    NoSteadyState says why there is none."""
    grid, i_hi = _search_grid(f)
    G = _ratio(mu, f, grid) - tan_t
    if not np.all(np.isfinite(G[:-1])):
        raise NoSteadyState("2 mu(I) / (2 - f(I)) is not finite on the search range")
    if G[0] >= 0:
        raise NoSteadyState(
            f"no flow: tan(theta) = {tan_t:.6g} <= the yield ratio 2 mu(0) / (2 - f(0)) = "
            f"{G[0] + tan_t:.6g}, the layer stays at rest"
        )
    ups = np.nonzero((G[:-1] < 0) & (G[1:] >= 0))[0]
    if ups.size == 0:
        k = int(np.nanargmax(G))
        raise NoSteadyState(
            f"no steady state: tan(theta) = {tan_t:.6g} exceeds the largest value of "
            f"2 mu(I) / (2 - f(I)) = {G[k] + tan_t:.6g} (at I = {grid[k]:.4g}) on "
            f"0 <= I < {i_hi:.4g}; the flow keeps accelerating"
        )

    def balance(x: float) -> float:
        return float(_ratio(mu, f, np.asarray(x)) - tan_t)

    roots = []
    for k in ups:
        r = brentq(balance, grid[k], grid[k + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps)
        roots.append(r)
    downs = np.nonzero((G[:-1] >= 0) & (G[1:] < 0))[0]
    for k in downs:
        roots.append(brentq(balance, grid[k], grid[k + 1], xtol=1e-15))
    I = roots[0]
    if abs(balance(I)) > 1e-9 * tan_t:
        raise NoSteadyState(
            f"tan(theta) = {tan_t:.6g} falls into a jump of 2 mu(I) / (2 - f(I)) at I = {I:.6g} "
            f"(a discontinuous law such as the literal f(I) switch): no exact root"
        )
    others = tuple(sorted(r for r in roots[1:] if abs(balance(r)) <= 1e-9 * tan_t))
    return I, others


def steady_state(
    theta_deg: float,
    mu: LawOfI,
    f: LawOfI | None = None,
    phi: LawOfI | None = None,
    h_min: float = 50.0,
    phi_max: float = 0.82,
    v_slip: float = 0.0,
    dilation: bool = True,
) -> SteadyState:
    """Exact steady state at ``theta_deg`` for friction law ``mu`` (callable of I).

    ``f``: N1 / P law (None: no normal-stress difference). ``phi``: dilatancy law (None: constant
    phi = phi_max). ``h_min``: the layer height at rest (at phi_max); with ``dilation`` the
    steady height is h_min phi_max / phi(I), else h_min. ``v_slip``: base velocity added to the
    profile. Raises NoSteadyState (a ValueError) with the reason when there is no root: below
    the yield (tan(theta) <= 2 mu(0) / (2 - f(0))), above the supremum of 2 mu / (2 - f)
    (e.g. JFP with tan(theta) >= mu_m, MK without N1 above its maximum), or when tan(theta)
    falls into the jump of a discontinuous law (the literal f(I) switch).
    """
    _check_angle(theta_deg)
    for name, value in (("h_min", h_min), ("phi_max", phi_max)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0, got {value}")
    if not math.isfinite(v_slip):
        raise ValueError(f"v_slip must be finite, got {v_slip}")
    theta = math.radians(theta_deg)
    tan_t = math.tan(theta)
    I, others = _balance_roots(mu, f, tan_t)
    f_val = 0.0 if f is None else float(f(np.asarray(I)))
    phi_val = phi_max if phi is None else float(phi(np.asarray(I)))
    if not 0.0 < phi_val <= 1.0:
        raise NoSteadyState(f"phi(I = {I:.6g}) = {phi_val:.6g} is not a solids fraction")
    h = h_min * phi_max / phi_val if (dilation and phi is not None) else h_min
    p_over_depth = 2.0 * phi_val * math.cos(theta) / (2.0 - f_val)
    k_bagnold = I * math.sqrt(p_over_depth)
    return SteadyState(
        theta_deg=float(theta_deg),
        I=float(I),
        phi=phi_val,
        h=float(h),
        P_over_depth=p_over_depth,
        v_surface=v_slip + (2.0 / 3.0) * k_bagnold * h**1.5,
        v_avg=v_slip + 0.4 * k_bagnold * h**1.5,
        v_slip=float(v_slip),
        mu=float(mu(np.asarray(I))),
        f=f_val,
        other_roots=others,
    )
