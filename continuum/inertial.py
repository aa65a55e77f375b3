"""Inertial number from shear rate and depth (Eqs. 12, 14, 15) and the pressure (Eq. 11).

Dimensionless (d = g = rho_p = 1). ``hydrostatic`` is sigma_yy = phi_avg cos(theta) (h - y) of
Eq. 5, so it is >= 0 and vanishes at the free surface.

Without N1 (``n1=None``): P = sigma_yy and I = |gdot| / sqrt(sigma_yy) (Eq. 12). It is unbounded
at the free surface; this module caps it at ``i_cap`` (default 1e3, the caller may choose):
where |gdot| >= i_cap sqrt(sigma_yy) the result is I = i_cap and dI/dgdot = 0. At
sigma_yy = 0 and gdot = 0 it returns I = 0.

With N1 (``n1=dict(A=, B=, C=, K=, I_star=, continuous=)``): P = 2 sigma_yy / (2 - f(I))
(Eq. 11), and I solves I = |gdot| sqrt(2 - f(I)) / sqrt(2 sigma_yy) (Eq. 14).

* constant branch (f = K): I = |gdot| sqrt(2 - K) / sqrt(2 sigma_yy)                 (Eq. 15b)
* quadratic branch: A0 I^2 + B0 I + C0 = 0 with A0 = 2 sigma_yy + A gdot^2, B0 = B gdot^2,
  C0 = (C - 2) gdot^2 (Eq. 15a). Since C < 2, C0 < 0 < A0 and there is exactly one positive
  root, the '+' root of Eq. 15a. It is evaluated in the cancellation-free form
  I = 2 (2 - C) |gdot| / (B |gdot| + sqrt(B^2 gdot^2 + 4 (2 - C)(2 sigma_yy + A gdot^2))),
  which stays finite at sigma_yy = 0: I -> I_max, the root of f(I) = 2 (and dI/dgdot -> 0). At
  sigma_yy = 0 and gdot = 0 exactly the result is I = 0, dI/dgdot = 0 (I is discontinuous there).

Branch rule. The constant-branch candidate is tested first: if it is <= the switch point
(``continuum.rheology.n1_switch_point``) it is the answer, otherwise the quadratic root is.
With ``continuous=True`` (switch at I_c where the quadratic meets K) both branches agree at the
switch, so I(gdot) is single-valued, continuous and monotone. With ``continuous=False`` (the
paper's switch at I* = 0.1) f jumps up at I*, so I / sqrt(2 - f(I)) jumps up too and, for
|gdot| / sqrt(2 sigma_yy) in the gap (I* / sqrt(2 - K), I* / sqrt(2 - f(I*+))], Eq. 14 has *no*
self-consistent root. The rule above then returns the quadratic root, which lies just below
I* (for e_n = 0.5 I drops by about 1e-4 at the gap's start): I(gdot) is deterministic but
jumps down there, and in the gap P(I) from ``pressure`` (f = K, as I <= I*) is not the pressure
that was used to invert. This is the jump that stalls stiff integrators.
"""

# ruff: noqa: E741  (I is the paper's inertial number)
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from continuum.rheology import n1_ratio, n1_switch_point, validate_n1_parameters

FloatArray = NDArray[np.float64]

__all__ = ["inertial_number", "pressure", "n1_parameters", "DEFAULT_I_CAP"]

DEFAULT_I_CAP = 1.0e3

_N1_KEYS = ("A", "B", "C", "K")


def n1_parameters(n1: Mapping[str, Any]) -> dict[str, Any]:
    """Complete and check an N1 parameter mapping: A, B, C, K required; I_star, continuous."""
    missing = [k for k in _N1_KEYS if k not in n1]
    if missing:
        raise ValueError(f"N1 law parameters missing: {missing} (need A, B, C, K)")
    unknown = sorted(set(n1) - set(_N1_KEYS) - {"I_star", "continuous"})
    if unknown:
        raise ValueError(f"unknown N1 law parameters: {unknown}")
    out = {k: float(n1[k]) for k in _N1_KEYS}
    out["I_star"] = float(n1.get("I_star", 0.1))
    out["continuous"] = bool(n1.get("continuous", True))
    validate_n1_parameters(out["A"], out["B"], out["C"], out["K"], out["I_star"])
    return out


