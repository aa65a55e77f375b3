"""Start-up from rest with linear mu(I): the series solution of Parez et al. (2016), Eq. 21.

Assumptions (as in the paper's Sec. IV A): mu(I) = tan(theta_r) + b I, constant phi and h,
no N1, no slip, gdot = dv/dy >= 0. Dimensionless (d = g = rho_p = 1); ``y`` is the height above
the base, z = h - y the depth (Eq. 21 writes its y for this depth). Derivation in
``continuum/PAREZ.md``; in short:

tau = mu(I) P with P = phi cos(theta) z and I = gdot / sqrt(P) gives
tau = tan(theta_r) phi cos(theta) z + beta sqrt(z) dv/dy, beta = b sqrt(phi cos(theta)), and
the momentum balance phi v_t = phi sin(theta) + d tau / dy becomes, in z,

    phi v_t = phi cos(theta) (tan(theta) - tan(theta_r)) + d/dz [beta sqrt(z) dv/dz],

with v(z = h) = 0 (base) and sqrt(z) dv/dz -> 0 at z = 0 (tau = 0 at the surface). Steady
state: v_s = (2/3) U (h^1.5 - z^1.5), U = sqrt(phi cos(theta)) (tan(theta) - tan(theta_r)) / b.
The decaying part separates into the Sturm-Liouville modes (weight 1)

    X_n(z) = z^(1/4) J_{-1/3}(j_n (z / h)^(3/4)),   j_n the zeros of J_{-1/3},
    T_n = 16 sqrt(phi) h^1.5 / (9 j_n^2 b sqrt(cos(theta))),

and v(z, t) = (2/3) U [h^1.5 - z^1.5 - sum_n a_n X_n(z) exp(-t / T_n)] with
a_n = -(16/3) h^(5/4) / (j_n^3 J'_{-1/3}(j_n)), the coefficients of h^1.5 - z^1.5 in the modes.

The paper's T_1 = 0.5 sqrt(phi) h^1.5 / (b sqrt(cos(theta))) is the rounded form of
16 / (9 j_1^2) = 0.5104...: the paper's T_1 is 2.0 % shorter (``paper_t1``).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq
from scipy.special import jv

FloatArray = NDArray[np.float64]

__all__ = [
    "bessel_zeros_minus_third",
    "parez_modes",
    "parez_mode_derivatives",
    "parez_coefficients",
    "parez_time_scales",
    "paper_t1",
    "parez_velocity",
    "parez_shear_rate",
    "parez_v_avg",
    "parez_one_term_velocity",
    "parez_one_term_v_avg",
    "MAX_TERMS",
]

NU = -1.0 / 3.0
MAX_TERMS = 2000


def _check_terms(n_terms: int) -> int:
    if isinstance(n_terms, bool) or int(n_terms) != n_terms or not 1 <= n_terms <= MAX_TERMS:
        raise ValueError(f"n_terms must be an integer in [1, {MAX_TERMS}], got {n_terms}")
    return int(n_terms)


@lru_cache(maxsize=8)
def _zeros(n_terms: int) -> tuple[float, ...]:
    # J_{-1/3}(x) -> +inf as x -> 0+; its zeros are near (n - 5/12) pi (McMahon)
    x = np.arange(0.05, (n_terms + 1) * math.pi, 0.05)
    vals = jv(NU, x)
    idx = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0][:n_terms]
    zs = tuple(brentq(lambda s: float(jv(NU, s)), x[i], x[i + 1], xtol=1e-15) for i in idx)
    if len(zs) < n_terms:
        raise RuntimeError(f"found {len(zs)} zeros of J_-1/3, wanted {n_terms}")
    return zs


def bessel_zeros_minus_third(n_terms: int) -> FloatArray:
    """The first n positive zeros j_n of J_{-1/3} (not in scipy's jn_zeros: non-integer order)."""
    return np.array(_zeros(_check_terms(n_terms)))


def _djv(x: FloatArray) -> FloatArray:
    """J'_{-1/3}(x) = -J_{2/3}(x) - J_{-1/3}(x) / (3 x)."""
    return -jv(2.0 / 3.0, x) - jv(NU, x) / (3.0 * x)


def parez_modes(z: ArrayLike, h: float, n_terms: int) -> FloatArray:
    """X_n(z) = z^(1/4) J_{-1/3}(j_n (z/h)^(3/4)), shape (n_terms, *z.shape); finite at z = 0."""
    j = bessel_zeros_minus_third(n_terms)
    zz = np.asarray(z, dtype=float)
    x = j.reshape((-1,) + (1,) * zz.ndim) * (np.maximum(zz, 0.0) / h) ** 0.75
    safe = np.where(x > 0, x, 1.0)
    # at z = 0: z^(1/4) J_{-1/3}(x) -> h^(1/4) (j/2)^(-1/3) / Gamma(2/3)
    limit = h**0.25 * (j.reshape(x.shape[:1] + (1,) * zz.ndim) / 2.0) ** NU / math.gamma(2 / 3)
    return np.where(x > 0, np.maximum(zz, 0.0) ** 0.25 * jv(NU, safe), limit)


def parez_mode_derivatives(z: ArrayLike, h: float, n_terms: int) -> FloatArray:
    """dX_n/dz = -(3/4) (j_n / h^(3/4)) J_{2/3}(j_n (z/h)^(3/4)) (a Bessel identity); 0 at z = 0."""
    j = bessel_zeros_minus_third(n_terms)
    zz = np.asarray(z, dtype=float)
    jj = j.reshape((-1,) + (1,) * zz.ndim)
    x = jj * (np.maximum(zz, 0.0) / h) ** 0.75
    return -0.75 * (jj / h**0.75) * jv(2.0 / 3.0, x)


def parez_coefficients(h: float, n_terms: int) -> FloatArray:
    """a_n with h^1.5 - z^1.5 = sum_n a_n X_n(z): a_n = -(16/3) h^(5/4) / (j_n^3 J'(j_n))."""
    j = bessel_zeros_minus_third(n_terms)
    return -(16.0 / 3.0) * h**1.25 / (j**3 * _djv(j))


def _mode_integrals(h: float, n_terms: int) -> FloatArray:
    """int_0^h X_n dz = -(4/3) h^(5/4) J'(j_n) / j_n."""
    j = bessel_zeros_minus_third(n_terms)
    return -(4.0 / 3.0) * h**1.25 * _djv(j) / j


def _check_physics(theta_deg: float, tan_theta_r: float, b: float, phi: float, h: float) -> float:
    if not (math.isfinite(theta_deg) and 0.0 < theta_deg < 90.0):
        raise ValueError(f"theta_deg must lie in (0, 90), got {theta_deg}")
    for name, value in (("b", b), ("phi", phi), ("h", h)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0, got {value}")
    if not 0 < phi <= 1:
        raise ValueError(f"phi must lie in (0, 1], got {phi}")
    delta = math.tan(math.radians(theta_deg)) - tan_theta_r
    if not delta > 0:
        raise ValueError(
            f"tan(theta) = {math.tan(math.radians(theta_deg)):.6g} must exceed tan_theta_r = "
            f"{tan_theta_r}: below it the layer does not flow (the series assumes gdot >= 0)"
        )
    return delta


def _velocity_scale(theta_deg: float, tan_theta_r: float, b: float, phi: float, h: float) -> float:
    """(2/3) U with U = sqrt(phi cos(theta)) (tan(theta) - tan(theta_r)) / b."""
    delta = _check_physics(theta_deg, tan_theta_r, b, phi, h)
    return (2.0 / 3.0) * math.sqrt(phi * math.cos(math.radians(theta_deg))) * delta / b


def parez_time_scales(
    theta_deg: float, tan_theta_r: float, b: float, phi: float, h: float, n_terms: int
) -> FloatArray:
    """T_n = 16 sqrt(phi) h^1.5 / (9 j_n^2 b sqrt(cos(theta))) (decay times of the modes)."""
    _check_physics(theta_deg, tan_theta_r, b, phi, h)
    j = bessel_zeros_minus_third(n_terms)
    return (
        16.0
        * math.sqrt(phi)
        * h**1.5
        / (9.0 * j**2 * b * math.sqrt(math.cos(math.radians(theta_deg))))
    )


def paper_t1(theta_deg: float, b: float, phi: float, h: float) -> float:
    """The paper's T_1 = 0.5 sqrt(phi) h^1.5 / (b sqrt(cos(theta))) (text after Eq. 21)."""
    return 0.5 * math.sqrt(phi) * h**1.5 / (b * math.sqrt(math.cos(math.radians(theta_deg))))


def _times(t: ArrayLike) -> FloatArray:
    tt = np.asarray(t, dtype=float)
    if np.any(tt < 0) or not np.all(np.isfinite(tt)):
        raise ValueError("t must be finite and >= 0")
    return tt


def _depth(y: ArrayLike, h: float) -> FloatArray:
    yy = np.asarray(y, dtype=float)
    if np.any(yy < -1e-12 * h) or np.any(yy > h * (1 + 1e-12)):
        raise ValueError(f"y (height above the base) must lie in [0, h] = [0, {h}]")
    return np.clip(h - yy, 0.0, h)


def _transient(
    modes, y: ArrayLike, t: ArrayLike, theta_deg: float, tan_theta_r: float, b: float,
    phi: float, h: float, n_terms: int,
) -> tuple[FloatArray, FloatArray]:
    """Depth z and sum_n a_n modes_n(z) exp(-t / T_n): the decaying part of the series."""
    z, tt = np.broadcast_arrays(_depth(y, h), _times(t))
    a = parez_coefficients(h, n_terms).reshape((-1,) + (1,) * z.ndim)
    T = parez_time_scales(theta_deg, tan_theta_r, b, phi, h, n_terms).reshape(a.shape)
    return z, np.sum(a * modes(z, h, n_terms) * np.exp(-tt / T), axis=0)


def parez_velocity(
    y: ArrayLike,
    t: ArrayLike,
    theta_deg: float,
    tan_theta_r: float,
    b: float,
    phi: float,
    h: float,
    n_terms: int = 3,
) -> FloatArray:
    """v(y, t) from the n-term series; ``y`` and ``t`` broadcast together (y above the base)."""
    scale = _velocity_scale(theta_deg, tan_theta_r, b, phi, h)
    z, series = _transient(parez_modes, y, t, theta_deg, tan_theta_r, b, phi, h, n_terms)
    return scale * (h**1.5 - z**1.5 - series)


def parez_shear_rate(
    y: ArrayLike,
    t: ArrayLike,
    theta_deg: float,
    tan_theta_r: float,
    b: float,
    phi: float,
    h: float,
    n_terms: int = 3,
) -> FloatArray:
    """dv/dy from the n-term series (= -dv/dz)."""
    scale = _velocity_scale(theta_deg, tan_theta_r, b, phi, h)
    z, series = _transient(
        parez_mode_derivatives, y, t, theta_deg, tan_theta_r, b, phi, h, n_terms
    )
    return scale * (1.5 * np.sqrt(z) + series)


def parez_v_avg(
    t: ArrayLike,
    theta_deg: float,
    tan_theta_r: float,
    b: float,
    phi: float,
    h: float,
    n_terms: int = 3,
) -> FloatArray:
    """Depth-averaged velocity (1/h) int_0^h v dy from the n-term series."""
    scale = _velocity_scale(theta_deg, tan_theta_r, b, phi, h)
    tt = _times(t)
    a = parez_coefficients(h, n_terms).reshape((-1,) + (1,) * tt.ndim)
    ints = _mode_integrals(h, n_terms).reshape(a.shape)
    T = parez_time_scales(theta_deg, tan_theta_r, b, phi, h, n_terms).reshape(a.shape)
    series = np.sum(a * ints * np.exp(-tt / T), axis=0) / h
    return scale * (0.6 * h**1.5 - series)


def parez_one_term_velocity(
    y: ArrayLike,
    t: ArrayLike,
    theta_deg: float,
    tan_theta_r: float,
    b: float,
    phi: float,
    h: float,
    t1: float | None = None,
) -> FloatArray:
    """The paper's Eq. 21: v = (2/3) U (h^1.5 - z^1.5)(1 - exp(-t / T1)); T1 = ``paper_t1``
    unless ``t1`` is given (e.g. the derived ``parez_time_scales(...)[0]``)."""
    scale = _velocity_scale(theta_deg, tan_theta_r, b, phi, h)
    T1 = paper_t1(theta_deg, b, phi, h) if t1 is None else float(t1)
    if not T1 > 0:
        raise ValueError(f"t1 must be > 0, got {t1}")
    z = _depth(y, h)
    return scale * (h**1.5 - z**1.5) * (1.0 - np.exp(-_times(t) / T1))


def parez_one_term_v_avg(
    t: ArrayLike,
    theta_deg: float,
    tan_theta_r: float,
    b: float,
    phi: float,
    h: float,
    t1: float | None = None,
) -> FloatArray:
    """Depth average of Eq. 21: (2/3) U (3/5) h^1.5 (1 - exp(-t / T1))."""
    scale = _velocity_scale(theta_deg, tan_theta_r, b, phi, h)
    T1 = paper_t1(theta_deg, b, phi, h) if t1 is None else float(t1)
    if not T1 > 0:
        raise ValueError(f"t1 must be > 0, got {t1}")
    return scale * 0.6 * h**1.5 * (1.0 - np.exp(-_times(t) / T1))
