"""The steady test's drift statistic and its 1-sigma error (analysis.series.last_half_drift)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter

from analysis import series

T = np.arange(0.0, 1000.0, 0.1)


def ar1(rng: np.random.Generator, phi: float, n: int) -> np.ndarray:
    """Stationary AR(1) noise of unit innovations, correlated over ~ 1 / (1 - phi) samples."""
    start = rng.normal(0.0, 1.0 / np.sqrt(1.0 - phi ** 2))
    return lfilter([1.0], [1.0, -phi], rng.normal(0.0, 1.0, n), zi=[phi * start])[0]


def test_drift_is_the_signed_change_of_the_last_half_over_the_late_mean():
    rising = 1.0 + 1e-3 * T
    steady = series.detect_steady(T, rising)
    # the last half's line changes KE by 1e-3 * 500; the last quarter's mean is ~1.875
    late_mean = float(np.mean(rising[T >= T[-1] - 0.25 * (T[-1] - T[0])]))
    assert steady.drift == pytest.approx(1e-3 * 0.5 * (T[-1] - T[0]) / late_mean, rel=1e-9)
    assert steady.drift_err < 1e-9
    assert not steady.is_steady and "+26.7% +- 0.0%" in steady.reason
    falling = series.detect_steady(T, 3.0 - 1e-3 * T)
    assert falling.drift < -0.05 and not falling.is_steady


@pytest.mark.parametrize("phi", [0.9, 0.98])
def test_drift_error_matches_the_spread_of_drifts_of_correlated_stationary_noise(phi):
    """Over 200 stationary series, the drifts scatter as their reported 1-sigma says.

    Least squares alone, which takes the 10,000 samples as independent, would report an
    error sqrt((1 + phi) / (1 - phi)) = 4.4 (phi = 0.9) and 9.9 (0.98) times too small.
    """
    rng = np.random.default_rng(7)
    drifts, errors = [], []
    for _ in range(200):
        ke = 10.0 + 0.05 * ar1(rng, phi, T.size)
        drift, err = series.last_half_drift(T, ke, 10.0)
        drifts.append(drift)
        errors.append(err)
    drifts, errors = np.array(drifts), np.array(errors)
    assert 0.75 < np.std(drifts) / np.mean(errors) < 1.3
    assert 0.55 < np.mean(np.abs(drifts) < errors) < 0.82


def test_a_steady_verdict_carries_its_drift_and_error():
    rng = np.random.default_rng(3)
    ke = 10.0 * (1.0 - np.exp(-T / 40.0)) + 0.1 * ar1(rng, 0.9, T.size)
    steady = series.detect_steady(T, ke)
    assert steady.is_steady
    assert abs(steady.drift) < 3 * steady.drift_err + 1e-3
    assert 0 < steady.drift_err < 0.01
    assert "+-" in steady.reason


def test_too_few_samples_in_the_last_half_is_refused_by_name():
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 100.0])
    with pytest.raises(ValueError, match="at least 3 samples in the last half"):
        series.last_half_drift(t, np.ones_like(t), 1.0)


def test_steady_window_starts_at_the_latest_at_the_middle_of_a_run_that_passes_the_drift_test():
    t = np.arange(0.0, 600.0, 0.1)
    late_bump = np.where((t >= 360) & (t < 380), 10.8, 10.0)  # one block 8 % high, late
    res = series.detect_steady(t, late_bump, block=20.0, tol=0.05)
    assert res.is_steady and abs(res.drift) < 0.05
    assert res.t_start == pytest.approx(299.95)  # the block test alone: 380 (220 of 600)
    early = np.where((t >= 100) & (t < 120), 10.8, 10.0)
    assert series.detect_steady(t, early, block=20.0, tol=0.05).t_start == 120.0  # a bound
