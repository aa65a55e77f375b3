"""Exact steady states (continuum/steady.py): the balance, the Bagnold profile, the edge cases."""

# ruff: noqa: E741  (I is the paper's inertial number)
from __future__ import annotations

import math
from functools import partial

import numpy as np
import pytest
from paper_tables import DIL01, DIL05, JFP05, MK01, MK05, N1_01, N1_05

from continuum.inertial import inertial_number, pressure
from continuum.rheology import (
    mu_jfp,
    mu_linear,
    mu_mk,
    n1_ratio,
    n1_switch_point,
    phi_dilatancy,
)
from continuum.steady import NoSteadyState, steady_state
from continuum.wellposedness import critical_inertial_number_mk

MODELS = {
    "mk05+n1+dil": (MK05, N1_05, DIL05),
    "mk01+n1+dil": (MK01, N1_01, DIL01),
    "mk05+n1": (MK05, N1_05, None),
    "mk01": (MK01, None, DIL01),
}


def _laws(mk, n1, dil):
    mu = partial(mu_mk, **mk)
    f = None if n1 is None else partial(n1_ratio, **n1)
    phi = None if dil is None else partial(phi_dilatancy, **dil)
    return mu, f, phi


@pytest.mark.parametrize("theta", [16.0, 20.0, 24.0, 28.0, 32.0])
def test_jfp_matches_its_closed_form(theta):
    t = math.tan(math.radians(theta))
    exact = JFP05["I0"] * (t - JFP05["mu_s"]) / (JFP05["mu_m"] - t)
    s = steady_state(theta, partial(mu_jfp, **JFP05), phi=partial(phi_dilatancy, **DIL05))
    assert s.I == pytest.approx(exact, rel=1e-12)
    assert s.mu == pytest.approx(t, rel=1e-13)
    assert s.phi == pytest.approx(0.82 - 0.31 * exact, rel=1e-13)
    assert s.h == pytest.approx(50.0 * 0.82 / s.phi, rel=1e-14)
    assert s.other_roots == ()


def test_jfp_at_34_degrees_has_a_root_but_the_dilatancy_law_fails_there():
    t = math.tan(math.radians(34.0))
    exact = JFP05["I0"] * (t - JFP05["mu_s"]) / (JFP05["mu_m"] - t)  # 5.74: far out
    assert steady_state(34.0, partial(mu_jfp, **JFP05)).I == pytest.approx(exact, rel=1e-12)
    with pytest.raises(NoSteadyState, match="not a solids fraction"):
        steady_state(34.0, partial(mu_jfp, **JFP05), phi=partial(phi_dilatancy, **DIL05))


def test_linear_law_closed_form():
    s = steady_state(24.0, partial(mu_linear, tan_theta_r=0.29, b=0.76), h_min=30.0, phi_max=0.8)
    t = math.tan(math.radians(24.0))
    assert s.I == pytest.approx((t - 0.29) / 0.76, rel=1e-12)
    assert s.h == 30.0 and s.phi == 0.8  # phi=None: constant phi_max, h = h_min


@pytest.mark.parametrize("theta", [36.0, 38.0, 42.0])
def test_jfp_above_mu_m_has_no_steady_state(theta):
    with pytest.raises(NoSteadyState, match="no steady state.*exceeds the largest value") as ex:
        steady_state(theta, partial(mu_jfp, **JFP05))
    # the supremum it reports is mu_m (approached as I -> infinity)
    sup = float(str(ex.value).split("= ")[2].split(" ")[0])
    assert sup == pytest.approx(0.69, abs=1e-5)
    assert isinstance(ex.value, ValueError)


def test_below_the_yield_angle_there_is_no_flow():
    with pytest.raises(NoSteadyState, match="no flow"):
        steady_state(12.0, partial(mu_jfp, **JFP05))  # tan 12 = 0.213 < mu_s = 0.23
    with pytest.raises(NoSteadyState, match="no flow"):
        # with N1 the yield ratio is 2 mu_s / (2 - K) = 0.2524 for e_n = 0.1; tan 14 = 0.2493
        steady_state(14.0, *_laws(MK01, N1_01, DIL01))


@pytest.mark.parametrize("name", sorted(MODELS))
@pytest.mark.parametrize("theta", [18.0, 22.0, 26.0, 30.0, 36.0, 42.0])
def test_root_satisfies_the_balance_and_profile_is_consistent(name, theta):
    mk, n1, dil = MODELS[name]
    mu, f, phi = _laws(mk, n1, dil)
    try:
        s = steady_state(theta, mu, f, phi, h_min=40.0, v_slip=1.5)
    except NoSteadyState:
        # only MK without N1 above the maximum of mu_mk may fail here
        assert n1 is None and math.tan(math.radians(theta)) > float(
            mu(critical_inertial_number_mk(**mk))
        )
        return
    t = math.tan(math.radians(theta))
    fI = 0.0 if f is None else float(f(s.I))
    assert 2 * float(mu(s.I)) / (2 - fI) == pytest.approx(t, rel=1e-12)
    # independent cross-check: feed the profile's own shear rate through Eqs. 14-16
    y = np.linspace(0.0, s.h, 401)[:-1]
    depth = s.h - y
    hydro = s.phi * math.cos(math.radians(theta)) * depth
    gdot = np.gradient(s.velocity(y), y, edge_order=2)
    inner = y < 0.9 * s.h  # (h - y)^0.5 is not smooth at the surface; FD checks the interior
    np.testing.assert_allclose(gdot[inner], s.shear_rate(y)[inner], rtol=2e-4)
    I, _ = inertial_number(s.shear_rate(y), hydro, None if n1 is None else n1)
    np.testing.assert_allclose(I, s.I, rtol=1e-12)
    tau = mu(I) * pressure(I, hydro, n1)
    np.testing.assert_allclose(tau, s.phi * math.sin(math.radians(theta)) * depth, rtol=1e-12)
    # profile ends, and v_avg as a quadrature of the profile
    assert s.velocity(0.0) == pytest.approx(1.5) and s.velocity(s.h) == pytest.approx(s.v_surface)
    yq = np.linspace(0, s.h, 20001)
    vq = s.velocity(yq)
    trap = np.sum(0.5 * (vq[1:] + vq[:-1]) * np.diff(yq)) / s.h
    assert trap == pytest.approx(s.v_avg, rel=1e-6)
    if dil is not None:
        assert s.h * s.phi == pytest.approx(40.0 * 0.82, rel=1e-14)  # mass balance


