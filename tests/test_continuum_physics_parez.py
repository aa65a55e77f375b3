"""Parez et al. (2016) start-up series (continuum/parez.py) checked against its own derivation."""

# ruff: noqa: E741  (I is the paper's inertial number)
from __future__ import annotations

import math
from functools import partial

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import jv

from continuum.inertial import inertial_number
from continuum.parez import (
    bessel_zeros_minus_third,
    paper_t1,
    parez_coefficients,
    parez_mode_derivatives,
    parez_modes,
    parez_one_term_v_avg,
    parez_one_term_velocity,
    parez_shear_rate,
    parez_time_scales,
    parez_v_avg,
    parez_velocity,
)
from continuum.rheology import mu_linear
from continuum.steady import steady_state

# Fig. 3a / Fig. 4 of the paper: linear law fitted to e_n = 0.5; a small layer for speed
TR, B = 0.29, 0.76
PHI, H = 0.80, 30.0
CASE = dict(tan_theta_r=TR, b=B, phi=PHI, h=H)


def test_zeros_of_J_minus_third():
    j = bessel_zeros_minus_third(60)
    assert np.all(np.abs(jv(-1 / 3, j)) < 1e-13)
    assert np.all(np.diff(j) > 3.0)  # simple, increasing, none skipped (spacing -> pi)
    mcmahon = (np.arange(1, 61) - 5 / 12) * np.pi
    np.testing.assert_allclose(j[20:], mcmahon[20:], rtol=1e-4)
    assert j[0] == pytest.approx(1.86635, abs=1e-5)
    # Rayleigh sum for the zeros of J_nu: sum j^-4 = 1 / (16 (nu+1)^2 (nu+2)) = 27/320
    assert np.sum(bessel_zeros_minus_third(2000) ** -4.0) == pytest.approx(27 / 320, rel=1e-10)


@pytest.mark.parametrize("n", [1, 2, 5, 12])
def test_each_mode_solves_the_ode_and_both_boundary_conditions(n):
    j = bessel_zeros_minus_third(n)[-1]
    kappa = 9 * j**2 / (16 * H**1.5)  # (sqrt(z) X')' + kappa X = 0
    z = np.linspace(0.5, H - 0.5, 300)
    dz = 1e-4
    X = lambda zz: parez_modes(zz, H, n)[-1]  # noqa: E731
    dX = lambda zz: parez_mode_derivatives(zz, H, n)[-1]  # noqa: E731
    np.testing.assert_allclose(dX(z), (X(z + dz) - X(z - dz)) / (2 * dz), rtol=1e-6, atol=1e-9)
    flux = lambda zz: np.sqrt(zz) * dX(zz)  # noqa: E731
    lhs = (flux(z + dz) - flux(z - dz)) / (2 * dz)
    scale = np.max(np.abs(kappa * X(z)))
    np.testing.assert_allclose(lhs + kappa * X(z), 0, atol=1e-6 * scale)
    assert abs(X(H)) < 1e-13  # v = 0 at the base, z = h
    z_small = np.array([1e-10, 1e-6, 1e-3])
    assert np.all(np.abs(flux(z_small)) < 10 * z_small * np.max(np.abs(X(z))))  # tau -> 0 at top
    assert X(0.0) == pytest.approx(float(X(1e-12)), rel=1e-6)  # finite surface value


def test_modes_orthogonal_and_coefficients_by_quadrature():
    n = 6
    a = parez_coefficients(H, n)
    for m in range(n):
        for k in range(m, n):
            val, _ = quad(
                lambda zz, m=m, k=k: parez_modes(zz, H, n)[m] * parez_modes(zz, H, n)[k],
                0,
                H,
                limit=200,
            )
            if m == k:
                j = bessel_zeros_minus_third(n)[m]
                dj = -jv(2 / 3, j) - jv(-1 / 3, j) / (3 * j)
                assert val == pytest.approx(2 / 3 * H**1.5 * dj**2, rel=1e-8)
                proj, _ = quad(
                    lambda zz, m=m: (H**1.5 - zz**1.5) * parez_modes(zz, H, n)[m], 0, H, limit=200
                )
                assert proj / val == pytest.approx(a[m], rel=1e-8)
            else:
                assert abs(val) < 1e-8 * H**1.5


def test_late_time_limit_is_the_exact_steady_profile():
    theta = 24.0
    s = steady_state(theta, partial(mu_linear, tan_theta_r=TR, b=B), h_min=H, phi_max=PHI)
    y = np.linspace(0, H, 61)
    T = parez_time_scales(theta, **CASE, n_terms=1)[0]
    v = parez_velocity(y, 60 * T, theta, **CASE, n_terms=50)
    np.testing.assert_allclose(v, s.velocity(y), rtol=1e-12, atol=1e-12)
    assert parez_v_avg(60 * T, theta, **CASE, n_terms=50) == pytest.approx(s.v_avg, rel=1e-12)
    gd = parez_shear_rate(y[:-1], 60 * T, theta, **CASE, n_terms=50)
    np.testing.assert_allclose(gd, s.shear_rate(y[:-1]), rtol=1e-12)


def test_at_t0_the_series_vanishes_with_error_falling_in_n():
    theta = 30.0
    y = np.linspace(0, H, 121)
    v_scale = steady_state(
        theta, partial(mu_linear, tan_theta_r=TR, b=B), h_min=H, phi_max=PHI
    ).v_surface
    errs = [
        np.max(np.abs(parez_velocity(y, 0.0, theta, **CASE, n_terms=n))) / v_scale
        for n in (1, 3, 10, 50, 200)
    ]
    assert all(e2 < e1 for e1, e2 in zip(errs, errs[1:], strict=False))
    # slow at t = 0 (terms ~ j_n^-2.8 at the surface: error ~ n^-1.8), fast for any t > 0
    assert errs[0] > 0.03 and errs[-1] < 2e-6
    avg = [abs(float(parez_v_avg(0.0, theta, **CASE, n_terms=n))) for n in (1, 3, 50)]
    assert avg[0] > avg[1] > avg[2] and avg[2] < 1e-6 * v_scale


