"""The cost model (workflow/lib/cost.py), the rules' SLURM requests and the grid estimate."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from tiers import slow
from workflow_helpers import script_module

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow" / "lib"))

import cost  # noqa: E402  (workflow/lib/cost.py)

PAPER = REPO / "config" / "paper.yaml"


def _grid_cost():
    return script_module("grid_cost")


def test_bed_atoms_and_steps_come_from_the_decks():
    # paper bed: 2000 flowing disks and floor(40 / 2) = 20 base disks; tiny: 100 + 5
    assert cost.atoms("paper") == 2020
    assert cost.atoms("small") == 510
    assert cost.atoms("tiny") == 105
    assert cost.steps(2000, "chute.in") == 20_000_000  # dt = 1e-4
    assert cost.steps(12, "chute.in") == 120_000
    with pytest.raises(ValueError, match="size"):
        cost.atoms("huge")


def test_chute_estimate_and_request_of_a_paper_case():
    case = cost.chute("paper", 2000)
    assert case.seconds == pytest.approx(2020 * 2e7 / cost.RATE)
    assert case.request_seconds == pytest.approx(2020 * 2e7 / cost.REQUEST_RATE)
    assert case.runtime_min == math.ceil(cost.MARGIN * case.request_seconds / 60) == 169
    assert case.mem_request_mb == cost.MIN_MEM_MB
    # five times longer: five times the cost (t = 10000: 3.7 core-hours)
    assert cost.chute("paper", 10000).seconds == pytest.approx(5 * case.seconds)
    assert cost.chute("paper", 10000).seconds / 3600 == pytest.approx(3.74, abs=0.01)


def test_a_steep_case_gets_the_time_it_took_here():
    """38 deg, e_n 0.5, small bed: 1.4 time units per wall second once it flowed at v_com 150
    (1.6 on average before: the request must cover a run at the slower rate throughout)."""
    request_min = cost.chute("small", 16000).runtime_min
    assert request_min > 16000 / 1.4 / 60
    assert request_min > 1.5 * 16000 / 1.4 / 60  # with room for a loaded node


def test_requests_have_floors_and_a_settle_asks_for_the_decks_limit():
    tiny = cost.chute("tiny", 12)
    assert tiny.seconds < 1 and tiny.runtime_min == cost.MIN_RUNTIME_MIN
    bed = cost.settle("paper")
    assert bed.seconds == pytest.approx(2020 * cost.SETTLE_TIME / 1e-4 / cost.RATE)
    # t_settle_max = 2000 in settle.in: SLURM never ends a bed before LAMMPS gives up
    assert bed.request_seconds == pytest.approx(2020 * 2000 / 1e-4 / cost.RATE)
    assert bed.runtime_min >= bed.request_seconds / 60


def test_memory_grows_with_the_dump_windows():
    few, many = cost.analysis("paper", 1), cost.analysis("paper", 600)
    assert many.mem_mb > few.mem_mb
    assert many.mem_request_mb == math.ceil(2 * many.mem_mb) > cost.MIN_MEM_MB
    assert many.seconds > few.seconds


@slow
def test_the_rules_request_what_the_cost_model_says():
    """Snakemake's own dry run of the paper grid shows the model's runtime and mem_mb."""
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--forceall", "--configfile", str(PAPER)],
        cwd=REPO, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-3000:]
    requests: dict[str, set[tuple[int, int]]] = {}
    banner = re.compile(r"Job \d+: (\w+) -> .*; runtime (\d+) min, mem_mb (\d+)\)$")
    for line in (run.stdout + run.stderr).splitlines():
        if job := banner.match(line):  # only the cluster rules ask for a runtime
            requests.setdefault(job.group(1), set()).add((int(job.group(2)), int(job.group(3))))
    chute, settle = cost.chute("paper", 2000), cost.settle("paper")
    analysis = cost.analysis("paper", 6)
    assert requests["dem_chute"] == {(chute.runtime_min, chute.mem_request_mb)}
    assert requests["dem_settle"] == {(settle.runtime_min, settle.mem_request_mb)}
    assert requests["analysis_case"] == {(analysis.runtime_min, analysis.mem_request_mb)}
    assert set(requests) == {"dem_chute", "dem_settle", "analysis_case", "dem_rheometer"}
    section = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["rheometer"]
    assert requests["dem_rheometer"] == {
        (job.runtime_min, job.mem_request_mb) for job in (
            cost.rheometer(section["size"], i, section["pressure"])
            for case in section["cases"] for i in case["inertial_numbers"])}


def test_makespan_schedules_longest_first():
    grid = _grid_cost()
    assert grid.makespan([4, 3, 3, 2], 2) == 6
    assert grid.makespan([5, 1, 1], 8) == 5
    assert grid.makespan([1.0] * 23, 23) == 1.0
    assert grid.makespan([1.0] * 23, 2) == 12.0


def test_grid_estimate_adds_up_the_jobs():
    grid = _grid_cost()
    counts = {"dem_settle": 2, "dem_chute": 23, "analysis_case": 23, "compare_figure": 2,
              "total": 50}
    config = {"dem": {"size": "paper", "t_final": 2000, "report_times": [1, 2, 3, 4, 5, 6]}}
    grouped = grid.estimate(counts, config, cores=23,
                            groups={"dem_chute": "dem_case", "analysis_case": "dem_case"})
    chute, settle = cost.chute("paper", 2000), cost.settle("paper")
    analysis, local = cost.analysis("paper", 6), cost.local()
    core_s = 23 * (chute.seconds + analysis.seconds) + 2 * settle.seconds + 2 * local.seconds
    assert grouped["core_hours"] == pytest.approx(core_s / 3600)
    assert grouped["slurm_jobs"] == 2 + 23 and grouped["local_jobs"] == 2
    assert grouped["wall_hours"] == pytest.approx(
        (settle.seconds + chute.seconds + analysis.seconds + 2 * local.seconds / 23) / 3600)
    assert grouped["requested_core_hours"] == pytest.approx(
        (2 * settle.runtime_min + 23 * (chute.runtime_min + analysis.runtime_min)) / 60)
    assert grid.estimate(counts, config, cores=23, groups={})["slurm_jobs"] == 48
    with pytest.raises(RuntimeError, match="rule new_rule is neither in the localrules"):
        grid.estimate({**counts, "new_rule": 1}, config, cores=2)


def test_localrules_are_every_rule_but_the_dem_and_analysis_jobs():
    grid = _grid_cost()
    local = grid.local_rules()
    assert {"all", "analysis_fit", "continuum_run", "compare_figure"} <= local
    assert not local & set(grid.CLUSTER_RULES)


@slow
def test_grid_cost_command_on_the_paper_grid():
    run = subprocess.run(
        [sys.executable, str(REPO / "workflow" / "scripts" / "grid_cost.py"),
         "--configfile", str(PAPER), "--cores", "23"],
        capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    cases = yaml.safe_load(PAPER.read_text())["dem"]["cases"]
    n_cases = sum(len(case["angles"]) for case in cases)
    assert n_cases == 23
    rheometer = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["rheometer"]
    n_cells = sum(len(case["inertial_numbers"]) for case in rheometer["cases"])
    # one per bed, one per case, one per rheometer cell (the default config's, merged)
    assert f"on SLURM {len(cases) + n_cases + n_cells} jobs" in run.stdout
    chute_hours = 23 * cost.chute("paper", 2000).seconds / 3600
    cell_hours = sum(cost.rheometer(rheometer["size"], i, rheometer["pressure"]).seconds
                     for case in rheometer["cases"] for i in case["inertial_numbers"]) / 3600
    printed = float(re.search(r"estimated: ([\d.]+) core-hours", run.stdout).group(1))
    # the chutes are nearly all of it; the rheometer cells a few core-minutes, the beds, the
    # analyses and the 216 local jobs (3 s each) the rest
    assert chute_hours + cell_hours < printed < chute_hours + cell_hours + 0.3
    bad = subprocess.run(
        [sys.executable, str(REPO / "workflow" / "scripts" / "grid_cost.py"), "--cores", "0"],
        capture_output=True, text=True, timeout=60)
    assert bad.returncode != 0 and "--cores 0" in bad.stderr


@slow
def test_a_case_cap_sets_that_case_s_request_and_the_grid_s_requested_hours():
    grid = _grid_cost()
    dem = {"size": "small", "t_final": "auto", "report_times": "auto", "t_final_cap": 8000,
           "t_final_min": 3000, "t_final_factor": 7.0, "report_fractions": [0.5, 1.0],
           "cases": [{"e_n": 0.5, "angles": [24, 34]},
                     {"e_n": 0.5, "angles": [36], "t_final_cap": 14000}]}

    class Case:
        en, size = "0.5", "small"

        def __init__(self, theta):
            self.theta = theta

    assert cost.chute_for(dem, Case("36")) == cost.chute("small", 14000)
    assert cost.chute_for(dem, Case("34")) == cost.chute("small", 8000)
    assert cost.chute_for(dem) == cost.chute("small", 14000)  # no case: the largest cap
    result = grid.estimate({"dem_chute": 3, "total": 3}, {"dem": dem}, cores=2,
                           groups={})
    request_min = 2 * cost.chute("small", 8000).runtime_min + \
        cost.chute("small", 14000).runtime_min
    assert result["requested_core_hours"] == pytest.approx(request_min / 60)