def _inputs(abs_gdot: ArrayLike, hydrostatic: ArrayLike) -> tuple[FloatArray, FloatArray]:
    g = np.asarray(abs_gdot, dtype=float)
    s = np.asarray(hydrostatic, dtype=float)
    if np.any(g < 0) or not np.all(np.isfinite(g)):
        raise ValueError("abs_gdot must be finite and >= 0 (pass |dv/dy|)")
    if np.any(s < 0) or not np.all(np.isfinite(s)):
        raise ValueError("hydrostatic (sigma_yy = phi_avg cos(theta) depth) must be finite, >= 0")
    return np.broadcast_arrays(g, s)


def inertial_number(
    abs_gdot: ArrayLike,
    hydrostatic: ArrayLike,
    n1: Mapping[str, Any] | None = None,
    i_cap: float = DEFAULT_I_CAP,
) -> tuple[FloatArray, FloatArray]:
    """Return (I, dI/d|gdot|) from |gdot| and sigma_yy (Eq. 12, or Eqs. 14-15 with N1).

    Both outputs are finite everywhere (see the module docstring for the free surface and the
    branch rule). ``i_cap`` applies only to ``n1=None``.
    """
    g, s = _inputs(abs_gdot, hydrostatic)
    if n1 is None:
        if not i_cap > 0:
            raise ValueError(f"i_cap must be > 0, got {i_cap}")
        sq = np.sqrt(s)
        capped = g >= i_cap * sq
        safe = np.where(capped, 1.0, sq)
        I = np.where(capped, np.where(g > 0, i_cap, 0.0), g / safe)
        dI = np.where(capped, 0.0, 1.0 / safe)
        return I.astype(float), dI.astype(float)

    p = n1_parameters(n1)
    A, B, C, K = p["A"], p["B"], p["C"], p["K"]
    i_sw = n1_switch_point(A, B, C, K, p["I_star"], p["continuous"])
    two_s = 2.0 * s
    # constant branch, tested without dividing: I_K <= i_sw  <=>  g sqrt(2-K) <= i_sw sqrt(2 s)
    on_const = g * np.sqrt(2.0 - K) <= i_sw * np.sqrt(two_s)
    safe_two_s = np.where(on_const & (two_s > 0), two_s, 1.0)
    I_const = g * np.sqrt((2.0 - K) / safe_two_s)
    # at sigma_yy = 0 and gdot = 0 I is discontinuous (0 at rest, I_max for any gdot > 0):
    # the derivative there is returned as 0
    dI_const = np.where(two_s > 0, np.sqrt((2.0 - K) / safe_two_s), 0.0)
    # quadratic branch (Eq. 15a), cancellation-free '+' root
    two_minus_c = 2.0 - C
    disc = np.sqrt((B * g) ** 2 + 4.0 * two_minus_c * (two_s + A * g * g))
    den = B * g + disc
    safe_den = np.where(den > 0, den, 1.0)
    I_quad = np.where(den > 0, 2.0 * two_minus_c * g / safe_den, 0.0)
    # implicit derivative of A0 I^2 + B0 I + C0 = 0:  dI/dg = 2 g (2 - f) / (2 A0 I + B0)
    f_quad = (A * I_quad + B) * I_quad + C
    den_d = 2.0 * (two_s + A * g * g) * I_quad + B * g * g
    safe_den_d = np.where(den_d > 0, den_d, 1.0)
    dI_quad = np.where(den_d > 0, 2.0 * g * np.maximum(2.0 - f_quad, 0.0) / safe_den_d, 0.0)
    I = np.where(on_const, I_const, I_quad)
    dI = np.where(on_const, dI_const, dI_quad)
    return I.astype(float), dI.astype(float)


def pressure(
    I: ArrayLike, hydrostatic: ArrayLike, n1: Mapping[str, Any] | None = None
) -> FloatArray:
    """Pressure of Eq. 11: P = 2 sigma_yy / (2 - f(I)); P = sigma_yy without N1."""
    s = np.asarray(hydrostatic, dtype=float)
    if n1 is None:
        return np.broadcast_to(s, np.broadcast(s, np.asarray(I)).shape).astype(float)
    p = n1_parameters(n1)
    f = n1_ratio(I, p["A"], p["B"], p["C"], p["K"], p["I_star"], p["continuous"])
    return 2.0 * s / (2.0 - f)
