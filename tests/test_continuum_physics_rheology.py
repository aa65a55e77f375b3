"""Constitutive laws (Eqs. 8-10, 13) and the inertial-number inversion (Eqs. 12, 14, 15)."""

# ruff: noqa: E741  (I is the paper's inertial number)

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paper_tables import DIL01, DIL05, JFP05, MK01, MK05, N1_01, N1_05

from continuum.inertial import inertial_number, pressure
from continuum.rheology import (
    dmu_jfp_dI,
    dmu_linear_dI,
    dmu_mk_dI,
    dn1_ratio_dI,
    dphi_dilatancy_dI,
    mu_jfp,
    mu_linear,
    mu_mk,
    n1_max_inertial_number,
    n1_ratio,
    n1_switch_point,
    phi_dilatancy,
)


def test_paper_yaml_matches_the_tables_used_here():
    import yaml

    from chuteflow import __file__ as pkg

    data = yaml.safe_load(open(pkg.replace("__init__.py", "data/paper_values.yaml")))
    rh = data["rheology"]
    assert rh["jfp"]["0.5"] == JFP05
    assert rh["mk"]["0.5"] == MK05 and rh["mk"]["0.1"] == MK01
    assert rh["dilatancy"]["0.5"] == DIL05 and rh["dilatancy"]["0.1"] == DIL01
    assert rh["normal_stress_difference"]["0.5"] == N1_05
    assert rh["normal_stress_difference"]["0.1"] == N1_01


def test_friction_laws_at_known_points():
    assert mu_linear(0.5, 0.29, 0.76) == pytest.approx(0.29 + 0.38)
    assert mu_jfp(0.0, **JFP05) == pytest.approx(0.23)
    assert mu_jfp(0.2, **JFP05) == pytest.approx(0.5 * (0.23 + 0.69))  # I = I0: half way
    assert mu_jfp(1e9, **JFP05) == pytest.approx(0.69, rel=1e-8)
    assert mu_mk(0.0, **MK05) == pytest.approx(0.24)
    assert mu_mk(0.39, **MK05) == pytest.approx(0.24 + 0.5 * (0.68 - 0.22 * 0.39))
    assert phi_dilatancy(0.5, **DIL05) == pytest.approx(0.82 - 0.155)


@pytest.mark.parametrize(
    "law,dlaw,params",
    [
        (mu_linear, dmu_linear_dI, dict(tan_theta_r=0.29, b=0.76)),
        (mu_jfp, dmu_jfp_dI, JFP05),
        (mu_mk, dmu_mk_dI, MK05),
        (mu_mk, dmu_mk_dI, MK01),
        (phi_dilatancy, dphi_dilatancy_dI, DIL05),
        (phi_dilatancy, dphi_dilatancy_dI, DIL01),
    ],
)
def test_derivatives_match_central_differences(law, dlaw, params):
    I = np.linspace(0.01, 2.5, 60)
    h = 1e-6
    fd = (law(I + h, **params) - law(I - h, **params)) / (2 * h)
    np.testing.assert_allclose(dlaw(I, **params), fd, rtol=1e-7, atol=1e-9)


def test_n1_switch_points_where_the_quadratic_meets_K():
    i05 = n1_switch_point(**N1_05)
    i01 = n1_switch_point(**N1_01)
    assert i05 == pytest.approx(0.0911, abs=5e-5)
    assert i01 == pytest.approx(0.0986, abs=5e-5)
    for p, ic in ((N1_05, i05), (N1_01, i01)):
        assert p["A"] * ic**2 + p["B"] * ic + p["C"] == pytest.approx(p["K"], abs=1e-14)
    assert n1_switch_point(**N1_05, continuous=False) == 0.1


