"""The compiled strip pass against the sparse-gather reference (strips.py), sum by sum.

``strips.overlap_fractions`` + ``strip_gather`` / ``strip_sums`` is the independent reference
path (numpy + scipy.sparse); the kernel must give the same strip sums (to a few ulp: the same
additions in the same order, arcsin from another library) for polydisperse disks that touch
one to four strips, disks partly or wholly outside the strip range, and signed velocities.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.strip_kernel import strip_moments
from analysis.strips import overlap_fractions, strip_gather, strip_sums


@pytest.mark.parametrize("thickness", [0.35, 1.0, 2.5])
def test_strip_moments_match_the_sparse_gather(thickness):
    rng = np.random.default_rng(11)
    n = 3000
    y = rng.uniform(-3.0, 25.0, n)  # some below y0 = 0 and above the last strip
    r = rng.uniform(0.4, 0.6, n)
    vx, vy = rng.normal(5.0, 2.0, n), rng.normal(0.0, 0.5, n)
    stress = rng.normal(size=(n, 3))
    n_strips = int(20 / thickness)
    ref_x, ref_y, rho_p = 4.9, 0.1, 1.3
    got, r_min, finite = strip_moments(y[None], r[None], vx[None], vy[None], stress[None], 0.0,
                                       thickness, n_strips, ref_x, ref_y, rho_p)
    assert finite and r_min == r.min()

    first, frac = overlap_fractions(y, r, 0.0, thickness)
    gather = strip_gather(first, frac, n_strips)
    area = math.pi * r * r
    mass = rho_p * area
    dvx, dvy = vx - ref_x, vy - ref_y
    want = [area, np.ones(n), mass * dvx, mass * dvy, mass * dvx * dvx, mass * dvy * dvy,
            mass * dvx * dvy, stress[:, 0], stress[:, 1], stress[:, 2]]
    for row, values in enumerate(want):
        ref = strip_sums(gather, values)
        np.testing.assert_allclose(got[row], ref, rtol=1e-13, atol=1e-13 * np.abs(ref).max())
    # the disks inside the range are fully credited: row sums = area inside the strips
    assert got[0].sum() == pytest.approx(strip_sums(gather, area).sum(), rel=1e-14)


def test_no_stress_leaves_the_stress_rows_zero():
    y = np.array([0.5, 1.2, 2.7])
    r = np.full(3, 0.5)
    got, _, finite = strip_moments(y[None], r[None], y[None], y[None], np.zeros((0, 0, 3)), 0.0,
                                   1.0, 4, 0.0, 0.0, 1.0)
    assert finite
    assert not got[7:].any()
    assert got[1].sum() == pytest.approx(3.0, rel=1e-15)  # every disk lies inside the strips


def test_a_non_finite_or_zero_radius_disk_is_reported():
    y = np.array([[0.5, np.nan, 2.0]])
    r = np.array([[0.5, 0.5, 0.0]])
    _, r_min, finite = strip_moments(y, r, y, y, np.zeros((0, 0, 3)), 0.0, 1.0, 4, 0.0, 0.0, 1.0)
    assert not finite and r_min == 0.0