def test_series_solves_the_momentum_balance_with_tau_from_the_rheology():
    """phi v_t = phi sin(theta) + d tau/dy with tau = mu_linear(I) P, P = phi cos (h - y)."""
    theta = 26.0
    th = math.radians(theta)
    T1 = parez_time_scales(theta, **CASE, n_terms=1)[0]
    t = 0.3 * T1
    dt = 1e-4 * T1
    y = np.linspace(1.0, H - 1.0, 200)
    v_t = (
        parez_velocity(y, t + dt, theta, **CASE, n_terms=60)
        - parez_velocity(y, t - dt, theta, **CASE, n_terms=60)
    ) / (2 * dt)

    def tau(yy):
        gd = parez_shear_rate(yy, t, theta, **CASE, n_terms=60)
        assert np.all(gd >= 0)
        hydro = PHI * math.cos(th) * (H - yy)
        I, _ = inertial_number(gd, hydro)
        return mu_linear(I, TR, B) * hydro

    dy = 1e-4
    dtau = (tau(y + dy) - tau(y - dy)) / (2 * dy)
    res = PHI * v_t - (PHI * math.sin(th) + dtau)
    assert np.max(np.abs(res)) < 1e-5 * PHI * math.sin(th)


def test_first_term_and_the_papers_T1():
    theta = 24.0
    T = parez_time_scales(theta, **CASE, n_terms=3)
    j1 = bessel_zeros_minus_third(1)[0]
    assert T[0] == pytest.approx(
        16 / (9 * j1**2) * math.sqrt(PHI) * H**1.5 / (B * math.sqrt(math.cos(math.radians(theta)))),
        rel=1e-14,
    )
    ratio = paper_t1(theta, B, PHI, H) / T[0]
    assert ratio == pytest.approx(0.9797, abs=1e-4)  # the paper's 0.5 vs 16 / (9 j1^2) = 0.5104
    # Eq. 21's shape (h^1.5 - z^1.5) is the first mode only approximately: 5.3 % of h^1.5
    z = np.linspace(0, H, 301)
    first = parez_coefficients(H, 1)[0] * parez_modes(z, H, 1)[0]
    dev = np.max(np.abs(first - (H**1.5 - z**1.5))) / H**1.5
    assert 0.05 < dev < 0.056
    # so with the derived T1 the one-term form agrees with the full series once the higher
    # modes have died out (here within 0.2 % at t = 3 T1 on v_avg)
    for t_over in (3.0, 6.0):
        t = t_over * T[0]
        one = parez_one_term_v_avg(t, theta, **CASE, t1=T[0])
        full = parez_v_avg(t, theta, **CASE, n_terms=50)
        assert abs(one / full - 1) < 2e-3 * math.exp(-(t_over - 3.0))
    y = np.linspace(0, H, 31)
    np.testing.assert_allclose(
        parez_one_term_velocity(y, 1e9, theta, **CASE), parez_velocity(y, 1e9, theta, **CASE)
    )


def test_one_term_form_is_about_24_percent_high_at_the_surface_early():
    """The issue's figure: at t ~ 0.1 T1 the one-term form overshoots the surface velocity."""
    theta = 24.0
    T1 = parez_time_scales(theta, **CASE, n_terms=1)[0]
    t = 0.1 * T1
    exact = parez_velocity(H, t, theta, **CASE, n_terms=50)
    assert float(exact) == pytest.approx(
        float(parez_velocity(H, t, theta, **CASE, n_terms=400)), rel=1e-9
    )
    over_derived = parez_one_term_velocity(H, t, theta, **CASE, t1=T1) / exact - 1
    over_paper = parez_one_term_velocity(H, t, theta, **CASE) / exact - 1
    assert over_derived == pytest.approx(0.243, abs=0.002)
    assert over_paper == pytest.approx(0.2676, abs=0.002)
    # the three-term series (the paper's Fig. 4 solid line) is already within 0.3 % there
    three = parez_velocity(H, t, theta, **CASE, n_terms=3)
    assert abs(three / exact - 1) < 3e-3


def test_bad_input():
    with pytest.raises(ValueError, match="n_terms"):
        parez_velocity(1.0, 1.0, 24.0, **CASE, n_terms=0)
    with pytest.raises(ValueError, match="tan_theta_r"):
        parez_velocity(1.0, 1.0, 15.0, **CASE)  # tan 15 = 0.268 < 0.29
    with pytest.raises(ValueError, match=r"y \(height above the base\)"):
        parez_velocity(H + 1, 1.0, 24.0, **CASE)
    with pytest.raises(ValueError, match="t must be"):
        parez_v_avg(-1.0, 24.0, **CASE)


def test_shear_rate_stays_non_negative_the_assumption_of_the_linear_problem():
    theta = 24.0
    T1 = parez_time_scales(theta, **CASE, n_terms=1)[0]
    y = np.linspace(0, H, 301)
    scale = float(parez_shear_rate(0.0, 1e9, theta, **CASE))
    for t_over in (1e-3, 1e-2, 0.1, 1.0, 5.0):
        gd = parez_shear_rate(y, t_over * T1, theta, **CASE, n_terms=200)
        assert gd.min() >= -1e-12 * scale
        assert gd[-1] == 0.0  # tau = 0 at the free surface: gdot = 0 there for linear mu
