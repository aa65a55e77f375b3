"""Exact geometry of partial disk areas in strips."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from analysis.profiles import strip_profile
from analysis.strips import strip_area_fractions, strip_overlaps


def _quadrature_fraction(yc, r, a, b):
    """Independent path: integrate the chord length 2 sqrt(r^2 - (s - yc)^2) over [a, b]."""
    lo, hi = max(a, yc - r), min(b, yc + r)
    if hi <= lo:
        return 0.0
    val, _ = quad(lambda s: 2.0 * math.sqrt(max(r * r - (s - yc) ** 2, 0.0)), lo, hi,
                  epsabs=1e-13, epsrel=1e-13)
    return val / (math.pi * r * r)


@pytest.mark.parametrize("yc, r", [(1.0, 0.5), (1.3, 0.5), (0.97, 0.525), (2.0, 1.0), (1.5, 0.7)])
def test_straddling_disk_matches_quadrature_and_sums_to_one(yc, r):
    edges = np.arange(-1.0, 5.0)
    frac = strip_area_fractions(yc, r, edges)
    assert frac.sum() == pytest.approx(1.0, abs=1e-14)
    pairs = zip(edges[:-1], edges[1:], strict=True)
    expected = [_quadrature_fraction(yc, r, a, b) for a, b in pairs]
    np.testing.assert_allclose(frac, expected, atol=1e-12)
    # the disk really straddles: at least two strips get a share
    assert np.count_nonzero(frac > 1e-12) >= 2


def test_half_disk_and_segment_closed_form():
    # centre on the line: exactly half in each strip
    frac = strip_area_fractions(1.0, 0.5, [0.0, 1.0, 2.0])
    np.testing.assert_allclose(frac, [0.5, 0.5], atol=1e-15)
    # circular segment of height h = r/2: area r^2 acos(1/2) - (r/2) r sqrt(3)/2
    r = 1.0
    seg = (r * r * math.acos(0.5) - 0.5 * r * r * math.sqrt(3.0) / 2.0) / (math.pi * r * r)
    frac = strip_area_fractions(0.0, r, [0.5, 2.0])
    assert frac[0] == pytest.approx(seg, abs=1e-15)


def test_sparse_overlaps_equal_dense_fractions():
    rng = np.random.default_rng(3)
    y = rng.uniform(0.0, 12.0, 5000)
    r = rng.uniform(0.475, 0.525, 5000)
    index, frac = strip_overlaps(y, r, 0.0, 1.0, 12)
    dense = np.zeros((y.size, 12))
    np.add.at(dense, (np.repeat(np.arange(y.size), index.shape[1]), index.ravel()), frac.ravel())
    np.testing.assert_allclose(dense, strip_area_fractions(y, r, np.arange(13.0)), atol=1e-14)


def _lattice_phi(x, y, r, box_length, thickness, n_strips):
    zeros = np.zeros_like(x)
    prof = strip_profile(y[None], np.full_like(y, r)[None], zeros[None], zeros[None],
                         box_length, thickness=thickness, n_strips=n_strips)
    return prof["phi"].to_numpy()


@pytest.mark.parametrize("offset", [0.0, 0.137, 0.5])
def test_square_lattice_gives_pi_over_4(offset):
    col, row = np.meshgrid(np.arange(10), np.arange(12))
    x, y = col.ravel() + 0.5, row.ravel() + offset
    phi = _lattice_phi(x, y, 0.5, 10.0, 1.0, 13)
    np.testing.assert_allclose(phi[1:11], math.pi / 4.0, atol=1e-13)


@pytest.mark.parametrize("offset", [0.0, 0.31])
def test_hexagonal_lattice_gives_pi_over_2_sqrt3(offset):
    row_gap = math.sqrt(3.0) / 2.0
    col, row = np.meshgrid(np.arange(10), np.arange(16))
    x = col.ravel() + 0.5 * (row.ravel() % 2)
    y = row.ravel() * row_gap + offset
    # strips one row spacing thick contain exactly one lattice period in y
    phi = _lattice_phi(x, y, 0.5, 10.0, row_gap, 17)
    np.testing.assert_allclose(phi[1:14], math.pi / (2.0 * math.sqrt(3.0)), atol=1e-13)
    # and two row spacings thick as well
    phi2 = _lattice_phi(x, y, 0.5, 10.0, 2 * row_gap, 9)
    np.testing.assert_allclose(phi2[1:7], math.pi / (2.0 * math.sqrt(3.0)), atol=1e-13)


def test_random_configuration_conserves_disk_area():
    rng = np.random.default_rng(7)
    n_snap, n = 5, 700
    y = rng.uniform(0.6, 30.0, (n_snap, n))
    r = rng.uniform(0.475, 0.525, n)[None].repeat(n_snap, axis=0)
    zeros = np.zeros_like(y)
    prof = strip_profile(y, r, zeros, zeros, 17.0, thickness=0.7)
    binned_area = prof["phi"].sum() * 17.0 * 0.7  # per snapshot
    exact = np.sum(math.pi * r**2) / n_snap
    assert binned_area == pytest.approx(exact, rel=1e-13)
    assert prof["n_disks"].sum() == pytest.approx(n, rel=1e-13)


def test_strips_thinner_than_zero_are_rejected():
    with pytest.raises(ValueError, match="thickness must be > 0"):
        strip_overlaps(np.ones(3), np.full(3, 0.5), 0.0, 0.0, 4)
    with pytest.raises(ValueError, match="thickness must be > 0"):
        strip_overlaps(np.ones(3), np.full(3, 0.5), 0.0, -1.0, 4)
    with pytest.raises(ValueError, match="strictly increasing"):
        strip_area_fractions(1.0, 0.5, [0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="number of strips"):
        strip_overlaps(np.ones(3), np.full(3, 0.5), 0.0, 1.0, 0)


@settings(max_examples=60, deadline=None)
@given(
    y=st.lists(st.floats(-3.0, 40.0, allow_nan=False), min_size=1, max_size=40),
    radius=st.floats(0.05, 1.5),
    y0=st.floats(-2.0, 2.0),
    thickness=st.floats(0.2, 3.0),
)
def test_fractions_sum_to_the_part_inside_the_strip_range(y, radius, y0, thickness):
    """Sparse overlaps == dense closed form, and sum over strips == area inside the range."""
    y = np.asarray(y)
    r = np.full(y.size, radius)
    n = 60
    index, frac = strip_overlaps(y, r, y0, thickness, n)
    dense = strip_area_fractions(y, r, y0 + thickness * np.arange(n + 1))
    got = np.zeros_like(dense)
    np.add.at(got, (np.repeat(np.arange(y.size), index.shape[1]), index.ravel()), frac.ravel())
    np.testing.assert_allclose(got, dense, atol=1e-13)
    # area inside [y0, y0 + n t] from the closed form of the two outer cuts
    inside = strip_area_fractions(y, r, [y0, y0 + n * thickness])[:, 0]
    np.testing.assert_allclose(got.sum(axis=1), inside, atol=1e-13)
