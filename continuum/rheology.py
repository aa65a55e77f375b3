"""Constitutive laws of Section III as plain numpy functions of the inertial number I.

Dimensionless (d = g = rho_p = 1). Every law comes with its derivative in I (for Newton).

* ``mu_linear``   mu(I) = tan(theta_r) + b I                     (Parez et al., Sec. IV A)
* ``mu_jfp``      mu(I) = mu_s + (mu_m - mu_s) / (1 + I0 / I)      (Eq. 8, JFP)
* ``mu_mk``       mu(I) = mu_s + (c1 - c2 I) / (1 + I0 / I)        (Eq. 9, MK)
* ``phi_dilatancy`` phi(I) = phi_max - a I^alpha                  (Eq. 10)
* ``n1_ratio``    f(I) = N1 / P = K for I <= I_s, A I^2 + B I + C above   (Eq. 13)

The JFP and MK forms are evaluated as ``I / (I + I0)`` so that I = 0 is exact (mu(0) = mu_s).

The switch of Eq. 13
--------------------
The paper's law switches from the constant K to the quadratic at I* = 0.1. With the paper's
Table IV the two pieces do not meet there: for e_n = 0.5, A I*^2 + B I* + C = -0.056 against
K = -0.06 (e_n = 0.1: -0.0594 against -0.06), so f(I) jumps up by 4e-3 (6e-4) at I*.

``continuous=True`` (the default) moves the switch to the point I_c where the quadratic meets
K, the positive root of A I^2 + B I + (C - K) = 0 (I_c = 0.0911 for e_n = 0.5, 0.0986 for
e_n = 0.1): f = K for I <= I_c and the quadratic above. This f is continuous and (for
A > 0, C < K, as in Table IV) non-decreasing, which makes the inversion I(gdot) of Eq. 14
single-valued, continuous and monotone (see ``continuum.inertial``). ``continuous=False`` is
the paper's literal switch: f = K for I <= I* (the paper's "I <= 0.1" includes I*), the
quadratic for I > I*.

Difference between the two: f differs only on (I_c, I*], where the continuous law is larger,
by at most 4e-3 at I* (e_n = 0.5), so P = 2 sigma_yy / (2 - f) is larger by at most
2.06 / 2.056 - 1 = 0.19 %. States whose I lies outside (I_c, I*] see identical laws: every
steady state with bulk I > 0.1 is bit-identical under both (e.g. 42 deg, both e_n: the same
I and v_avg). Measured on MK + N1 + dilatancy steady states (tests of ``continuum.steady``):
the laws differ only for 19.511 < theta < 20.006 deg (e_n = 0.5; 19.788-19.858 deg for
e_n = 0.1). Below 19.970 deg (19.853) both have a root, the literal one larger by up to
0.66 % in I and v_avg (0.11 %); from there to 20.006 deg (19.858) tan(theta) falls into the
jump of the literal law and it has no exact steady root at all (``NoSteadyState``), while the
continuous law gives e.g. I = 0.09989, v_avg = 12.71 at 20 deg (h_min = 50).
"""

# ruff: noqa: E741  (I is the paper's inertial number)
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

__all__ = [
    "mu_linear",
    "dmu_linear_dI",
    "mu_jfp",
    "dmu_jfp_dI",
    "mu_mk",
    "dmu_mk_dI",
    "phi_dilatancy",
    "dphi_dilatancy_dI",
    "dilatancy_zero_inertial_number",
    "n1_ratio",
    "dn1_ratio_dI",
    "n1_switch_point",
    "n1_max_inertial_number",
    "validate_n1_parameters",
]


def _as_I(I: ArrayLike) -> FloatArray:
    arr = np.asarray(I, dtype=float)
    if np.any(arr < 0) or not np.all(np.isfinite(arr)):
        raise ValueError("inertial number I must be finite and >= 0")
    return arr


# ----------------------------------------------------------------------------- mu(I)


def mu_linear(I: ArrayLike, tan_theta_r: float, b: float) -> FloatArray:
    """Linear friction law mu(I) = tan(theta_r) + b I (Parez et al. 2016, paper Sec. IV A)."""
    return tan_theta_r + b * _as_I(I)