def test_mk_n1_at_42_degrees_for_e01_is_near_I_1p5():
    s = steady_state(42.0, *_laws(MK01, N1_01, DIL01))
    assert 1.45 < s.I < 1.55  # the paper's range for e_n = 0.1 is I in [0.1, 1.5]
    assert s.phi == pytest.approx(0.82 - 0.30 * s.I**0.99)


def test_mk_without_n1_has_roots_only_below_the_maximum_of_mu():
    ic = critical_inertial_number_mk(**MK05)
    assert ic == pytest.approx(0.775, abs=1e-3)
    mu_max = float(mu_mk(ic, **MK05))
    theta_max = math.degrees(math.atan(mu_max))
    assert 30.0 < theta_max < 30.2
    mu = partial(mu_mk, **MK05)
    below = steady_state(theta_max - 0.05, mu)
    assert below.I < ic
    assert len(below.other_roots) == 1 and below.other_roots[0] > ic  # the falling branch
    with pytest.raises(NoSteadyState, match="exceeds the largest value"):
        steady_state(theta_max + 0.05, mu)
    for theta in (32.0, 36.0, 42.0):
        with pytest.raises(NoSteadyState):
            steady_state(theta, mu)


def test_dilation_switch_and_constant_phi():
    mu, f, phi = _laws(MK05, N1_05, DIL05)
    on = steady_state(30.0, mu, f, phi, h_min=20.0)
    off = steady_state(30.0, mu, f, phi, h_min=20.0, dilation=False)
    assert on.I == off.I and on.phi == off.phi
    assert off.h == 20.0 and on.h == pytest.approx(20.0 * 0.82 / on.phi)
    assert on.v_avg / off.v_avg == pytest.approx((on.h / off.h) ** 1.5, rel=1e-12)


def test_continuous_and_literal_switch_agree_above_I_star_and_differ_in_between():
    """The difference documented in continuum/rheology.py, measured on steady states."""
    mu = partial(mu_mk, **MK05)
    phi = partial(phi_dilatancy, **DIL05)
    cont = partial(n1_ratio, **N1_05)
    lit = partial(n1_ratio, **N1_05, continuous=False)
    for theta in (24.0, 36.0, 42.0):  # bulk I > 0.1: the very same state
        a, b = steady_state(theta, mu, cont, phi), steady_state(theta, mu, lit, phi)
        assert a.I == b.I and a.v_avg == b.v_avg and a.h == b.h
    # the window of angles whose continuous bulk I lies in (I_c, I*]
    ic = n1_switch_point(**N1_05)
    lo = math.degrees(math.atan(2 * float(mu(ic)) / (2 - N1_05["K"])))
    hi = math.degrees(math.atan(2 * float(mu(0.1)) / (2 - float(cont(0.1)))))
    assert lo == pytest.approx(19.511, abs=1e-3) and hi == pytest.approx(20.006, abs=1e-3)
    lit_gap_lo = math.degrees(math.atan(2 * float(mu(0.1)) / (2 - N1_05["K"])))
    assert lo < lit_gap_lo < hi
    # below the literal law's jump both give a root; the literal one (f = K < quadratic there,
    # so a smaller stress ratio at equal I) is larger, both inside (I_c, I*]
    mid = 0.5 * (lo + lit_gap_lo)
    a, b = steady_state(mid, mu, cont, phi), steady_state(mid, mu, lit, phi)
    assert ic < a.I < b.I <= 0.1
    # inside the jump the literal law has no exact root (20 deg is in it)
    assert lit_gap_lo < 20.0 < hi
    with pytest.raises(NoSteadyState, match="jump"):
        steady_state(20.0, mu, lit, phi)
    assert ic < steady_state(20.0, mu, cont, phi).I <= 0.1


@pytest.mark.parametrize("bad", [0.0, 90.0, -5.0, float("nan")])
def test_bad_angle_is_rejected(bad):
    with pytest.raises(ValueError, match=r"theta_deg must lie in \(0, 90\)"):
        steady_state(bad, partial(mu_jfp, **JFP05))


def test_profile_rejects_points_outside_the_layer():
    s = steady_state(24.0, partial(mu_jfp, **JFP05))
    with pytest.raises(ValueError, match=r"y must lie in \[0, h\]"):
        s.velocity(s.h * 1.01)
