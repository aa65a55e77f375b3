"""One compiled pass of the strip sums of a window (the hot loop of ``profiles.strip_profile``).

For each disk the exact partial areas in the strips it touches (``strips.overlap_fractions``:
the same boundary recurrence, ``G(u) = arcsin(u) + u sqrt(1 - u^2)``, fractions
``(G(u_j) - G(u_{j-1})) / pi``) are computed and added at once to every strip sum a profile
needs, disk by disk in input order, the order the sparse gather of ``strips.strip_sums`` adds
them in. No (P, m) fraction array, no sparse matrix, no per-quantity pass: about 30 ns per
disk-snapshot instead of 150 (``benchmarks/analysis_throughput.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: rows of the array returned by :func:`strip_moments`
(AREA, COUNT, SUM_X, SUM_Y, SUM_XX, SUM_YY, SUM_XY, STRESS_XX, STRESS_YY, STRESS_XY) = range(10)

_HALF_PI = 0.5 * math.pi


@njit(cache=True, error_model="numpy")
def strip_moments(y, radius, vx, vy, stress, y0, thickness, n_strips, ref_x, ref_y, rho_p):
    """Strip sums of f (area, 1, m dv, m dv dv) and f S for disks at ``y`` with ``radius``.

    ``dv = v - ref`` (the window's mass-weighted mean velocity), ``m = rho_p pi r^2``;
    ``y, radius, vx, vy`` are (S, N) arrays (any strides: a broadcast radius is not copied),
    ``stress`` is (S, N, 3) or (0, 0, 3) for none.
    Disks are taken in row-major order (the order of strip_sums on the raveled arrays; the
    caller may pass transposed views to follow memory). Area outside strips 0 .. n_strips - 1
    is dropped (as ``strips.strip_sums`` does). Returns (10, n_strips), rows AREA ..
    STRESS_XY, the smallest radius and whether every y and radius was finite (the caller
    refuses the window otherwise).
    """
    acc = np.zeros((n_strips, 10))  # one disk's additions share a cache line or two
    with_stress = stress.shape[0] > 0
    inv_t = 1.0 / thickness
    inv_pi = 1.0 / math.pi
    r_min = np.inf
    finite = True
    for a in range(y.shape[0]):
        for b in range(y.shape[1]):
            r = radius[a, b]
            yi = y[a, b]
            r_min = min(r_min, r)
            if not (math.isfinite(yi) and math.isfinite(r) and r > 0):
                finite = False
                continue
            _add_disk(acc, yi, r, vx[a, b], vy[a, b], stress, a, b, with_stress, y0, thickness,
                      inv_t, inv_pi, n_strips, ref_x, ref_y, rho_p)
    return acc.T.copy(), r_min, finite



@njit(cache=True, error_model="numpy", inline="always")
def _add_disk(acc, yi, r, vxi, vyi, stress, a, b, with_stress, y0, thickness, inv_t, inv_pi,
              n_strips, ref_x, ref_y, rho_p):
    """Add one disk's partial-area fractions times its quantities to the strip sums.

    The disk's m = ceil(2 r / t) + 1 strips from the one holding its lowest point: beyond
    them the fractions of ``strips.overlap_fractions`` (which loops to the largest disk's m)
    are exactly 0.
    """
    m = int(math.ceil(2.0 * r / thickness)) + 1
    first = yi - r
    first -= y0
    first *= inv_t
    first = math.floor(first)
    step = thickness / r
    base = first * step
    base += (y0 - yi) / r
    k0 = int(first)
    area = math.pi * r * r
    mass = rho_p * area
    dvx = vxi - ref_x
    dvy = vyi - ref_y
    mdvx = mass * dvx
    mdvy = mass * dvy
    xx = mdvx * dvx
    yy = mdvy * dvy
    xy = mdvx * dvy
    g_prev = -_HALF_PI
    for j in range(1, m + 1):
        if j < m:
            base += step
            if base <= -1.0:
                g = -_HALF_PI
            elif base >= 1.0:
                g = _HALF_PI
            else:
                g = math.asin(base) + base * math.sqrt(1.0 - base * base)
        else:
            g = _HALF_PI
        frac = (g - g_prev) * inv_pi
        g_prev = g
        k = k0 + j - 1
        if frac == 0.0 or k < 0 or k >= n_strips:
            continue
        acc[k, AREA] += frac * area
        acc[k, COUNT] += frac
        acc[k, SUM_X] += frac * mdvx
        acc[k, SUM_Y] += frac * mdvy
        acc[k, SUM_XX] += frac * xx
        acc[k, SUM_YY] += frac * yy
        acc[k, SUM_XY] += frac * xy
        if with_stress:
            acc[k, STRESS_XX] += frac * stress[a, b, 0]
            acc[k, STRESS_YY] += frac * stress[a, b, 1]
            acc[k, STRESS_XY] += frac * stress[a, b, 2]