def dmu_linear_dI(I: ArrayLike, tan_theta_r: float, b: float) -> FloatArray:
    """d mu / d I of the linear law: the constant b."""
    return np.full_like(_as_I(I), float(b))


def _check_I0(I0: float) -> None:
    if not I0 > 0:
        raise ValueError(f"I0 must be > 0, got {I0}")


def mu_jfp(I: ArrayLike, mu_s: float, mu_m: float, I0: float) -> FloatArray:
    """JFP friction law, Eq. 8: mu = mu_s + (mu_m - mu_s) / (1 + I0 / I)."""
    _check_I0(I0)
    arr = _as_I(I)
    return mu_s + (mu_m - mu_s) * arr / (arr + I0)


def dmu_jfp_dI(I: ArrayLike, mu_s: float, mu_m: float, I0: float) -> FloatArray:
    """d mu / d I of Eq. 8: (mu_m - mu_s) I0 / (I + I0)^2."""
    _check_I0(I0)
    arr = _as_I(I)
    return (mu_m - mu_s) * I0 / (arr + I0) ** 2


def mu_mk(I: ArrayLike, mu_s: float, c1: float, c2: float, I0: float) -> FloatArray:
    """MK friction law, Eq. 9: mu = mu_s + (c1 - c2 I) / (1 + I0 / I).

    With c2 > 0 it has a maximum at I = -I0 + sqrt(I0^2 + c1 I0 / c2) and falls below zero at
    large I (see ``continuum.wellposedness.critical_inertial_number_mk``).
    """
    _check_I0(I0)
    arr = _as_I(I)
    return mu_s + (c1 - c2 * arr) * arr / (arr + I0)


def dmu_mk_dI(I: ArrayLike, mu_s: float, c1: float, c2: float, I0: float) -> FloatArray:
    """d mu / d I of Eq. 9: (c1 I0 - 2 c2 I0 I - c2 I^2) / (I + I0)^2."""
    _check_I0(I0)
    arr = _as_I(I)
    return (c1 * I0 - 2.0 * c2 * I0 * arr - c2 * arr**2) / (arr + I0) ** 2


# ----------------------------------------------------------------------------- phi(I)


def phi_dilatancy(I: ArrayLike, phi_max: float, a: float, alpha: float) -> FloatArray:
    """Dilatancy law, Eq. 10: phi = phi_max - a I^alpha."""
    if not alpha > 0:
        raise ValueError(f"dilatancy exponent alpha must be > 0, got {alpha}")
    return phi_max - a * _as_I(I) ** alpha


def dphi_dilatancy_dI(I: ArrayLike, phi_max: float, a: float, alpha: float) -> FloatArray:
    """d phi / d I of Eq. 10: -a alpha I^(alpha - 1).

    For alpha < 1 this is singular at I = 0; there it is evaluated at I = 1e-12 so the value is
    finite (for alpha = 0.99: 1.32 times -a alpha). For alpha >= 1 the value at I = 0 is exact
    (-a for alpha = 1, 0 above).
    """
    if not alpha > 0:
        raise ValueError(f"dilatancy exponent alpha must be > 0, got {alpha}")
    arr = _as_I(I)
    if alpha < 1.0:
        arr = np.maximum(arr, 1e-12)
    return -a * alpha * arr ** (alpha - 1.0)


def dilatancy_zero_inertial_number(phi_max: float, a: float, alpha: float) -> float:
    """I_0 = (phi_max / a)^(1 / alpha), where Eq. 10 reaches phi = 0 (inf for a <= 0).

    The end of the dilatancy law: 2.645 for the paper's e_n = 0.5, 2.761 for e_n = 0.1.
    """
    if not alpha > 0:
        raise ValueError(f"dilatancy exponent alpha must be > 0, got {alpha}")
    if a <= 0:
        return math.inf
    return (phi_max / a) ** (1.0 / alpha)


# ----------------------------------------------------------------------------- f(I) = N1 / P


