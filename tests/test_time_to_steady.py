"""Time to steady state from the continuum twin and the DEM run plan of ``dem.t_final: auto``.

The prediction is checked on the linear law (its exact steady state, approached about
exponentially) against the run's own dense series from ``python -m continuum run``; the plan
against the chute runner's own window checks; the workflow config check names bad keys.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from continuum.references import exact_steady
from continuum.scene import load_scene
from continuum.time_to_steady import PlanError, plan_run, predict_time_to_steady, time_within
from lammps_inputs.params import check_report_times, is_multiple

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow" / "lib"))

import config_checks  # noqa: E402
import t_final_auto  # noqa: E402

LINEAR = REPO / "config" / "scenes" / "linear.yaml"
KNOBS = {"n_snap": "60", "snap_dt": "0.1", "series_dt": "0.1", "dt": "1e-4"}


def test_time_within_is_the_last_entry_into_the_band():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    v = np.array([0.0, 0.5, 1.0, 0.9, 0.99, 1.0])  # in, out again at t = 3, back in by t = 4
    assert time_within(t, v, 1.0, 0.02) == pytest.approx(3.0 + (0.1 - 0.02) / (0.1 - 0.01))
    assert time_within(t, v, 1.0, 0.6) == pytest.approx(0.8)  # 0.4 of the band by t = 0.8
    assert time_within(t, np.ones(6), 1.0, 0.02) == 0.0
    assert time_within(t, v[::-1], 1.0, 0.02) is None  # ends outside the band


def test_linear_law_prediction_is_where_its_own_series_enters_the_two_percent_band(tmp_path):
    settings = ["angle=24", "bed.h_min=10"]
    scene = load_scene(LINEAR, settings)
    prediction = predict_time_to_steady(scene, 0.02)
    state, _ = exact_steady(scene)
    assert prediction.v_steady == pytest.approx(state.v_avg)
    t_pred = prediction.t_steady
    assert t_pred is not None and t_pred > 0
    # the run's own series, densely reported through the CLI, around the predicted time
    times = sorted({*np.round(np.linspace(0.2, 3 * t_pred, 300), 3)})
    out = tmp_path / "run"
    run = subprocess.run(
        [sys.executable, "-m", "continuum", "run", str(LINEAR), "--out", str(out),
         *(x for s in settings for x in ("--set", s)),
         "--set", f"numerics.t_final={times[-1]}", "--set", "numerics.stop_at_steady=false",
         "--set", f"numerics.report_times={json.dumps([float(t) for t in times])}",
         "--set", "outputs.profiles=false", "--set", "outputs.progress=false"],
        capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
    series = pd.read_csv(out / "timeseries.csv")
    off = np.abs(series["v_avg"] / state.v_avg - 1.0)
    before, after = series["t"] < 0.98 * t_pred, series["t"] > 1.02 * t_pred
    assert (off[after] <= 0.02).all()
    assert off[before].iloc[-1] > 0.02  # just before: still outside the band
    # an exponential-ish approach from rest: monotone increase to the steady value
    assert np.all(np.diff(series["v_avg"]) >= -1e-9 * state.v_avg)


def test_steep_angle_without_steady_state_predicts_none_and_the_plan_takes_the_cap():
    scene = load_scene(REPO / "config" / "scenes" / "jfp.yaml", ["angle=40"])  # tan > mu_m
    prediction = predict_time_to_steady(scene)
    assert prediction.t_steady is None and "no steady state" in prediction.reason
    plan = plan_run(prediction.t_steady, 2.0, 100.0, 900.0, [0.5, 1.0], 60, 0.1, 0.1)
    assert plan.t_final == 900.0 and plan.report_times == (450.0, 900.0)


@pytest.mark.parametrize("t_steady", [0.0, 3.33, 123.456, 777.77, 1e5])
def test_plan_obeys_bounds_grid_and_the_runners_window_checks(t_steady):
    fractions = [0.2, 0.4, 0.6, 0.8, 1.0]
    plan = plan_run(t_steady, 1.7, 50.0, 2000.0, fractions, 60, 0.1, 0.1)
    assert 50.0 <= plan.t_final <= 2000.0
    assert plan.t_final >= min(1.7 * t_steady, 2000.0) - 1e-9
    assert is_multiple(plan.t_final, 0.1)
    assert plan.report_times[-1] == plan.t_final
    assert check_report_times(plan.report_times, plan.t_final, 60, 0.1, 1e-4) \
        == list(plan.report_times)


def test_a_prediction_moved_by_a_fraction_of_a_per_cent_keeps_its_plan():
    """Two solver versions predicted 259.67 and 259.10 (and 3064.3 and 3055.8) for the same
    case: both plans run to the same two-significant-figure t_final, so the DEM case stays."""
    fractions = [0.5, 1.0]
    for old, new, t_final in ((259.67, 259.10, 390.0), (3064.3, 3055.8, 4600.0)):
        plans = [plan_run(t, 1.5, 200.0, 5000.0, fractions, 60, 0.1, 0.1) for t in (old, new)]
        assert plans[0].t_final == plans[1].t_final == t_final
        assert plans[0].report_times == plans[1].report_times


def test_plan_refuses_windows_that_overlap():
    with pytest.raises(PlanError, match="report fraction 0.51"):
        plan_run(1.0, 1.0, 20.0, 100.0, [0.5, 0.51], 60, 0.1, 0.1)
    with pytest.raises(PlanError, match="cap"):
        plan_run(1.0, 1.0, 200.0, 100.0, [1.0], 60, 0.1, 0.1)


def _auto(**dem):
    base = {"t_final": "auto", "report_times": "auto", "t_final_factor": 2.0,
            "t_final_min": 100.0, "t_final_cap": 1000.0, "report_fractions": [0.25, 0.5, 1.0]}
    return {**base, **dem}


def test_config_check_accepts_auto_and_fixed():
    config_checks.check_dem_times(_auto(), KNOBS)
    config_checks.check_dem_times({"t_final": 300, "report_times": [100, 200, 300]}, KNOBS)


@pytest.mark.parametrize(("dem", "key"), [
    (_auto(t_final_factor=0), "dem.t_final_factor"),
    (_auto(t_final_cap=1000.05), "dem.t_final_cap"),
    (_auto(t_final_min=2000.0), "dem.t_final_min"),
    (_auto(report_fractions=[0.01, 1.0]), "dem.report_fractions"),
    (_auto(report_fractions=[0.5, 0.2]), "dem.report_fractions"),
    (_auto(report_times=[100, 200]), "dem.report_times"),
    ({k: v for k, v in _auto().items() if k != "t_final_cap"}, "dem.t_final_cap"),
    ({"t_final": "soon", "report_times": [100]}, "dem.t_final"),
    ({"t_final": 300, "report_times": "auto"}, "dem.report_times"),
])
def test_config_check_refuses_bad_values_naming_the_key(dem, key):
    with pytest.raises(config_checks.ConfigError, match=f"^config key {key}"):
        config_checks.check_dem_times(dem, KNOBS)


def test_cli_writes_plan_and_runner_args_and_refuses_bad_bed(tmp_path):
    bed = tmp_path / "bed"
    bed.mkdir()
    (bed / "run.json").write_text(json.dumps({"settled": {"h_max": 8.0}}))
    base = [sys.executable, "-m", "continuum", "predict-steady", str(LINEAR), "--set",
            "angle=22", "--factor", "2", "--t-min", "60", "--cap", "500", "--fractions",
            "0.5,1", "--out", str(tmp_path / "plan.json")]
    run = subprocess.run([*base, "--bed", str(bed), "--args-out", str(tmp_path / "args")],
                         capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
    plan = json.loads((tmp_path / "plan.json").read_text())
    assert plan["h_min"] == 8.0
    assert (tmp_path / "args").read_text().split() == [
        "--t-final", f"{plan['t_final']:g}", "--report-times",
        ",".join(f"{t:g}" for t in plan["report_times"])]
    (bed / "run.json").write_text("{}")
    bad = subprocess.run([*base, "--bed", str(bed)], capture_output=True, text=True, cwd=REPO)
    assert bad.returncode == 2 and "settled.h_max" in bad.stderr


def test_planned_runs_are_the_plans_of_the_cli_and_fixed_runs_their_t_final(tmp_path):
    dem = {**_auto(t_final_cap=400.0), "cases": [{"e_n": 0.5, "angles": [22, 40]}]}
    runs = t_final_auto.planned_runs(dem, 8.0, KNOBS, str(LINEAR))
    bed = tmp_path / "bed"
    bed.mkdir()
    (bed / "run.json").write_text(json.dumps({"settled": {"h_max": 8.0}}))
    out = tmp_path / "plan.json"
    run = subprocess.run(
        [sys.executable, "-m", "continuum", "predict-steady", str(LINEAR), "--set", "angle=22",
         "--set", "e_n=0.5", "--set", "parameters=paper", "--set", "effects.slip=none",
         "--bed", str(bed), "--factor", "2", "--t-min", "100", "--cap", "400",
         "--fractions", "0.25,0.5,1", "--out", str(out)], capture_output=True, text=True,
        cwd=REPO)
    assert run.returncode == 0, run.stderr
    assert runs[(0.5, 22.0)] == json.loads(out.read_text())["t_final"]
    assert 100.0 <= runs[(0.5, 22.0)] < runs[(0.5, 40.0)] <= 400.0  # steeper: longer
    fixed = {"t_final": 300, "cases": dem["cases"]}
    assert t_final_auto.planned_runs(fixed, 8.0, KNOBS) == {(0.5, 22.0): 300.0,
                                                            (0.5, 40.0): 300.0}


def test_a_case_entry_may_set_its_own_cap_and_only_its_cases_take_it(tmp_path):
    dem = {**_auto(t_final_cap=400.0, t_final_factor=1000.0), "cases": [  # all at their caps
        {"e_n": 0.5, "angles": [22, 40]}, {"e_n": 0.5, "angles": [44], "t_final_cap": 900.0}]}
    config_checks.check_dem_times(dem, KNOBS)
    assert t_final_auto.case_cap(dem, "0.5", "44") == 900.0
    assert t_final_auto.case_cap(dem, "0.5", "40") == 400.0
    assert t_final_auto.case_cap(dem, "0.1", "44") == 400.0  # another e_n: the global cap
    assert t_final_auto.largest_cap(dem) == 900.0
    runs = t_final_auto.planned_runs(dem, 8.0, KNOBS, str(LINEAR))
    assert runs == {(0.5, 22.0): 400.0, (0.5, 40.0): 400.0, (0.5, 44.0): 900.0}

    class Case:
        en, theta = "0.5", "44"

    assert "--cap 900.0" in t_final_auto.predict_settings(dem, KNOBS, Case)
    assert "--cap 400.0" in t_final_auto.predict_settings(dem, KNOBS)


@pytest.mark.parametrize(("cases", "message"), [
    ([{"e_n": 0.5, "angles": [30], "t_final_cap": 50.0}], r"cases\[0\].t_final_cap = 50: below"),
    ([{"e_n": 0.5, "angles": [30], "t_final_cap": 500.05}], "multiple of the series"),
    ([{"e_n": 0.5, "angles": [30], "t_final_cap": True}], "must be a number > 0"),
    ([{"e_n": 0.5, "angles": [30, 32]}, {"e_n": 0.5, "angles": [32], "t_final_cap": 900.0}],
     r"cases\[1\]: e_n 0.5 at 32 deg is also in dem.cases\[0\], with another t_final_cap"),
])
def test_config_check_refuses_bad_case_caps(cases, message):
    with pytest.raises(config_checks.ConfigError, match=message):
        config_checks.check_dem_times({**_auto(), "cases": cases}, KNOBS)


def test_a_case_cap_needs_t_final_auto():
    fixed = {"t_final": 300, "report_times": [100, 200, 300],
             "cases": [{"e_n": 0.5, "angles": [30], "t_final_cap": 900.0}]}
    with pytest.raises(config_checks.ConfigError, match=r"cases\[0\].t_final_cap: only with"):
        config_checks.check_dem_times(fixed, KNOBS)
