"""The real Snakemake workflow, end to end, on a tiny bed (real LAMMPS, real continuum)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from analysis.fits import check_admissible

REPO = Path(__file__).resolve().parents[1]

TINY = {
    "dem": {
        "size": "tiny",
        "seed": 1,
        "t_final": 12,
        "report_times": [12],
        "stress": True,
        "chunks": False,
        "cases": [{"e_n": 0.5, "angles": [20, 23, 26, 29, 32]}],
    },
    "compare": {"scene": "mk_n1", "parameters": "dem"},
    "continuum": {
        "parameters": "paper",
        "runs": [{"scene": "mk_n1", "e_n": 0.5, "angles": [28, 36]}],
    },
}


def _workdir(tmp_path: Path, config: dict) -> Path:
    work = tmp_path / "work"
    work.mkdir()
    shutil.copy(REPO / "Snakefile", work / "Snakefile")
    shutil.copytree(REPO / "workflow", work / "workflow")
    shutil.copytree(REPO / "config", work / "config")
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    return work


def _snakemake(work: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return subprocess.run(
        [str(Path(sys.executable).parent / "snakemake"), "--cores", "2", *args],
        cwd=work, env=env, capture_output=True, text=True, timeout=900,
    )


@pytest.mark.timeout(900)
def test_tiny_workflow_end_to_end_then_noop(tmp_path):
    work = _workdir(tmp_path, TINY)
    run = _snakemake(work)
    assert run.returncode == 0, run.stderr[-4000:]
    results = work / "results"
    for theta in (20, 23, 26, 29, 32):
        case = results / "analysis" / "en0.5" / "tiny" / f"theta{theta}"
        for name in ("profiles", "timeseries", "spectrum", "steady"):
            frame = pd.read_csv(case / f"{name}.csv")
            assert len(frame) > 0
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
    # The settle step runs once for all five angles.
    assert run.stderr.count("rule dem_settle:") == 1
    assert run.stderr.count("rule dem_chute:") == 5

    again = _snakemake(work, "-n")
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("dem", "cases", 0, "e_n"), 1.5, "e_n"),
        (("continuum", "runs", 0, "angles", 0), 95, "angles"),
        (("dem", "report_times", 0), 40, "report_times"),
        (("continuum", "runs", 0, "scene"), "nonsense", "unknown scene 'nonsense'"),
    ],
)
def test_bad_config_fails_before_any_job(tmp_path, path, value, message):
    config = json.loads(json.dumps(TINY))
    node = config
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    work = _workdir(tmp_path, config)
    run = _snakemake(work)
    assert run.returncode != 0
    assert message in run.stderr
    assert not (work / "results").exists()