def validate_n1_parameters(A: float, B: float, C: float, K: float, I_star: float) -> None:
    """Check that the N1 law of Eq. 13 gives a bounded, single-valued I(gdot) (Eq. 15).

    Needs K < 2 and C < 2 (P = 2 sigma_yy / (2 - f) > 0 at small I), and a quadratic that
    reaches f = 2 at a finite I > 0 with A >= 0 (A > 0, or A = 0 and B > 0), so that the free
    surface has a bounded I and I / sqrt(2 - f(I)) is monotone.
    """
    for name, value in (("A", A), ("B", B), ("C", C), ("K", K), ("I_star", I_star)):
        if not math.isfinite(value):
            raise ValueError(f"N1 law parameter {name} must be finite, got {value}")
    if not K < 2.0:
        raise ValueError(f"N1 law parameter K must be < 2 (P > 0), got {K}")
    if not C < 2.0:
        raise ValueError(f"N1 law parameter C must be < 2 (P > 0), got {C}")
    if A < 0.0 or (A == 0.0 and B <= 0.0):
        raise ValueError(
            f"N1 law needs A > 0, or A = 0 and B > 0 (f(I) must reach 2 at finite I), "
            f"got A={A}, B={B}"
        )
    if not I_star > 0.0:
        raise ValueError(f"N1 law parameter I_star must be > 0, got {I_star}")


def _positive_root(a2: float, a1: float, a0: float) -> float:
    """Smallest positive root of a2 x^2 + a1 x + a0 = 0 (a2 >= 0), or nan if none."""
    if a2 == 0.0:
        if a1 == 0.0:
            return math.nan
        x = -a0 / a1
        return x if x > 0 else math.nan
    disc = a1 * a1 - 4.0 * a2 * a0
    if disc < 0:
        return math.nan
    sq = math.sqrt(disc)
    # numerically stable pair of roots
    q = -0.5 * (a1 + math.copysign(sq, a1)) if a1 != 0 else -0.5 * sq
    roots = [q / a2]
    if q != 0.0:
        roots.append(a0 / q)
    positive = [r for r in roots if r > 0]
    return min(positive) if positive else math.nan


def n1_switch_point(
    A: float, B: float, C: float, K: float, I_star: float = 0.1, continuous: bool = True
) -> float:
    """The inertial number where f(I) of Eq. 13 leaves the constant K.

    ``continuous=False``: the paper's I* (default 0.1). ``continuous=True``: the positive root
    I_c of A I^2 + B I + C = K (0.0911 for e_n = 0.5, 0.0986 for e_n = 0.1); raises
    ValueError when the quadratic does not meet K at any I > 0.
    """
    validate_n1_parameters(A, B, C, K, I_star)
    if not continuous:
        return float(I_star)
    root = _positive_root(A, B, C - K)
    if not math.isfinite(root):
        raise ValueError(
            f"N1 law: the quadratic A I^2 + B I + C never equals K={K} for I > 0 "
            f"(A={A}, B={B}, C={C}); no continuous switch exists, use continuous=False"
        )
    return root


def n1_max_inertial_number(A: float, B: float, C: float) -> float:
    """I_max where the quadratic of Eq. 13 reaches f = 2 (P diverges, the free-surface limit)."""
    root = _positive_root(A, B, C - 2.0)
    if not math.isfinite(root):
        raise ValueError(f"N1 law never reaches f = 2 (A={A}, B={B}, C={C})")
    return root


def n1_ratio(
    I: ArrayLike,
    A: float,
    B: float,
    C: float,
    K: float,
    I_star: float = 0.1,
    continuous: bool = True,
) -> FloatArray:
    """N1 / P = f(I), Eq. 13: K up to the switch point, A I^2 + B I + C above it.

    The switch point is ``n1_switch_point(...)``: I_c (continuous, default) or the paper's I*
    (``continuous=False``, with f(I*) = K as the paper's "I <= 0.1" says).
    """
    arr = _as_I(I)
    i_sw = n1_switch_point(A, B, C, K, I_star, continuous)
    quad = (A * arr + B) * arr + C
    return np.where(arr <= i_sw, K, quad)


def dn1_ratio_dI(
    I: ArrayLike,
    A: float,
    B: float,
    C: float,
    K: float,
    I_star: float = 0.1,
    continuous: bool = True,
) -> FloatArray:
    """d f / d I of Eq. 13: 0 up to the switch point, 2 A I + B above (one-sided at the switch)."""
    arr = _as_I(I)
    i_sw = n1_switch_point(A, B, C, K, I_star, continuous)
    return np.where(arr <= i_sw, 0.0, 2.0 * A * arr + B)
