"""Known fields in, known numbers out: shear rate, stresses, spectra, steady state, slip, Re."""

import math

import numpy as np
import pytest

from analysis import layer, series
from analysis.profiles import strip_profile
from analysis.reynolds import reynolds_number


def _square_bed(n_cols=20, n_rows=15, r=0.5):
    col, row = np.meshgrid(np.arange(n_cols), np.arange(n_rows))
    return col.ravel() + 0.5, row.ravel() + 0.5, np.full(col.size, r)


def test_linear_shear_and_uniform_stress_are_recovered_exactly():
    x, y, r = _square_bed()
    gdot, v0 = 0.37, 1.25
    sigma = np.array([12.0, 10.0, -2.5])  # granular sigma_xx, sigma_yy, sigma_xy
    # LAMMPS virial of a uniform stress: -sigma x Voronoi cell area (1 on the unit lattice)
    stress = np.broadcast_to(-sigma, (y.size, 3))
    prof = strip_profile(y[None], r[None], (v0 + gdot * y)[None], np.zeros((1, y.size)), 20.0,
                         stress[None], n_strips=15)
    inner = prof.iloc[1:-1]
    np.testing.assert_allclose(inner["vx"], v0 + gdot * inner["y_mid"], atol=1e-12)
    np.testing.assert_allclose(inner["gdot"], gdot, atol=1e-12)
    p, n1, tau = 11.0, 2.0, 2.5
    np.testing.assert_allclose(inner["P"], p, atol=1e-12)
    np.testing.assert_allclose(inner["N1"], n1, atol=1e-12)
    np.testing.assert_allclose(inner["tau_yx"], tau, atol=1e-12)
    np.testing.assert_allclose(inner["mu"], tau / p, atol=1e-13)
    np.testing.assert_allclose(inner["I"], gdot / math.sqrt(p), atol=1e-13)
    np.testing.assert_allclose(inner["eta"], tau / gdot, atol=1e-11)
    assert (inner["rheology_defined"] == 1).all()
    assert inner["sigma_xx_kinetic"].abs().max() < 1e-12  # no fluctuations: round-off only


def test_shear_rate_from_a_noisy_random_bed():
    rng = np.random.default_rng(11)
    n_snap, n = 60, 400
    y = rng.uniform(0.5, 20.5, (n_snap, n))
    r = rng.uniform(0.475, 0.525, (n_snap, n))
    vx = 0.8 * y + rng.normal(0.0, 0.3, y.shape)
    prof = strip_profile(y, r, vx, np.zeros_like(y), 20.0, n_strips=21)
    bulk = prof.iloc[2:19]
    assert bulk["gdot"].mean() == pytest.approx(0.8, abs=0.01)
    assert np.abs(bulk["gdot"] - 0.8).max() < 0.08


def test_kinetic_stress_is_about_the_strip_mean_not_the_full_velocity():
    rng = np.random.default_rng(5)
    x, y, r = _square_bed(40, 12)
    n_snap = 60
    ys = np.broadcast_to(y, (n_snap, y.size))
    rs = np.broadcast_to(r, ys.shape)
    sig = 0.1
    vx = 100.0 + rng.normal(0.0, sig, ys.shape)  # fast plug flow + fluctuations
    vy = rng.normal(0.0, sig, ys.shape)
    prof = strip_profile(ys, rs, vx, vy, 40.0, n_strips=12)
    inner = prof.iloc[1:-1]
    expected = (math.pi / 4.0) * sig**2  # rho_p phi <v'^2>
    np.testing.assert_allclose(inner["sigma_xx_kinetic"], expected, rtol=0.1)
    np.testing.assert_allclose(inner["sigma_yy_kinetic"], expected, rtol=0.1)
    assert np.abs(inner["tau_yx_kinetic"]).max() < 0.15 * expected
    # LAMMPS's kinetic term with full velocities would be ~1e6 times larger
    assert inner["sigma_xx_kinetic"].max() < 1e-4 * (math.pi / 4.0) * 100.0**2


def test_sinusoid_plus_noise_gives_back_frequency_and_amplitude():
    rng = np.random.default_rng(2)
    dt, n = 0.1, 4000
    t = np.arange(n) * dt
    f0, a0 = 0.0437, 0.7  # deliberately between FFT bins
    x = 5.0 + a0 * np.sin(2 * np.pi * f0 * t + 0.4) + rng.normal(0.0, 0.5, n)
    peak = series.dominant_peak(x, dt)
    assert peak.verdict == series.PEAK
    assert peak.frequency == pytest.approx(f0, abs=0.05 / (n * dt))
    assert peak.amplitude == pytest.approx(a0, abs=0.05)
    freq, amp = series.amplitude_spectrum(x, dt)
    assert freq[np.argmax(amp)] == pytest.approx(f0, abs=1.0 / (n * dt))


