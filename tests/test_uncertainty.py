"""Errors from the correlation time, the steady test's false-alarm rate, and the coverage of
the 1-sigma intervals on synthetic series with known answers (analysis/uncertainty.py,
analysis.series.detect_steady). benchmarks/error_coverage.py prints the full table."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.signal import lfilter
from tiers import slow

from analysis import layer, series, uncertainty
from analysis.case import window_independence


def ar1(rng: np.random.Generator, phi: float, n: int) -> np.ndarray:
    """Stationary AR(1) noise of unit innovations: statistical inefficiency (1+phi)/(1-phi)."""
    start = rng.normal(0.0, 1.0 / np.sqrt(1.0 - phi ** 2))
    return lfilter([1.0], [1.0, -phi], rng.normal(0.0, 1.0, n), zi=[phi * start])[0]


def sampling_band(p: float, trials: int) -> float:
    """Three standard errors of a coverage fraction p measured over ``trials``."""
    return 3.0 * math.sqrt(p * (1.0 - p) / trials)


def test_mean_errors_cover_the_true_mean_at_their_nominal_rates():
    """AR(1), phi = 0.9 (g = 19): 1- and 2-sigma intervals cover the true mean 0 at 68 % and
    95 %, within the sampling error of 400 trials; the naive s / sqrt(n), which takes the
    samples as independent, covers it far less often."""
    rng = np.random.default_rng(11)
    trials, one, two, naive = 400, 0, 0, 0
    for _ in range(trials):
        x = ar1(rng, 0.9, 2000)
        m = uncertainty.time_mean(x)
        assert m.determined
        one += abs(m.value) < m.err
        two += abs(m.value) < 2.0 * m.err
        naive += abs(m.value) < np.std(x, ddof=1) / np.sqrt(x.size)
    assert abs(one / trials - 0.683) < sampling_band(0.683, trials)
    assert abs(two / trials - 0.954) < sampling_band(0.954, trials)
    assert naive / trials < 0.3


def test_statistical_inefficiency_of_ar1_noise_is_its_known_value():
    rng = np.random.default_rng(3)
    g = [uncertainty.statistical_inefficiency(ar1(rng, 0.8, 20000)) for _ in range(20)]
    assert np.mean(g) == pytest.approx((1 + 0.8) / (1 - 0.8), rel=0.1)
    assert uncertainty.statistical_inefficiency(np.ones(100)) == 1.0


def test_a_series_too_short_for_its_correlation_time_gets_no_error():
    x = ar1(np.random.default_rng(5), 0.99, 800)  # g ~ 200: n_eff ~ 4
    m = uncertainty.time_mean(x)
    assert not m.determined and math.isnan(m.err)
    assert m.reason.startswith("not determined: too short (n_eff = ")
    assert m.n_eff < uncertainty.MIN_EFFECTIVE


def test_window_means_of_a_few_independent_windows_cover_at_68_percent():
    """The Student factor: s / sqrt(3) alone would cover 3 normal windows' mean only 58 % of
    the time."""
    rng = np.random.default_rng(8)
    for n in (3, 5):
        values = rng.normal(0.0, 1.0, (3000, n))
        hits = [abs(m.value) < m.err for m in map(uncertainty.window_mean, values)]
        assert abs(np.mean(hits) - 0.683) < sampling_band(0.683, 3000)
    plain = np.abs(values.mean(axis=1)) < values.std(axis=1, ddof=1) / np.sqrt(5)
    assert np.mean(plain) < 0.66


def test_fewer_than_three_independent_windows_give_no_error():
    m = uncertainty.window_mean(np.array([1.0, 1.2]))
    assert not m.determined and "too few independent windows (2.0 < 3)" in m.reason
    m = uncertainty.window_mean(np.array([1.0, 1.2, 1.1, 0.9]), n_eff=2.0)
    assert not m.determined and m.value == pytest.approx(1.05)


def test_windows_closer_than_the_correlation_time_count_as_fewer():
    times = np.array([100.0, 200.0, 300.0, 400.0])
    assert window_independence(times, 50.0) == 4.0
    assert window_independence(times, 200.0) == 2.0
    assert window_independence(times, 1e6) == 1.0
    assert window_independence(times[:1], 10.0) == 1.0


def test_the_trend_of_a_straight_line_is_its_change_with_no_error():
    t = np.arange(0.0, 100.0, 0.1)
    tr = uncertainty.trend(t, 2.0 + 0.01 * t)
    assert tr.change == pytest.approx(0.01 * (t[-1] - t[0]), rel=1e-9)
    assert tr.err < 1e-9 and tr.z > 1e6
    with pytest.raises(ValueError, match="at least 3 samples"):
        uncertainty.trend(t[:2], t[:2])


def test_trend_errors_match_the_scatter_of_trends_of_correlated_noise():
    """Least squares alone would report errors sqrt(19) = 4.4 times too small (phi = 0.9)."""
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 300.0, 0.1)
    trends = [uncertainty.trend(t, ar1(rng, 0.9, t.size)) for _ in range(200)]
    changes = np.array([tr.change for tr in trends])
    errors = np.array([tr.err for tr in trends])
    assert 0.8 < np.std(changes) / np.mean(errors) < 1.25
    assert 0.55 < np.mean(np.abs(changes) < errors) < 0.8


def test_steady_test_names_the_drifting_series_and_the_too_short_one():
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 600.0, 0.1)
    ke = 10.0 + 0.1 * ar1(rng, 0.9, t.size)
    rising = 5.0 + 2e-3 * t + 0.05 * ar1(rng, 0.9, t.size)
    res = series.detect_steady(t, {"ke": ke, "vcom_x": rising})
    assert not res.is_steady and res.trend_quantity == "vcom_x"
    assert res.reason.startswith("still drifts: vcom_x changes +")
    assert res.trend_z > res.z_critical == pytest.approx(uncertainty.trend_z(0.05, 2))
    slow_noise = 10.0 + ar1(rng, 0.995, 1000)
    short = series.detect_steady(t[:1000], {"ke": slow_noise})
    assert not short.is_steady and "too short: ke holds n_eff = " in short.reason
    with pytest.raises(ValueError, match="--steady-alpha"):
        series.detect_steady(t, {"ke": ke}, alpha=1.5)
    with pytest.raises(ValueError, match="samples, the times"):
        series.detect_steady(t, {"ke": ke, "h_bulk": ke[:-1]})


@slow
def test_false_alarm_rate_of_the_steady_test_on_stationary_cases_is_alpha():
    """Three stationary AR(1) series per case (as KE, v_com, h_bulk): at most 5 % of the cases
    are called unsteady, within the sampling error of 300 trials (later starts, tried after
    an alarm, only lower the rate)."""
    rng = np.random.default_rng(21)
    t = np.arange(0.0, 400.0, 0.1)
    alarms = 0
    trials = 300
    for _ in range(trials):
        case = {name: level + scale * ar1(rng, 0.9, t.size)
                for name, level, scale in (("ke", 10, 0.5), ("vcom_x", 5, 0.2),
                                           ("h_bulk", 20, 0.3))}
        alarms += not series.detect_steady(t, case).is_steady
    assert alarms / trials < 0.05 + sampling_band(0.05, trials)


@slow
def test_a_steady_verdict_after_a_slow_approach_gives_a_mean_that_covers_the_asymptote():
    """KE = 10 - 3 exp(-t / 100) + AR(1): where the test says steady, the mean over the steady
    part covers the asymptote 10 within 2 sigma at about the nominal rate (the start cuts
    the transient off); where the transient has not died out, it says not steady."""
    rng = np.random.default_rng(4)
    t = np.arange(0.0, 800.0, 0.1)
    hits, steady = 0, 0
    for _ in range(150):
        ke = 10.0 - 3.0 * np.exp(-t / 100.0) + 0.3 * ar1(rng, 0.9, t.size)
        res = series.detect_steady(t, {"ke": ke})
        if res.is_steady:
            steady += 1
            m = uncertainty.time_mean(ke[t >= res.t_start])
            hits += abs(m.value - 10.0) < 2.0 * m.err
    assert steady > 100
    assert hits / steady > 0.9
    # 1.5 time constants at a sixth of the noise: from any start up to the middle KE still
    # rises by >= 0.55, about 9 sigma
    short = t <= 150.0
    flagged = sum(not series.detect_steady(
        t[short], {"ke": 10.0 - 3.0 * np.exp(-t[short] / 100.0) + 0.05 * ar1(
            rng, 0.9, int(short.sum()))}).is_steady for _ in range(50))
    assert flagged >= 48


def test_a_near_empty_bulk_strip_is_flagged():
    profile = pd.DataFrame({"phi": [0.8, 0.78, 0.75, 0.02, 0.7]})
    mask = np.array([True, True, True, True, False])
    assert layer.has_sparse_strip(profile, mask)
    assert not layer.has_sparse_strip(profile, np.array([True, True, True, False, True]))
    dilute_top = pd.DataFrame({"phi": [0.8, 0.7, 0.5, 0.3]})
    assert not layer.has_sparse_strip(dilute_top, np.ones(4, dtype=bool))


def test_the_report_windows_series_are_tested_too():
    """A case steady on its dense series whose window mu still drifts is not steady; with too
    few windows the reason says they were not tested."""
    rng = np.random.default_rng(6)
    t = np.arange(0.0, 600.0, 0.1)
    dense = series.detect_steady(t, {"ke": 10.0 + 0.1 * ar1(rng, 0.9, t.size)}, window_tests=1)
    assert dense.is_steady and dense.n_tests == 2
    windows = np.arange(320.0, 601.0, 40.0)
    drifting = 0.5 + 1e-4 * windows + rng.normal(0.0, 0.001, windows.size)
    res = series.check_window_trends(dense, windows, {"mu_bulk": drifting})
    assert not res.is_steady and res.trend_quantity == "mu_bulk"
    assert res.reason.startswith("still drifts: window mu_bulk changes +")
    flat = series.check_window_trends(dense, windows, {"mu_bulk": 0.5 + 0 * drifting
                                                       + rng.normal(0, 0.001, windows.size)})
    assert flat.is_steady and "windows: mu_bulk z = " in flat.reason
    few = series.check_window_trends(dense, windows[-3:], {"mu_bulk": drifting[-3:]})
    assert few.is_steady and "window series not tested (3 windows < 4)" in few.reason
