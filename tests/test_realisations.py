"""dem.seeds in the workflow: one more bed per further seed, every angle on each, the fits on
the ensembles, and nothing of the first bed's results made again."""

from __future__ import annotations

import pandas as pd
import pytest
import yaml
from tiers import slow
from workflow_helpers import copy_workflow, digest, planned_jobs, snakemake


def with_seeds(work, seeds):
    path = work / "config" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config["dem"]["seeds"] = seeds
    path.write_text(yaml.safe_dump(config))
    return config



def test_further_seeds_add_their_beds_and_ensembles_and_keep_the_first_beds_runs(
        tiny_workflow, tmp_path):
    work = copy_workflow(tiny_workflow, tmp_path)
    with_seeds(work, [1, 2])  # seed 1 is dem.seed already: one further bed
    jobs = planned_jobs(work)
    assert jobs.get("dem_settle_realisation") == 1
    assert "dem_settle" not in jobs  # the first bed, and its five chutes, stay
    assert jobs["dem_chute"] == 5 and jobs["analysis_case"] == 5  # the new bed's only
    assert jobs["analysis_ensemble"] == 5 and jobs["analysis_fit"] == 1
    assert jobs["analysis_ensemble_figure"] == 1
    run = snakemake(work, "-n", "-p", "results/analysis/en0.5/tiny/fit.yaml")
    fit_command = next(line for line in run.stdout.splitlines()
                       if "python -m analysis fit" in line)
    assert fit_command.count("/ensemble/theta") == 5
    assert "tiny/seed2/bed" in run.stdout


@slow
@pytest.mark.timeout(900)
def test_a_second_seed_runs_and_its_ensemble_feeds_the_fit(tiny_workflow, tmp_path):
    work = copy_workflow(tiny_workflow, tmp_path)
    first = digest(work / "results" / "dem")
    with_seeds(work, [2])
    run = snakemake(work)
    assert run.returncode == 0, run.stderr[-3000:]
    after = digest(work / "results" / "dem")
    assert {k: v for k, v in after.items() if k in first} == first  # nothing replaced
    root = work / "results" / "analysis" / "en0.5" / "tiny"
    for theta in (20, 23, 26, 29, 32):
        ensemble = pd.read_csv(root / "ensemble" / f"theta{theta}" / "steady.csv")
        one = pd.read_csv(root / f"theta{theta}" / "steady.csv")
        two = pd.read_csv(root / "seed2" / f"theta{theta}" / "steady.csv")
        assert ensemble["n_realisations"].iloc[0] == 2
        if one["bulk_defined"].iloc[0] == two["bulk_defined"].iloc[0] == 1:
            mean = 0.5 * (one["I_bulk"].iloc[0] + two["I_bulk"].iloc[0])
            assert ensemble["I_bulk"].iloc[0] == pytest.approx(mean)
    assert (work / "results" / "figures" / "ensemble_en0.5_tiny.png").stat().st_size > 0
    assert snakemake(work, "-n").stdout.count("Nothing to be done") == 1
