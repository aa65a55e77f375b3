"""1D well-posedness diagnostic (continuum/wellposedness.py): sign of d tau / d gdot."""

# ruff: noqa: E741  (I is the paper's inertial number)
from __future__ import annotations

import math
from functools import partial

import numpy as np
import pytest
from paper_tables import JFP05, MK01, MK05, N1_01, N1_05

from continuum.inertial import inertial_number, pressure
from continuum.rheology import (
    dmu_jfp_dI,
    dmu_mk_dI,
    mu_jfp,
    mu_mk,
    n1_max_inertial_number,
)
from continuum.wellposedness import (
    critical_inertial_number_mk,
    dtau_dgdot,
    ill_posed_region,
)

CASES = {
    "jfp05": (mu_jfp, dmu_jfp_dI, JFP05, None),
    "mk05": (mu_mk, dmu_mk_dI, MK05, None),
    "mk05+n1": (mu_mk, dmu_mk_dI, MK05, N1_05),
    "mk01+n1": (mu_mk, dmu_mk_dI, MK01, N1_01),
    "mk01+n1 literal": (mu_mk, dmu_mk_dI, MK01, dict(N1_01, continuous=False)),
}


def _sweep(mu, dmu, params, n1, s, g):
    I, dI = inertial_number(g, s, n1)
    D = dtau_dgdot(I, dI, s, partial(mu, **params), partial(dmu, **params), n1)
    return I, dI, D


@pytest.mark.parametrize("name", sorted(CASES))
def test_dtau_dgdot_matches_finite_differences_of_tau(name):
    mu, dmu, params, n1 = CASES[name]
    s = 3.0
    g = np.geomspace(1e-3, 30.0, 300)

    def tau(gg):
        I, _ = inertial_number(gg, s, n1)
        return mu(I, **params) * pressure(I, s, n1)

    h = 1e-7 * g
    fd = (tau(g + h) - tau(g - h)) / (2 * h)
    I, _, D = _sweep(mu, dmu, params, n1, s, g)
    kinks = [0.1] if (n1 is not None and not n1.get("continuous", True)) else []
    if n1 is not None and n1.get("continuous", True):
        from continuum.rheology import n1_switch_point

        kinks = [n1_switch_point(**n1)]
    away = np.ones_like(g, bool)
    for k in kinks:
        away &= np.abs(I - k) > 2e-3
    np.testing.assert_allclose(D[away], fd[away], rtol=1e-5, atol=1e-9)
    # values given instead of callables give the same result
    I2, dI2 = inertial_number(g, s, n1)
    D2 = dtau_dgdot(I2, dI2, s, mu(I2, **params), dmu(I2, **params), n1)
    np.testing.assert_array_equal(D, D2)


def test_mk_without_n1_turns_backward_beyond_the_maximum_of_mu():
    ic = critical_inertial_number_mk(**MK05)
    assert ic == pytest.approx(-0.39 + math.sqrt(0.39**2 + 0.68 * 0.39 / 0.22), rel=1e-15)
    assert 0.774 < ic < 0.776
    assert abs(float(dmu_mk_dI(ic, **MK05))) < 1e-14
    s = 2.0
    g = np.linspace(1e-3, 5.0, 5001)
    I, _, D = _sweep(mu_mk, dmu_mk_dI, MK05, None, s, g)
    assert np.all(D[I < ic - 1e-6] > 0) and np.all(D[I > ic + 1e-6] < 0)
    assert critical_inertial_number_mk(**MK01) == pytest.approx(0.8065, abs=1e-4)


def test_jfp_and_mk_with_n1_stay_well_posed_over_the_physical_range():
    g = np.geomspace(1e-6, 1e4, 4000)
    I, _, D = _sweep(mu_jfp, dmu_jfp_dI, JFP05, None, 1.0, g)
    assert np.all(D[I < 1e3] > 0)  # JFP: mu' > 0 for all I (below the i_cap of inertial.py)
    for mk, n1 in ((MK05, N1_05), (MK01, N1_01)):
        I_max = n1_max_inertial_number(n1["A"], n1["B"], n1["C"])
        for s in (1e-4, 1.0, 50.0):
            I, _, D = _sweep(mu_mk, dmu_mk_dI, mk, n1, s, g)
            inside = I < I_max * (1 - 1e-9)
            assert I.max() > 0.99 * I_max  # the sweep reaches the free-surface limit
            assert np.all(D[inside] > 0)


def test_ill_posed_region_on_a_profile_is_where_I_exceeds_I_c():
    """A linear velocity profile, MK without N1: I = gdot / sqrt(sigma_yy) grows upward."""
    theta = math.radians(42.0)
    phi, h, gdot = 0.6, 40.0, 0.5
    y = np.linspace(0.0, h, 401)
    hydro = phi * math.cos(theta) * (h - y)
    I, dI = inertial_number(np.full_like(y, gdot), hydro)
    reg = ill_posed_region(I, dI, hydro, partial(mu_mk, **MK05), partial(dmu_mk_dI, **MK05), y=y)
    ic = critical_inertial_number_mk(**MK05)
    depth_c = (gdot / ic) ** 2 / (phi * math.cos(theta))  # I > I_c above this depth
    assert reg.any and len(reg.intervals) == 1
    y_lo, y_hi = reg.intervals[0]
    assert y_lo == pytest.approx(h - depth_c, abs=h / 400)
    assert y_hi == pytest.approx(h - h / 400)  # the surface point itself is degenerate, excluded
    assert not reg.mask[-1]
    # with N1 the same profile is well-posed
    I1, dI1 = inertial_number(np.full_like(y, gdot), hydro, N1_05)
    reg1 = ill_posed_region(
        I1, dI1, hydro, partial(mu_mk, **MK05), partial(dmu_mk_dI, **MK05), N1_05, y=y
    )
    assert not reg1.any and reg1.intervals == () and reg1.fraction == 0.0


def test_bad_input():
    with pytest.raises(ValueError, match="I0"):
        critical_inertial_number_mk(0.2, 0.6, 0.2, 0.0)
    assert critical_inertial_number_mk(0.2, 0.6, 0.0, 0.3) == math.inf
    with pytest.raises(ValueError, match="y has shape"):
        ill_posed_region([0.1, 0.2], [1, 1], [1, 1], 0.3, 0.1, y=[0.0])
