"""Runs of different config files and engines land in folders of their own
(workflow/lib/results_root.py) and never replace each other's results."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
import yaml
from tiers import slow
from workflow_helpers import REPO, TINY, copy_workflow, digest, make_workdir, snakemake

sys.path.insert(0, str(REPO / "workflow" / "lib"))

from results_root import config_name, results_root  # noqa: E402


@pytest.mark.parametrize(("files", "engine", "root"), [
    ([], "lammps", "results"),
    (["config/config.yaml"], "lammps", "results"),
    (["config/paper.yaml"], "lammps", "results-paper"),
    (["config/steady.yaml", "/elsewhere/my study.yaml"], "lammps", "results-steady-my_study"),
    ([], "liggghts", "results-liggghts"),
    (["config/paper.yaml"], "liggghts", "results-paper-liggghts"),
    (["/tmp/liggghts.yaml"], "liggghts", "results-liggghts"),  # said once
    (["/elsewhere/config.yaml"], "lammps", "results-config"),  # not the workflow's own
])
def test_each_config_file_and_engine_has_its_own_results_folder(tmp_path, files, engine, root):
    assert results_root(files, engine, tmp_path) == root


def test_the_workflows_own_config_file_is_known_by_its_path_not_its_name(tmp_path):
    assert config_name(tmp_path / "config" / "config.yaml", tmp_path) is None
    assert config_name("./config/../config/config.yaml", tmp_path) is None
    assert config_name(tmp_path / "other" / "config.yaml", tmp_path) == "config"


def planned_outputs(work: Path, *args: str) -> list[str]:
    """Every output and log path a forced dry run plans."""
    run = snakemake(work, "-n", "--forceall", *args)
    assert run.returncode == 0, run.stderr[-3000:]
    paths = []
    for line in (run.stdout + run.stderr).splitlines():
        match = re.match(r"Job \d+: \w+ -> (.*)$", line)  # common.smk's short_banners()
        if match:
            outputs, _, notes = match.group(1).partition(" (")
            paths += outputs.split()
            paths += [n.removeprefix("log ") for n in notes.rstrip(")").split("; ")
                      if n.startswith("log ")]
    assert paths
    return paths


def config_files(tmp_path):
    mine = tmp_path / "mine.yaml"
    mine.write_text(yaml.safe_dump({"dem": {"t_final": 14, "report_times": [14]}}))
    engine = tmp_path / "second_engine.yaml"
    engine.write_text(yaml.safe_dump({"dem": {"engine": "liggghts"}}))
    return mine, engine


def test_a_users_config_and_another_engine_plan_every_output_under_their_own_folder(tmp_path):
    work = make_workdir(tmp_path, TINY)
    mine, engine = config_files(tmp_path)
    planned = planned_outputs(work, "--configfile", str(mine), str(engine))
    outside = [p for p in planned if not p.startswith("results-mine-second_engine-liggghts/")]
    assert not outside, outside[:5]


@slow
@pytest.mark.parametrize(("files", "root"), [
    ((), "results/"), (("mine",), "results-mine/"),
    (("engine",), "results-second_engine-liggghts/")])
def test_each_config_alone_plans_under_its_own_folder(tmp_path, files, root):
    work = make_workdir(tmp_path, TINY)
    paths = dict(zip(("mine", "engine"), config_files(tmp_path), strict=True))
    args = ("--configfile", *(str(paths[f]) for f in files)) if files else ()
    outside = [p for p in planned_outputs(work, *args) if not p.startswith(root)]
    assert not outside, outside[:5]


def test_a_second_config_runs_beside_the_default_and_replaces_nothing(tiny_workflow, tmp_path):
    work = copy_workflow(tiny_workflow, tmp_path)
    before = digest(work / "results")
    mine = tmp_path / "mine.yaml"
    mine.write_text(yaml.safe_dump({"continuum": {
        "parameters": "paper", "runs": [{"scene": "mk_n1", "e_n": 0.5, "angles": [28]}]}}))
    target = "results-mine/report/config.html"  # the config it ran under, in its own folder
    run = snakemake(work, target, "--configfile", str(mine))  # it takes every word after it
    assert run.returncode == 0, run.stderr[-3000:]
    assert str(mine) in (work / target).read_text()
    assert digest(work / "results") == before
    run = snakemake(work, "-n")
    assert "Nothing to be done" in run.stdout + run.stderr
