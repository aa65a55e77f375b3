"""The accuracy-cost study: its functions on tiny grids, and the opt-in target through real
Snakemake (tiny settings), the choose helper on what it wrote."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import yaml
from tiers import slow
from workflow_helpers import TINY, make_workdir, planned_jobs, snakemake

from continuum.accuracy import (
    STUDY_SCENES,
    matched_speedups,
    measure,
    pareto_front,
    read_settings,
    reference_run,
    relative_error,
    run_bdf,
    run_fixed_be,
    run_ivp,
    speedup_table,
    study_scene,
    wall_at_error,
)
from continuum.choose import cheapest, choose_cli


def test_pareto_front_marks_exactly_the_undominated_points():
    cost = [1.0, 2.0, 3.0, 2.5, 4.0, math.nan]
    error = [1e-2, 1e-3, 1e-4, 2e-3, 1e-4, 1e-9]
    assert pareto_front(cost, error) == [True, True, True, False, False, False]


def test_error_falls_as_the_grid_approaches_the_reference():
    ref, ref_i, _, _ = reference_run("gentle", elements=32, rtol=1e-7)
    errors = []
    for n in (4, 16):
        curve, i_bulk, wall, steps = run_bdf(study_scene("gentle", n, 1e-6))
        assert wall > 0 and steps > 0
        errors.append(relative_error(curve, ref))
    assert errors[1] < errors[0] / 4  # second order in space: (16/4)^2 = 16 ideally
    # the solve_ivp baseline and the fixed-step backward Euler solve the same problem
    curve, i_bulk, _, _ = run_ivp(study_scene("gentle", 16, 1e-6))
    assert relative_error(curve, ref) < 10 * errors[1] + 1e-3
    assert abs(i_bulk - ref_i) / ref_i < 0.05
    curve, i_bulk, _, steps = run_fixed_be(study_scene("gentle", 8))
    assert steps > 1000 and relative_error(curve, ref) < 0.1


def test_measure_rows_flags_and_methods():
    rows = measure("gentle", [4, 8], [1e-2, 1e-4], ["bdf3", "bdf5", "ivp"], repeats=1,
                   ref_elements=16, ref_rtol=1e-6, progress=False)
    assert len(rows) == 3 * 2 * 2
    assert {r["method"] for r in rows} == {"bdf3", "bdf5", "ivp"}
    assert all(math.isfinite(r["error_v_avg"]) and r["wall_s"] > 0 for r in rows)
    assert not any(r["default"] for r in rows)  # the default grid (50) is not measured
    front = [r for r in rows if r["pareto"]]
    assert front
    for r in front:  # nothing on the front is dominated by another row
        assert not any(o["wall_s"] < r["wall_s"] and o["error_v_avg"] < r["error_v_avg"]
                       for o in rows)
    with pytest.raises(ValueError, match="allowed"):
        measure("gentle", [4], [1e-3], ["rk4"], progress=False)
    assert set(STUDY_SCENES) == {"gentle", "steep", "high_i"}


def test_choose_picks_the_cheapest_row_that_reaches_the_target():
    rows = [{"scene": "s", "method": "a", "wall_s": 1.0, "error_v_avg": 1e-2},
            {"scene": "s", "method": "b", "wall_s": 2.0, "error_v_avg": 1e-4},
            {"scene": "s", "method": "c", "wall_s": 3.0, "error_v_avg": 1e-5}]
    best, _ = cheapest(rows, 1e-3, "v_avg", math.inf, "wall_s")
    assert best["method"] == "b"
    best, closest = cheapest(rows, 1e-6, "v_avg", 2.5, "wall_s")
    assert best is None and closest["method"] == "b"


def test_settings_are_checked(tmp_path):
    bad = tmp_path / "a.yaml"
    bad.write_text(yaml.safe_dump({"continuum": {"grids": [0]}}))
    with pytest.raises(ValueError, match="grids"):
        read_settings(bad)
    bad.write_text(yaml.safe_dump({"continuum": {"methods": ["rk4"]}}))
    with pytest.raises(ValueError, match="rk4"):
        read_settings(bad)
    bad.write_text(yaml.safe_dump({"continuum": {"gridz": [4]}}))
    with pytest.raises(ValueError, match="gridz"):
        read_settings(bad)
    bad.write_text(yaml.safe_dump({"continuum": {"method_tols": {"rk4": [1e-3]}}}))
    with pytest.raises(ValueError, match="method_tols.rk4"):
        read_settings(bad)
    bad.write_text(yaml.safe_dump({"continuum": {"method_tols": {"ivp": [2.0]}}}))
    with pytest.raises(ValueError, match="method_tols.ivp"):
        read_settings(bad)
    good = tmp_path / "b.yaml"
    good.write_text(yaml.safe_dump({"continuum": {"method_tols": {"bdf5": [1e-7]}}}))
    assert read_settings(good)["method_tols"] == {"bdf5": [1e-7]}


def test_equal_error_wall_time_is_read_off_the_front():
    points = [(1.0, 1e-3), (2.0, 1e-4), (4.0, 1e-5), (3.0, 2e-3)]  # (3.0, 2e-3) is dominated
    assert wall_at_error(points, 1e-4) == 2.0
    assert wall_at_error(points, 1e-2) == 1.0  # the cheapest run is already as accurate
    assert wall_at_error(points, 1e-6) is None  # no run is
    # halfway in log error between 1e-4 and 1e-5 is halfway in log wall between 2 and 4
    assert wall_at_error(points, 10 ** -4.5) == pytest.approx(2 ** 1.5, rel=1e-12)
    rows = [{"scene": "s", "method": "bdf5", "elements": 8, "rtol": t, "wall_s": w,
             "error_v_avg": e} for t, (w, e) in zip((1e-3, 1e-4, 1e-5), points[:3], strict=True)]
    rows += [{"scene": "s", "method": "ivp", "elements": 8, "rtol": 1e-4, "wall_s": 10.0,
              "error_v_avg": 1e-4},
             {"scene": "s", "method": "ivp", "elements": 16, "rtol": 1e-4, "wall_s": 10.0,
              "error_v_avg": 1e-4}]
    matched = matched_speedups(rows, "bdf5")
    assert [m["ratio"] for m in matched] == [5.0, None]  # no bdf5 run on 16 elements


@slow
@pytest.mark.timeout(600)
def test_accuracy_target_through_snakemake_is_opt_in(tmp_path):
    work = make_workdir(tmp_path, TINY)
    (work / "config" / "accuracy.yaml").write_text(yaml.safe_dump({"continuum": {
        "scenes": ["gentle"], "grids": [4, 8], "tols": [1e-3], "methods": ["bdf3", "ivp"],
        "be_grids": [4], "repeats": 1, "reference": {"elements": 16, "rtol": 1e-6},
        "budget_s": 30},
        "dem": {"t_final": 4, "base": {"n_snap": 20}, "dt": [2e-4], "seeds": [2]}}))
    assert not any(rule.startswith("accuracy") for rule in planned_jobs(work))
    run = snakemake(work, "accuracy")
    assert run.returncode == 0, run.stderr[-4000:]
    table = pd.read_csv(work / "results" / "accuracy" / "continuum_gentle.csv")
    assert len(table) == 4 and table.notna().all().all()
    assert (work / "results" / "accuracy" / "continuum.png").stat().st_size > 10_000
    dem = pd.read_csv(work / "results" / "accuracy" / "dem.csv")
    assert set(dem["family"]) == {"dt", "seed"} and (dem["core_s"] > 0).all()
    assert dem["I_bulk"].notna().all() and dem["noise_I_bulk"].notna().all()
    assert (work / "results" / "accuracy" / "dem.png").stat().st_size > 10_000
    assert planned_jobs(work, "accuracy") == {}
    text = choose_cli([work / "results" / "accuracy" / "continuum_gentle.csv"], 1.0)
    assert "continuum_gentle.csv [gentle]" in text and "->" in text
    cli = subprocess.run([sys.executable, "-m", "continuum.accuracy", "choose",
                          str(work / "results" / "accuracy" / "continuum_gentle.csv"),
                          "--target", "1e-12"], capture_output=True, text=True)
    assert cli.returncode == 0 and "no measured setting reaches" in cli.stdout


def test_dem_study_plan_errors_and_settings(tmp_path):
    from analysis.dem_accuracy import contact_dt, errors, plan
    from analysis.dem_accuracy import read_settings as dem_settings

    path = tmp_path / "acc.yaml"
    path.write_text(yaml.safe_dump({"dem": {"t_final": 20, "dt": [5e-5], "k_n": [2e6],
                                            "beds": [{"L": 20, "n_flow": 200}],
                                            "n_snap": [30], "seeds": [2, 3]}}))
    settings = dem_settings(path)
    runs = plan(settings)
    assert [r.family for r in runs] == ["base", "dt", "k_n", "bed", "window", "seed", "seed"]
    assert contact_dt(2e6) == 2.5e-5 and contact_dt(2e5) == 1e-4 and contact_dt(2e4) == 2.5e-4
    # errors against each family's finest run; the seed spread is the noise floor
    base = {"family": "base", "setting": "base", "dt": 1e-4, "k_n": 2e5, "L": 10,
            "n_flow": 100, "n_snap": 60, "seed": 1, "core_s": 1.0, "I_bulk": 0.40,
            "phi_bulk": 0.8, "v_avg": 10.0, "frequency": 0.5}
    fine = dict(base, family="dt", setting="dt = 5e-05", dt=5e-5, core_s=2.0, I_bulk=0.44)
    s2 = dict(base, family="seed", setting="seed 2", seed=2, I_bulk=0.42, v_avg=11.0)
    rows = errors([base, fine, s2], "dem")
    dt_rows = {r["setting"]: r for r in rows if r["family"] == "dt"}
    assert dt_rows["base (dt)"]["error_I_bulk"] == pytest.approx(0.04 / 0.44)
    assert dt_rows["dt = 5e-05"]["finest"] == 1 and dt_rows["dt = 5e-05"]["error_I_bulk"] == 0
    noise = rows[0]["noise_I_bulk"]
    assert noise == pytest.approx(np.std([0.40, 0.42], ddof=1) / 0.41)
    path.write_text(yaml.safe_dump({"dem": {"n_snap": [500], "t_final": 10}}))
    with pytest.raises(ValueError, match="n_snap"):
        dem_settings(path)


def test_speedup_table_says_none_where_ours_never_reaches_the_ivp_error():
    def row(method, n, rtol, wall, err):
        return {"scene": "gentle", "method": method, "elements": n, "rtol": rtol,
                "wall_s": wall, "error_v_avg": err}

    rows = [row("bdf5", 50, 1e-4, 0.01, 1e-5), row("bdf5", 50, 1e-6, 0.02, 1e-7),
            row("ivp", 50, 1e-5, 0.2, 1e-6),
            row("bdf5", 400, 1e-4, 0.05, 1e-5), row("ivp", 400, 1e-6, 0.3, 1e-7)]
    last = speedup_table(rows).splitlines()[-1]
    assert "gentle N=50: 1" in last  # 0.2 s against ~0.015 s (log-log on our front)
    assert "gentle N=400: none" in last and "0.0x" not in last
