"""The real Snakemake workflow, end to end, on a tiny bed (real LAMMPS, real continuum)."""

from __future__ import annotations

import copy
import json

import pandas as pd
import pytest
import yaml
from tiers import slow
from workflow_helpers import TINY, copy_workflow, make_workdir, planned_jobs, snakemake

from analysis.case import LAYER_BLANKS, STEADY_BLANKS
from analysis.fits import check_admissible


@pytest.mark.timeout(900)
def test_tiny_workflow_end_to_end_then_noop(tiny_workflow, tmp_path):
    # the shared run has its own copy of the packages: the no-op check below must not see
    # edits made meanwhile
    results = tiny_workflow.work / "results"
    for theta in (20, 23, 26, 29, 32):
        case = results / "analysis" / "en0.5" / "tiny" / f"theta{theta}"
        for name in ("profiles", "timeseries", "spectrum", "steady", "layer"):
            frame = pd.read_csv(case / f"{name}.csv")
            assert len(frame) > 0
            # empty cells (NaN when read) only where the row's flag says undefined
            blanks = {"steady": STEADY_BLANKS, "layer": LAYER_BLANKS}.get(name, {})
            for flag, columns in blanks.items():
                frame.loc[frame[flag] == 0, [c for c in columns if c in frame]] = 0.0
            assert frame.select_dtypes("number").notna().all().all(), name
        assert (results / "dem" / "en0.5" / "tiny" / f"theta{theta}" / "series.dat").is_file()
    fit = yaml.safe_load((results / "analysis" / "en0.5" / "tiny" / "fit.yaml").read_text())
    # Twelve time units on a tiny bed barely start the flow: every law is either fitted
    # (and admissible for the continuum) or left out with its reason, never written broken.
    assert fit["rheology"], fit["fit_info"]
    for law in ("linear", "jfp", "mk", "dilatancy", "normal_stress_difference"):
        if law in fit["rheology"]:
            check_admissible(law, fit["rheology"][law]["0.5"])
        else:
            assert fit["fit_info"][law]["skipped"]
    for theta in (28, 36):
        summary = json.loads(
            (results / "continuum" / "mk_n1" / "en0.5" / f"theta{theta}" / "summary.json")
            .read_text())
        assert summary["angle"] == theta
    figures = results / "figures"
    for name in ("continuum_mk_n1_en0.5", "rheology_en0.5_tiny", "compare_mk_n1_en0.5_tiny",
                 *(f"dem_en0.5_tiny_theta{theta}" for theta in (20, 23, 26, 29, 32))):
        assert (figures / f"{name}.png").stat().st_size > 10_000, name
    # The comparison's continuum run carries the DEM case's angle and mass.
    scene = yaml.safe_load(
        (results / "compare" / "mk_n1" / "en0.5" / "tiny" / "theta26" / "scene.yaml").read_text())
    assert scene["angle"] == 26
    assert 5 < scene["bed"]["h_min"] < 15
    # Each paper figure is drawn by its own figure function (a rule made in a loop once ran
    # the last figure's command for all of them): its log names it, and no two are alike.
    paper = sorted((results / "paper").glob("fig*.png"))
    assert len(paper) == 21
    for png in paper:
        log = (results / "logs" / "paper" / f"{png.stem}.log").read_text()
        assert f"[reproduce] {png.stem}: wrote results/paper/{png.name}" in log, png.stem
    assert len({png.read_bytes() for png in paper}) == len(paper)
    # The settle step runs once for all five angles.
    assert tiny_workflow.log.count("dem_settle -> ") == 1
    assert tiny_workflow.log.count("dem_chute -> ") == 5
    # A quiet console: a job's banner names its outputs and log, not the code files it reads,
    # and the run ends saying where its results and its report are.
    log = tiny_workflow.log
    assert "    input: " not in log and "Shell command:" not in log
    jobs = log.count("Finished jobid")
    banners = [line for line in log.splitlines() if not line.startswith("Reason: ")]
    assert jobs > 50 and sum(map(len, banners)) < 500 * jobs
    assert max(map(len, banners)) < 600
    assert "Results: results/ (the paper's figures and comparison.csv in results/paper/)" in log
    assert "Report: snakemake --report results/report.html\n" in log

    again = snakemake(copy_workflow(tiny_workflow, tmp_path), "-n")
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr


def _auto_tiny(t_final: float) -> dict:
    """The tiny config with ``dem.t_final: auto``, one case, every plan at ``t_final`` (the
    twin predicts far longer on any bed: min = cap)."""
    config = copy.deepcopy(TINY)
    config["dem"].update({"t_final": "auto", "report_times": "auto", "t_final_factor": 2.0,
                          "t_final_min": t_final, "t_final_cap": t_final,
                          "report_fractions": [0.5, 1.0]})
    config["dem"]["cases"] = [{"e_n": 0.5, "angles": [26]}]
    return config


@slow
@pytest.mark.timeout(900)
def test_t_final_auto_runs_the_plan_then_noop_and_reruns_only_a_new_plan(tmp_path,
                                                                        compiled_kernels):
    work = make_workdir(tmp_path, _auto_tiny(12), packages=True)
    steady = "results/analysis/en0.5/tiny/theta26/steady.csv"
    run = snakemake(work, steady)
    assert run.returncode == 0, run.stderr[-4000:]
    case = work / "results" / "dem" / "en0.5" / "tiny" / "theta26"
    ran = json.loads((case / "run.json").read_text())
    assert ran["t_final"] == 12.0 and ran["report_times"] == [6.0, 12.0]
    # The chute's t_final comes from a checkpoint: the second invocation must still find
    # the case and everything after it up to date.
    assert planned_jobs(work, steady) == {}
    # A plan that says something new reruns the case, with the new plan's times.
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(_auto_tiny(14)))
    again = snakemake(work, steady)
    assert again.returncode == 0, again.stderr[-4000:]
    assert again.stderr.count("dem_chute -> ") == 1
    ran = json.loads((case / "run.json").read_text())
    assert ran["t_final"] == 14.0 and ran["report_times"] == [7.0, 14.0]
    assert planned_jobs(work, steady) == {}