@pytest.mark.parametrize("seed", range(5))
def test_a_drift_is_not_a_peak_and_does_not_hide_one(seed):
    """A window that still drifts (not quite steady) must not report its trend as a peak."""
    rng = np.random.default_rng(200 + seed)
    dt, n = 0.1, 3000
    t = np.arange(n) * dt
    ramp = 20.0 * t / t[-1]  # a drift 40x the noise over the window
    assert series.dominant_peak(ramp + rng.normal(0.0, 0.5, n), dt).verdict == series.NO_PEAK
    f0, a0 = 0.0613, 0.6
    peak = series.dominant_peak(ramp + a0 * np.sin(2 * np.pi * f0 * t)
                                + rng.normal(0.0, 0.5, n), dt)
    assert peak.verdict == series.PEAK
    assert peak.frequency == pytest.approx(f0, abs=0.1 / (n * dt))
    assert peak.amplitude == pytest.approx(a0, abs=0.06)


@pytest.mark.parametrize("seed", range(10))
def test_white_noise_gives_no_dominant_peak(seed):
    x = np.random.default_rng(100 + seed).normal(0.0, 1.0, 3000)
    peak = series.dominant_peak(x, 0.1)
    assert peak.verdict == series.NO_PEAK
    assert peak.power_ratio < 1.0


def test_steady_detection_on_a_relaxing_ke_series():
    rng = np.random.default_rng(4)
    t = np.arange(0.0, 600.0, 0.1)
    ke = 10.0 * (1.0 - np.exp(-t / 40.0)) + rng.normal(0.0, 0.1, t.size)
    res = series.detect_steady(t, {"ke": ke})
    assert res.is_steady, res.reason
    # the transient 10 exp(-t/40) falls to the noise (0.1 over ~ 6000 samples) by t ~ 250
    assert 100.0 <= res.t_start <= 300.0
    assert res.mean == pytest.approx(10.0, rel=0.01)
    drifting = series.detect_steady(t, {"ke": 0.05 * t + 1.0 + rng.normal(0.0, 0.1, t.size)})
    assert not drifting.is_steady and "still drifts" in drifting.reason


def test_slip_fit_recovers_v_ss_and_t_s():
    rng = np.random.default_rng(9)
    t = np.arange(5.0, 800.0, 6.0)
    v_true = layer.slip_law(t, 4.0, 80.0)
    v = v_true * (1.0 + rng.normal(0.0, 0.03, t.size))
    fit = layer.fit_slip(t, v)
    assert abs(fit.v_ss - 4.0) < 3 * fit.v_ss_err
    assert abs(fit.t_s - 80.0) < 3 * fit.t_s_err
    assert 0.03 < fit.scatter < 0.1  # 95 % band of 3 % Gaussian scatter ~ 6 %


def test_layer_average_velocity_and_bulk_height():
    x, y, r = _square_bed(10, 10)
    prof = strip_profile(y[None], r[None], (2.0 * y)[None], np.zeros((1, y.size)), 10.0,
                         n_strips=10)
    # v = 2 y on a uniform lattice, strip-averaged: v_avg = (1/h) sum 2 y_mid * 1 = h for h = 10
    assert layer.layer_average_velocity(prof, 10.0) == pytest.approx(10.0, rel=1e-12)
    phi_bulk = layer.bulk_average(prof, "phi", 10.0)
    assert phi_bulk == pytest.approx(math.pi / 4, rel=1e-12)
    total = y.size * math.pi * 0.25
    assert layer.bulk_height(total, 10.0, phi_bulk) == pytest.approx(10.0, rel=1e-12)
    assert layer.slip_velocity(prof) == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(ValueError, match="bulk range"):
        layer.bulk_average(prof, "phi", 10.0, (0.8, 0.2))


def test_reynolds_number_definition_and_bad_input():
    assert reynolds_number(0.8, 50.0, 40.0, 2.0) == pytest.approx(800.0)
    with pytest.raises(ValueError, match="viscosity must be > 0"):
        reynolds_number(0.8, 50.0, 40.0, 0.0)