def test_literal_f_jumps_at_I_star_and_continuous_f_does_not():
    eps = 1e-12
    lit = n1_ratio([0.1, 0.1 + eps], **N1_05, continuous=False)
    assert lit[0] == -0.06  # the paper's "I <= 0.1" includes I*
    assert lit[1] - lit[0] == pytest.approx(0.004, abs=1e-9)  # -0.056 vs -0.06
    ic = n1_switch_point(**N1_05)
    cont = n1_ratio([ic - eps, ic, ic + eps], **N1_05)
    assert np.ptp(cont) < 1e-11
    # the two laws differ only on (I_c, I*]
    I = np.linspace(0, 3, 3001)
    diff = n1_ratio(I, **N1_05) - n1_ratio(I, **N1_05, continuous=False)
    assert np.all(diff[(I <= ic) | (I > 0.1)] == 0)
    assert np.all(diff[(I > ic) & (I <= 0.1)] > 0)
    I2 = np.linspace(0.2, 2.0, 50)
    fd = (n1_ratio(I2 + 1e-6, **N1_05) - n1_ratio(I2 - 1e-6, **N1_05)) / 2e-6
    np.testing.assert_allclose(dn1_ratio_dI(I2, **N1_05), fd, rtol=1e-7)
    assert np.all(dn1_ratio_dI([0.0, 0.05], **N1_05) == 0)


def _residual(I, g, s, n1):
    """Eq. 14: I - g sqrt(2 - f(I)) / sqrt(2 sigma_yy)."""
    f = n1_ratio(I, **n1)
    return I - g * np.sqrt(2 - f) / np.sqrt(2 * s)


@pytest.mark.parametrize("params", [N1_05, N1_01])
@pytest.mark.parametrize("continuous", [True, False])
def test_inversion_satisfies_eq14_on_both_branches(params, continuous):
    n1 = dict(params, continuous=continuous)
    rng = np.random.default_rng(1)
    s = rng.uniform(0.05, 40.0, 4000)
    g = rng.uniform(0.0, 1.0, 4000) ** 3 * 10.0
    I, _ = inertial_number(g, s, n1)
    i_sw = n1_switch_point(**n1)
    # away from the literal switch's gap (no self-consistent root there, see the docstring)
    gap = (g / np.sqrt(2 * s) > 0.1 / np.sqrt(2 - params["K"]) * (1 - 1e-9)) & (I <= 0.1)
    ok = ~gap if not continuous else np.ones_like(I, bool)
    if continuous:
        assert not np.any(gap & (I > i_sw))
    const = ok & (I <= i_sw)
    quad = ok & (I > i_sw)
    assert const.sum() > 500 and quad.sum() > 500  # both branches exercised
    res = _residual(I, g, s, n1)
    np.testing.assert_allclose(res[const], 0, atol=1e-14 * 10)
    np.testing.assert_allclose(res[quad] / I[quad], 0, atol=5e-15 * 10)
    # the quadratic root is the '+' root of Eq. 15a with A0, B0, C0 as in the paper
    A0 = 2 * s + params["A"] * g**2
    B0 = params["B"] * g**2
    C0 = (params["C"] - 2) * g**2
    with np.errstate(invalid="ignore", divide="ignore"):
        paper = (-B0 + np.sqrt(B0**2 - 4 * A0 * C0)) / (2 * A0)
    np.testing.assert_allclose(I[quad], paper[quad], rtol=1e-10)


@pytest.mark.parametrize("params", [N1_05, N1_01])
def test_dI_dgdot_matches_finite_differences(params):
    s = np.array([0.3, 1.0, 5.0, 30.0])[:, None]
    g = np.geomspace(1e-3, 20.0, 200)[None, :]
    h = 1e-7 * g
    _, dI = inertial_number(g, s, params)
    Ip, _ = inertial_number(g + h, s, params)
    Im, _ = inertial_number(g - h, s, params)
    fd = (Ip - Im) / (2 * h)
    I, _ = inertial_number(g, s, params)
    ic = n1_switch_point(**params)
    away = np.abs(I - ic) > 1e-4  # one-sided at the kink of the continuous law
    np.testing.assert_allclose(dI[away], fd[away], rtol=1e-6)
    _, dI0 = inertial_number(g, s)
    np.testing.assert_allclose(dI0, np.broadcast_to(1 / np.sqrt(s), dI0.shape), rtol=1e-14)


@pytest.mark.parametrize("params", [N1_05, N1_01])
def test_continuous_inversion_is_single_valued_continuous_monotone(params):
    s = 2.0
    g = np.linspace(0.0, 2.0, 200001)
    I, dI = inertial_number(g, np.full_like(g, s), params)
    steps = np.diff(I)
    assert np.all(steps > 0)
    # no jump: every step is bounded by the local slope times the step
    assert np.max(steps / (dI[1:] * np.diff(g))) < 1.01
    # the literal switch: I drops where the constant branch gives up (the gap)
    Il, _ = inertial_number(g, np.full_like(g, s), dict(params, continuous=False))
    drops = np.diff(Il) < 0
    assert drops.sum() == 1
    k = np.argmax(drops)
    assert Il[k] <= 0.1 < Il[k] + 1e-5 and Il[k + 1] < 0.1
    # inside the gap Eq. 14 has no self-consistent root: the residual is not round-off
    assert abs(_residual(Il[k + 1], g[k + 1], s, dict(params, continuous=False))) > 1e-6


def test_free_surface_limit_is_bounded_with_n1_and_capped_without():
    I_max = n1_max_inertial_number(0.10, 0.43, -0.1)
    assert n1_ratio(I_max, **N1_05) == pytest.approx(2.0, abs=1e-13)
    I, dI = inertial_number([1.0, 100.0, 1e-3], [0.0, 0.0, 0.0], N1_05)
    np.testing.assert_allclose(I, I_max, rtol=1e-13)
    assert np.all(np.isfinite(dI)) and np.all(np.abs(dI) < 1e-12)
    I_s, _ = inertial_number(1.0, np.geomspace(1e-12, 1e-2, 5), N1_05)
    assert np.all(I_s < I_max) and np.all(np.diff(I_s) < 0)
    assert I_s[0] == pytest.approx(I_max, rel=1e-5)
    I0, dI0 = inertial_number([0.0, 0.0, 1.0, 1.0], [0.0, 1.0, 0.0, 1e-12])
    np.testing.assert_array_equal(I0, [0.0, 0.0, 1e3, 1e3])
    np.testing.assert_array_equal(dI0, [0.0, 1.0, 0.0, 0.0])
    I7, _ = inertial_number(1.0, 0.0, i_cap=7.0)
    assert I7 == 7.0
    Iz, dIz = inertial_number(0.0, 0.0, N1_05)
    assert Iz == 0.0 and dIz == 0.0


def test_pressure_eq11():
    I = np.array([0.05, 0.5, 1.5])
    s = np.array([1.0, 2.0, 3.0])
    f = n1_ratio(I, **N1_01)
    np.testing.assert_allclose(pressure(I, s, N1_01), 2 * s / (2 - f), rtol=1e-15)
    np.testing.assert_array_equal(pressure(I, s), s)
    assert pressure(0.05, 1.0, N1_01) == pytest.approx(2 / 2.06)


@settings(max_examples=200, deadline=None)
@given(
    g=st.floats(1e-6, 1e3, allow_nan=False),
    s=st.floats(1e-6, 1e3, allow_nan=False),
    e01=st.booleans(),
)
def test_inversion_roundtrip_property(g, s, e01):
    params = N1_01 if e01 else N1_05
    I, dI = inertial_number(g, s, params)
    assert np.isfinite(I) and np.isfinite(dI) and I > 0 and dI >= 0
    # Eq. 14 squared, I^2 2 sigma_yy = gdot^2 (2 - f(I)), relative to its terms' size: near the
    # free surface (2 - f -> 0) the unsquared form is ill-conditioned, this one is not
    f = n1_ratio(I, **params)
    lhs, rhs = I**2 * 2 * s, g**2 * (2 - f)
    assert abs(lhs - rhs) <= 1e-14 * (lhs + g**2 * (2 + abs(f)))


def test_bad_input_is_rejected_with_the_key_named():
    with pytest.raises(ValueError, match="abs_gdot"):
        inertial_number(-1.0, 1.0)
    with pytest.raises(ValueError, match="hydrostatic"):
        inertial_number(1.0, -1.0)
    with pytest.raises(ValueError, match="missing.*'K'"):
        inertial_number(1.0, 1.0, dict(A=0.1, B=0.4, C=-0.1))
    with pytest.raises(ValueError, match="K must be < 2"):
        inertial_number(1.0, 1.0, dict(N1_05, K=2.5))
    with pytest.raises(ValueError, match="A > 0"):
        n1_switch_point(A=-0.1, B=0.4, C=-0.1, K=-0.06)
    with pytest.raises(ValueError, match="never equals K"):
        n1_switch_point(A=0.1, B=0.4, C=0.1, K=-0.06)
    with pytest.raises(ValueError, match="I0"):
        mu_jfp(0.1, 0.2, 0.6, 0.0)
    with pytest.raises(ValueError, match="inertial number"):
        mu_mk(-0.1, **MK05)
