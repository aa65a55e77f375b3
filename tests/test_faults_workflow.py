"""The workflow's faults, through real Snakemake on the tiny bed: an edit that can
change a result reruns exactly what depends on it and no other edit reruns anything; every
file a rule reads is an input (a deleted one is made again); every bad config is refused
before any job, naming its key; too few angles to fit still runs to the end.

LAMMPS runs once (the shared ``tiny_workflow``); each check works on a copy of it.
"""

from __future__ import annotations

import copy
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml
from tiers import quick_first, slow
from workflow_helpers import REPO, TINY, copy_workflow, make_workdir, planned_jobs, snakemake

sys.path.insert(0, str(REPO / "workflow" / "lib"))

import config_checks  # noqa: E402
import paper_figures  # noqa: E402
import provenance  # noqa: E402

pytestmark = pytest.mark.timeout(900)

#: The angles of the shared tiny workflow (tests/conftest.py: the comparison on its own fit).
N = len(TINY["dem"]["cases"][0]["angles"])


def _wildcard(value) -> str:
    return f"{float(value):g}"


#: TINY as the paper's figures read it (common.smk's paper_study; continuum.parameters: paper,
#: so a continuum run reads no parameter file).
TINY_STUDY = paper_figures.Study(
    cases=tuple((_wildcard(c["e_n"]), _wildcard(a))
                for c in TINY["dem"]["cases"] for a in c["angles"]),
    size=TINY["dem"]["size"],
    runs=tuple((r["scene"], _wildcard(r["e_n"]), _wildcard(a))
               for r in TINY["continuum"]["runs"] for a in r["angles"]),
    compare_scene=TINY["compare"]["scene"],
    fit_file=lambda e_n, size: f"results/analysis/en{e_n}/{size}/fit.yaml",
    parameter_files=lambda e_n: [])


def paper_figures_reading(*folders: str) -> dict[str, int]:
    """{rule: 1} of each paper figure (workflow/lib/paper_figures.py) that reads, on TINY, a
    file in one of ``folders`` (or that file or folder itself)."""
    def reads(figure) -> bool:
        files = []
        for value in paper_figures.inputs(figure, TINY_STUDY).values():
            files.extend([value] if isinstance(value, str) else value)
        return any(f"{f}/".startswith(folders) for f in files)
    return {figure.rule: 1 for figure in paper_figures.figures() if reads(figure)}


#: The paper's tables, and the figure drawn from one; all read every DEM case.
PAPER_TABLES = {"paper_comparison_table": 1, "paper_steady_bulk_figure": 1,
                "report_comparison_table": 1, "report_front_page": 1, "paper_fit_forecast": 1}
#: The paper's figures and tables drawn from the DEM cases: on TINY not Fig. 4 (the linear
#: continuum runs), 12 (e_n = 0.1, which TINY lacks) and 13-15 (continuum ablations).
PAPER_DEM = {**paper_figures_reading("results/dem/", "results/analysis/", "results/compare/"),
             **PAPER_TABLES}
#: Downstream of every DEM case of the e_n: its analysis, its twins (the comparison's scene
#: and the JFP twin of the paper's Figs. 6, 7, 10 and 11) and the paper's figures.
ANALYSIS = {"analysis_case": N, "analysis_case_figure": N, "analysis_fit": 1,
            "analysis_rheology_figure": 1, "analysis_points": 1, "analysis_locality": 1,
            "analysis_locality_figure": 1, "compare_scene": 2 * N, "compare_continuum": 2 * N,
            "compare_figure": 1, "report_fit_table": 1, **PAPER_DEM}
#: The rheometer sweep of TINY (its cells) and its analysis.
RHEOMETER = {"dem_rheometer": len(TINY["rheometer"]["cases"][0]["inertial_numbers"]),
             "analysis_rheometer": 1}
CHUTES = {"dem_chute": N, **ANALYSIS}
BED_AND_CHUTES = {"dem_settle": 1, **CHUTES}
#: Every paper figure and table: the reproduce package imports analysis and continuum.
PAPER_ALL = {**PAPER_DEM, **{rule: 1 for rule in paper_figures.rule_names()}}
#: An edit of the continuum's solver: its runs, the twins (the compare package runs the
#: solver in process for its bands, so its scenes follow the solver's code too) and the
#: paper's figures that read the runs or the twins (reproduce reads their files and never
#: runs the solver itself).
CONTINUUM = {"continuum_run": 2, "continuum_figure": 1, "compare_scene": 2 * N,
             "compare_continuum": 2 * N, "compare_figure": 1,
             **paper_figures_reading("results/continuum/", "results/compare/")}
#: An edit of a value in the scene of the continuum runs, the comparison and the paper's
#: model (mk_n1 on TINY): its runs, its twins and all that reads them or the paper's model.
SCENE = {"continuum_run": 2, "continuum_figure": 1, "compare_scene": N,
         "compare_continuum": N, "compare_figure": 1, **PAPER_TABLES,
         **paper_figures_reading("results/continuum/mk_n1/", "results/compare/mk_n1/")}


# Edits, each robust to the decks' and modules' exact text.

def set_knob(name: str, value: str):
    """A deck value: the default of ``variable <name> index ...``."""
    def edit(path: Path) -> None:
        text, n = re.subn(rf"^(variable\s+{name}\s+index\s+)\S+", rf"\g<1>{value}",
                          path.read_text(), count=1, flags=re.M)
        assert n == 1, f"{path.name} has no knob {name}"
        path.write_text(text)
    return edit


def add_command(path: Path) -> None:
    path.write_text(path.read_text() + "variable workflow_test_edit equal 1\n")


def reword_comments(path: Path) -> None:
    """Comments, blank lines and whitespace only: a new comment line, a longer comment,
    blank lines, every command's words further apart (outside quotes)."""
    lines = []
    for line in path.read_text().splitlines():
        if "#" in line and '"' not in line and "'" not in line:
            line = line.replace("#", "#  (reworded)", 1)
        if line.startswith("variable "):
            line = "variable    " + line[len("variable "):] + "   "
        lines.append(line)
    path.write_text("# edited by the test\n\n\n" + "\n\n".join(lines) + "\n")


def reword_yaml(path: Path) -> None:
    """Comments, blank lines, spacing and quoting of a YAML file: its content unchanged."""
    text, n = re.subn(r"^(\s*)rtol: (\S+)$", r"\1rtol:     \2    # reworded", path.read_text(),
                      count=1, flags=re.M)
    assert n == 1, f"{path.name} has no rtol"
    path.write_text("# edited by the test\n\n" + text.replace("angle: ", "'angle':   ", 1))


def set_rtol(value: str):
    """A YAML value: the scene's numerics.rtol."""
    def edit(path: Path) -> None:
        text, n = re.subn(r"^(\s*rtol: )\S+", rf"\g<1>{value}", path.read_text(), count=1,
                          flags=re.M)
        assert n == 1, f"{path.name} has no rtol"
        path.write_text(text)
    return edit


def add_statement(path: Path) -> None:
    path.write_text(path.read_text() + "\n_WORKFLOW_TEST_EDIT = 1\n")


def reword_python(path: Path) -> None:
    """A comment, a longer module docstring, a blank line: no code changes."""
    text = path.read_text()
    assert text.startswith('"""'), path
    path.write_text('"""Reworded. ' + text[3:] + "\n\n# a comment\n")


#: the quick tier checks a deck edit, a code edit and an edit that must rerun nothing
@pytest.mark.parametrize(
    ("edits", "expected"),
    quick_first([
        pytest.param([("lammps_inputs/settle.in", set_knob("t_settle_min", "11"))],
                     BED_AND_CHUTES, id="settle.in value: beds and their chutes"),
        pytest.param([("lammps_inputs/settle.in", reword_comments),
                      ("lammps_inputs/chute.in", reword_comments),
                      ("lammps_inputs/contact.in", reword_comments),
                      ("lammps_inputs/chunks.in", add_command),
                      ("lammps_inputs/runner.py", reword_python),
                      ("analysis/__init__.py", reword_python),
                      ("continuum/stepping.py", reword_python),
                      ("config/scenes/mk_n1.yaml", reword_yaml)],
                     {}, id="comments, whitespace, docstrings, chunks.in with chunks off: nothing"),
        pytest.param([("analysis/plots_case.py", add_statement)],
                     {**ANALYSIS, **PAPER_ALL, "report_config": 1, "analysis_rheometer": 1},
                     id="analysis code: the analysis and downstream"),
        pytest.param([("lammps_inputs/contact.in", set_knob("friction", "0.6"))],
                     {**BED_AND_CHUTES, **RHEOMETER},
                     id="contact.in (included by the three decks) value"),
        pytest.param([("lammps_inputs/chute.in", set_knob("thermo_every", "2.0"))],
                     CHUTES, id="chute.in value: chutes only"),
        pytest.param([("lammps_inputs/stress.in", add_command)],
                     CHUTES, id="stress.in (chute.in includes it, stress on): chutes only"),
        pytest.param([("lammps_inputs/params.py", add_statement)],
                     {**BED_AND_CHUTES, **RHEOMETER},
                     id="lammps_inputs code: the DEM and downstream"),
        pytest.param([("lammps_inputs/rheometer.py", add_statement)],
                     {**RHEOMETER, "analysis_locality": 1, "analysis_locality_figure": 1,
                      "analysis_rheology_figure": 1},
                     id="the rheometer's code: its cells and what reads them, no bed or chute"),
        pytest.param([("continuum/stepping.py", add_statement)],
                     CONTINUUM, id="continuum code: the continuum runs and downstream"),
        pytest.param([("config/scenes/mk_n1.yaml", set_rtol("2.0e-4"))],
                     SCENE, id="scene value: its runs, twins and the paper's model"),
    ], quick=3),
)
def test_an_edit_reruns_exactly_what_depends_on_it(tiny_workflow, tmp_path, edits, expected):
    work = copy_workflow(tiny_workflow, tmp_path)
    for rel, edit in edits:
        edit(work / rel)
    assert planned_jobs(work) == expected


#: Each figure and a file its rule once did not declare (the case figure reads all five
#: tables, the continuum figure each run's summary.json, the comparison each run's
#: timeseries.csv), with the jobs that make both again when the figure alone is asked for.
DELETED = [
    pytest.param("results/figures/dem_en0.5_tiny_theta26.png",
                 "results/analysis/en0.5/tiny/theta26/profiles.csv",
                 {"analysis_case": 1, "analysis_case_figure": 1}, id="case figure"),
    pytest.param("results/figures/continuum_mk_n1_en0.5.png",
                 "results/continuum/mk_n1/en0.5/theta28/summary.json",
                 {"continuum_run": 1, "continuum_figure": 1}, id="continuum figure"),
    pytest.param("results/figures/compare_mk_n1_en0.5_tiny.png",
                 "results/compare/mk_n1/en0.5/tiny/theta20/continuum/timeseries.csv",
                 {"compare_continuum": 1, "compare_figure": 1}, id="comparison figure"),
]


@pytest.mark.parametrize(("figure", "table", "remade"), quick_first(DELETED))
def test_a_deleted_result_is_made_again_before_a_rule_reads_it(tiny_workflow, tmp_path,
                                                               figure, table, remade):
    """With the figure and the file deleted, the figure alone asked for makes the file first
    (the case figure once failed on its missing profiles.csv)."""
    work = copy_workflow(tiny_workflow, tmp_path)
    for name in (figure, table):
        (work / name).unlink()
    assert planned_jobs(work, figure) == remade
    run = snakemake(work, figure)
    assert run.returncode == 0, run.stderr[-4000:]
    assert (work / table).stat().st_size > 0
    assert (work / figure).stat().st_size > 10_000


@slow
def test_deleted_results_are_all_made_again_with_what_depends_on_them(tiny_workflow, tmp_path):
    work = copy_workflow(tiny_workflow, tmp_path)
    figures = [case.values[0] for case in DELETED]
    for case in DELETED:
        for name in case.values[:2]:
            (work / name).unlink()
    # all three: theta26's new steady.csv refits, and each comparison scene reads the fit
    remade = {"analysis_case": 1, "analysis_case_figure": 1, "analysis_fit": 1,
              "compare_scene": N, "compare_continuum": N, "compare_figure": 1,
              "continuum_run": 1, "continuum_figure": 1}
    assert planned_jobs(work, *figures) == remade
    # every table is a result of the workflow: a plain run makes each deleted one again
    # (with the new fit every twin, MK and JFP, runs again, and so do the paper's figures and
    # tables that read the cases, the twins or the 28 deg continuum run)
    paper = paper_figures_reading("results/analysis/en0.5/tiny/theta26/",
                                  "results/analysis/en0.5/tiny/fit.yaml/", "results/compare/",
                                  "results/continuum/mk_n1/en0.5/theta28/")
    assert planned_jobs(work) == {**remade, "analysis_rheology_figure": 1,
                                  "analysis_points": 1, "analysis_locality": 1,
                                  "analysis_locality_figure": 1,
                                  "report_fit_table": 1, "compare_scene": 2 * N,
                                  "compare_continuum": 2 * N, **paper, **PAPER_TABLES}


@slow
def test_too_few_angles_to_fit_runs_to_the_end_and_says_what_was_not_fitted(tiny_workflow,
                                                                             tmp_path):
    """One angle: no law can be fitted. With the paper's parameters for the comparison
    nothing needs the fit; the run ends, the fit file and the run's last lines say why."""
    work = copy_workflow(tiny_workflow, tmp_path)
    config = yaml.safe_load((work / "config" / "config.yaml").read_text())
    config["dem"]["cases"] = [{"e_n": 0.5, "angles": [26]}]
    config["compare"]["parameters"] = "paper"
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    assert "dem_chute" not in planned_jobs(work)  # the finished case is reused
    run = snakemake(work)
    assert run.returncode == 0, run.stderr[-4000:]
    fit_path = work / "results/analysis/en0.5/tiny/fit.yaml"
    fit = yaml.safe_load(fit_path.read_text())
    skipped = {law for law, entry in fit["fit_info"].items()
               if isinstance(entry, dict) and entry.get("skipped")}
    assert skipped >= {"linear", "jfp", "mk", "dilatancy", "normal_stress_difference"}
    note = next(line for line in run.stderr.splitlines() if "not fitted" in line)
    assert all(law in note for law in skipped)
    scene = yaml.safe_load(
        (work / "results/compare/mk_n1/en0.5/tiny/theta26/scene.yaml").read_text())
    assert scene["parameters"] == "paper"
    assert (work / "results/figures/compare_mk_n1_en0.5_tiny.png").stat().st_size > 10_000


def test_the_fit_forecast_sits_beside_the_fit_and_says_where_its_sigmas_came_from(tiny_workflow):
    finished = tiny_workflow.work
    path = finished / "results/analysis/en0.5/tiny/fit_forecast.csv"
    table = pd.read_csv(path, keep_default_na=False)
    assert "nan" not in path.read_text().lower()
    angles = TINY["dem"]["cases"][0]["angles"]
    assert set(table["angles"]) == {" ".join(map(str, angles))}
    # the tiny runs have one window each: no standard error to forecast with, and said so
    assert table["sigma_source"].str.startswith("none: no case has a positive standard").all()
    assert (table[["forecast_sigma", "forecast_determined"]] == "").all().all()
    # the linear law sees the angles up to 28 deg only (20, 23 and 26), the others all five
    assert set(table["n_points"]) == {sum(a <= 28 for a in angles), N} == {3, 5}
    fit = yaml.safe_load((finished / "results/analysis/en0.5/tiny/fit.yaml").read_text())
    for law, rows in table.groupby("law"):
        fitted = law in (fit.get("rheology") or {})
        assert (rows["fit_note"] == "").all() == fitted, law


def _set(config: dict, path: tuple, value: object) -> dict:
    node = config
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return config


NAN, INF = math.nan, math.inf
BAD_CONFIGS = [
    # (id, changes as (path, value), the text (or texts) the message must hold)
    ("unknown top-level key", [(("plots",), True)], "config key plots: unknown key"),
    ("e_n above 1", [(("dem", "cases", 0, "e_n"), 1.5)],
     "config key dem.cases[0].e_n: 1.5 is greater than the maximum of 1"),
    ("angle of 95 deg", [(("continuum", "runs", 0, "angles", 0), 95)],
     "config key continuum.runs[0].angles[0]: 95 is greater than or equal to the maximum of 90"),
    ("report time beyond t_final", [(("dem", "report_times", 0), 40)],
     "config key dem.report_times = [40]: report time 40 is beyond t_final = 12"),
    ("unknown scene", [(("continuum", "runs", 0, "scene"), "nonsense")],
     ("config key continuum.runs[0].scene: unknown scene 'nonsense' (no ",
      "config/scenes/nonsense.yaml); known scenes: jfp,")),
    ("unknown nested key", [(("dem", "t_fianl"), 12)], "config key dem.t_fianl: unknown key"),
    ("NaN t_final", [(("dem", "t_final"), NAN)], "config key dem.t_final = nan"),
    ("NaN angle", [(("continuum", "runs", 0, "angles", 1), NAN)],
     "config key continuum.runs[0].angles[1] = nan"),
    ("inf report time", [(("dem", "report_times", 0), INF)],
     "config key dem.report_times[0] = inf"),
    ("NaN override", [(("continuum", "overrides"), {"bed.h_min": NAN})],
     "config key continuum.overrides.bed.h_min = nan"),
    ("t_final off the series grid", [(("dem", "t_final"), 12.05),
                                     (("dem", "report_times"), [11.9])],
     "config key dem.t_final = 12.05: must be a multiple of the series spacing"),
    ("report time off the snapshot grid", [(("dem", "report_times"), [11.95])],
     "config key dem.report_times = [11.95]: report time 11.95 must be a multiple"),
    ("report times not increasing", [(("dem", "t_final"), 24),
                                     (("dem", "report_times"), [18, 12])],
     "config key dem.report_times = [18, 12]: report times must increase"),
    ("report times repeated", [(("dem", "t_final"), 24), (("dem", "report_times"), [12, 12])],
     "config key dem.report_times = [12, 12]: report times must increase"),
    ("dump windows overlap", [(("dem", "t_final"), 24), (("dem", "report_times"), [12, 15])],
     "windows (5.9 long) must not overlap"),
    ("report time before its window", [(("dem", "report_times"), [5])],
     "config key dem.report_times[0]: 5 is less than the minimum of 5.9"),
    ("case cap with a fixed t_final", [(("dem", "cases", 0, "t_final_cap"), 900)],
     "config key dem.cases[0].t_final_cap: only with dem.t_final: auto"),
    ("t_final shorter than a window", [(("dem", "t_final"), 5), (("dem", "report_times"), [6])],
     "config key dem.t_final = 5: shorter than one dump window"),
    ("override: unknown scene key", [(("continuum", "overrides"), {"bed.hmin": 3})],
     ("config key continuum.overrides, in continuum.runs[0]", "bed.hmin")),
    ("override: value out of range", [(("continuum", "overrides"), {"bed.h_min": -1})],
     ("config key continuum.overrides, in continuum.runs[0]", "bed.h_min")),
    ("override: a run's own key", [(("continuum", "overrides"), {"angle": 30})],
     "config key continuum.overrides.angle: set by each run"),
    ("e_n the paper's table lacks", [(("continuum", "runs", 0, "e_n"), 0.3)],
     ("config key continuum.runs[0] (scene mk_n1, e_n 0.3, angle 28)", "e_n = 0.3")),
    ("missing parameter file", [(("continuum", "parameters"), "no/such.yaml")],
     "config key continuum.parameters = 'no/such.yaml': file not found"),
]


@pytest.mark.parametrize(("changes", "message"), quick_first(
    pytest.param(changes, message, id=ident) for ident, changes, message in BAD_CONFIGS))
def test_a_bad_config_is_refused_before_any_job_naming_its_key(tmp_path, changes, message):
    config = copy.deepcopy(TINY)
    for path, value in changes:
        _set(config, path, value)
    work = make_workdir(tmp_path, config)
    run = snakemake(work, "-n")
    said = run.stdout + run.stderr  # a dry run logs to stdout
    assert run.returncode != 0
    for text in (message,) if isinstance(message, str) else message:
        assert text in said, said[-3000:]
    assert "Job stats" not in said and " -> " not in said  # no job planned, none started
    assert not list(work.glob("results*"))


@slow
def test_a_key_given_twice_in_a_config_file_is_refused_naming_both_lines(tmp_path):
    """Snakemake's own YAML reading lets the last of two equal keys win: ours refuses it, in
    the default config file and in a user's --configfile, before any job."""
    work = make_workdir(tmp_path, TINY)
    mine = tmp_path / "mine.yaml"
    mine.write_text("dem:\n  t_final: 12\n  seed: 3\n  t_final: 18\n")
    run = snakemake(work, "-n", "--configfile", str(mine))
    assert run.returncode != 0
    assert (f"config file {mine} at line 4, column 3: duplicate key 't_final' (first given at "
            "line 2)") in run.stdout + run.stderr
    config = work / "config" / "config.yaml"
    config.write_text(config.read_text() + "compare:\n  scene: jfp\n")
    run = snakemake(work, "-n")
    assert run.returncode != 0
    assert "duplicate key 'compare'" in run.stdout + run.stderr
    assert not list(work.glob("results*"))


def test_scenes_are_looked_for_in_the_working_directory_and_the_error_says_so(tmp_path):
    work = make_workdir(tmp_path, TINY)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "config").mkdir()
    (elsewhere / "config" / "config.yaml").write_text(yaml.safe_dump(TINY))
    run = subprocess.run(["snakemake", "-s", str(work / "Snakefile"), "-n", "--cores", "1"],
                         cwd=elsewhere, capture_output=True, text=True, timeout=300)
    said = run.stdout + run.stderr
    assert run.returncode != 0
    assert (f"scene 'mk_n1': no folder config/scenes in the working directory {elsewhere}; run "
            "snakemake in the project's folder or pass --directory") in said, said[-2000:]
    assert not list(elsewhere.glob("results*"))


def test_a_misspelled_section_in_a_users_config_is_refused(tmp_path):
    """A user's --configfile merges into config/config.yaml: a misspelled `continuum:` once
    left the default's continuum runs in place and ran them silently."""
    work = make_workdir(tmp_path, TINY)
    mine = tmp_path / "mine.yaml"
    mine.write_text(yaml.safe_dump({"continum": {"parameters": "paper", "runs": []}}))
    run = snakemake(work, "-n", "--configfile", str(mine))
    assert run.returncode != 0
    assert "config key continum: unknown key; allowed keys at the top level" in (
        run.stdout + run.stderr)
    assert not list(work.glob("results*"))


# The helpers behind the checks above, on exact inputs.

def test_deck_lines_drop_comments_and_whitespace_outside_quotes_only():
    text = ('variable  a   index 1   # the knob\n\n   # only a comment\n'
            'print "a # not a comment"  # but this is\n'
            "fix 1 all print 10 'x  #y'\n")
    assert provenance.deck_lines(text) == [
        "variable a index 1", 'print "a # not a comment"', "fix 1 all print 10 'x  #y'"]


def test_a_switched_include_counts_only_when_the_runner_switches_it_on(tmp_path):
    (tmp_path / "main.in").write_text(
        "variable s index 0\ninclude ${deckdir}/always.in\n"
        'if "${s} == 1" then "include ${deckdir}/sometimes.in"\n')
    (tmp_path / "always.in").write_text("include ${deckdir}/deeper.in\n")
    for name in ("sometimes.in", "deeper.in"):
        (tmp_path / name).write_text("print hi\n")
    names = [p.name for p in provenance.deck_files(tmp_path, "main.in", {})]
    assert names == ["main.in", "always.in", "deeper.in"]
    names = [p.name for p in provenance.deck_files(tmp_path, "main.in", {"s": 1})]
    assert names == ["main.in", "always.in", "sometimes.in", "deeper.in"]
    (tmp_path / "main.in").write_text("include somewhere/else.in\n")
    with pytest.raises(provenance.TrackingError, match="cannot follow"):
        provenance.deck_files(tmp_path, "main.in", {})


def test_the_code_hash_ignores_comments_and_docstrings_not_code(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    module = package / "mod.py"
    roots = {"pkg": package}

    def digest(text: str) -> str:
        module.write_text(text)
        return provenance.source_hash([module], roots)

    base = digest('"""Doc."""\n\ndef f():\n    """Doc."""\n    return 1\n')
    assert digest('"""Other."""\n# c\n\n\ndef f():  # c\n    """x"""\n    return 1\n') == base
    assert digest('"""Doc."""\n\ndef f():\n    """Doc."""\n    return 2\n') != base


def test_the_code_of_a_cli_is_every_module_it_imports():
    roots = provenance.locate_packages(
        ("chuteflow", "lammps_inputs", "continuum", "analysis", "compare", "reproduce"),
        cwd=REPO)
    files = {p.relative_to(REPO).as_posix()
             for p in provenance.module_closure(roots, "lammps_inputs")}
    # the runner writes through chuteflow.atomic_io and starts LAMMPS through guard.py (run as a
    # script, never imported); the figures are not part of a DEM run
    assert {"lammps_inputs/runner.py", "lammps_inputs/guard.py", "chuteflow/__init__.py",
            "chuteflow/atomic_io.py"} <= files
    assert "analysis/plots.py" not in files
    assert not any(f.startswith(("analysis/", "continuum/")) for f in files)
    assert "chuteflow/data/paper_values.yaml" not in files  # the DEM never reads the table
    files = {p.relative_to(REPO).as_posix()
             for p in provenance.module_closure(roots, "analysis")}
    assert {"analysis/plots_case.py", "continuum/parameters.py",
            "chuteflow/data/paper_values.yaml"} <= files
    assert "continuum/stepping.py" not in files
    files = {p.relative_to(REPO).as_posix()
             for p in provenance.module_closure(roots, "compare")}
    # the bridge validates scenes with the continuum's code and reads the analysis' tables;
    # the uncertainty bands run the continuum in process, so its stepping is compare's code too
    assert {"compare/scene.py", "continuum/scene.py", "analysis/layer.py",
            "compare/bands.py", "continuum/stepping.py"} <= files
    files = {p.relative_to(REPO).as_posix()
             for p in provenance.module_closure(roots, "reproduce")}
    # the paper's figures read the runs' files (continuum.run_files) and never run the solver
    assert {"continuum/run_files.py", "analysis/case_files.py"} <= files
    assert "continuum/stepping.py" not in files


def test_override_values_survive_the_continuums_yaml_reading():
    settings = config_checks.override_settings(
        {"numerics.rtol": 1e-6, "bed.h_min": 50, "effects.slip": "none", "effects.n1": False})
    assert settings == ["bed.h_min=50", "effects.n1=false", "effects.slip=none",
                        "numerics.rtol=1.0e-06"]
    assert yaml.safe_load(settings[-1].split("=", 1)[1]) == 1e-6


def _snakemake_forcing(work: Path, case: str, own_session: bool = False) -> subprocess.Popen:
    """Snakemake rerunning ``case`` in the background with SIGINT at its default, as in a
    terminal (a background job of a non-interactive shell would ignore it); with
    ``own_session`` the leader of its own process group, which a test signals as Ctrl-C."""
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    return subprocess.Popen(
        [str(Path(sys.executable).parent / "snakemake"), "--cores", "1", case, "--forcerun",
         case], cwd=work, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=own_session,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def test_an_interrupt_needs_rerun_incomplete_which_make_results_sets(tiny_workflow, tmp_path):
    """Ctrl-C while a case runs: Snakemake refuses to go on until told --rerun-incomplete;
    the profile `make results` uses sets it, and plans that case again."""
    work = copy_workflow(tiny_workflow, tmp_path)
    case = "results/dem/en0.5/tiny/theta20"
    log = work / "results/logs/dem/chute_en0.5_tiny_theta20.log"
    log.unlink()
    job = _snakemake_forcing(work, case)
    deadline = time.monotonic() + 120
    while not (log.is_file() and log.stat().st_size) and time.monotonic() < deadline:
        time.sleep(0.02)  # the runner has started once it writes progress
    job.send_signal(signal.SIGINT)
    job.wait(timeout=120)
    assert job.returncode != 0
    run = snakemake(work, "-n")
    assert run.returncode != 0
    assert "--rerun-incomplete" in run.stdout + run.stderr
    assert "--workflow-profile workflow/profiles/default" in (REPO / "Makefile").read_text()
    profile = yaml.safe_load((work / "workflow/profiles/default/config.yaml").read_text())
    assert profile["rerun-incomplete"] is True
    # that case, its analysis, the fit, every twin (MK, JFP: each reads the fit) and the
    # paper's figures and tables that read the 20 deg case, the fit or the twins
    paper = paper_figures_reading("results/dem/en0.5/tiny/theta20/",
                                  "results/analysis/en0.5/tiny/theta20/",
                                  "results/analysis/en0.5/tiny/fit.yaml/", "results/compare/")
    assert planned_jobs(work, "--workflow-profile", "workflow/profiles/default") == {
        "dem_chute": 1, **{rule: 1 for rule in ANALYSIS if not rule.startswith("paper_")},
        "compare_scene": 2 * N, "compare_continuum": 2 * N, **paper, **PAPER_TABLES}


def _start_long_chute(tiny_workflow, tmp_path) -> tuple[Path, subprocess.Popen, Path]:
    """A copy of the tiny workflow with one case rerun for 300 time units (about 20 s of
    LAMMPS), Snakemake started as a terminal would (its own session, SIGINT not ignored),
    returned once the chute's log shows LAMMPS running."""
    work = copy_workflow(tiny_workflow, tmp_path)
    config = work / "config" / "config.yaml"
    config.write_text(config.read_text().replace("t_final: 12", "t_final: 300"))
    case = "results/dem/en0.5/tiny/theta20"
    log = work / "results/logs/dem/chute_en0.5_tiny_theta20.log"
    log.unlink()
    job = _snakemake_forcing(work, case, own_session=True)
    deadline = time.monotonic() + 180
    while not (log.is_file() and "t = " in log.read_text()):  # LAMMPS's progress lines
        assert time.monotonic() < deadline and job.poll() is None, "the chute never ran"
        time.sleep(0.05)
    return work, job, work / case


def _processes_in(work: Path) -> list[str]:
    """The command lines of the live processes working in ``work`` (by their cwd)."""
    found = []
    for proc in Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and os.readlink(proc / "cwd").startswith(str(work)):
                found.append((proc / "cmdline").read_bytes().replace(b"\0", b" ").decode())
        except OSError:
            continue  # gone, or not ours to read
    return found


def _wait_until_no_process_in(work: Path, seconds: float) -> None:
    deadline = time.monotonic() + seconds
    while (left := _processes_in(work)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not left, left


@slow
@pytest.mark.timeout(600)
def test_snakemake_killed_leaves_no_run_and_the_next_run_recovers(tiny_workflow, tmp_path):
    """kill -9 of snakemake while a chute runs: the runner stops with it (--stop-with, the
    Snakemake that started it), LAMMPS too, no partial folder; the next run is refused by
    Snakemake's lock until `snakemake --unlock`, then `make results`'s profile reruns it."""
    work, job, case = _start_long_chute(tiny_workflow, tmp_path)
    job.send_signal(signal.SIGKILL)
    job.wait(timeout=30)
    _wait_until_no_process_in(work, 30)
    assert not case.exists() and not list(case.parent.glob(f".{case.name}.*"))
    run = snakemake(work, str(case.relative_to(work)))
    assert run.returncode != 0 and "Directory cannot be locked" in run.stdout + run.stderr
    assert snakemake(work, "--unlock").returncode == 0
    planned = planned_jobs(work, "--workflow-profile", "workflow/profiles/default",
                           str(case.relative_to(work)))
    assert planned == {"dem_chute": 1}


@slow
@pytest.mark.timeout(600)
def test_a_second_snakemake_is_refused_and_ctrl_c_stops_the_first_at_once(tiny_workflow,
                                                                          tmp_path):
    """While one snakemake runs a chute, a second in the same folder is refused by its lock
    (and changes nothing); a terminal's Ctrl-C (SIGINT to the process group) then stops the
    first within seconds, LAMMPS included, and `make results`'s profile reruns the case."""
    work, job, case = _start_long_chute(tiny_workflow, tmp_path)
    second = snakemake(work, str(case.relative_to(work)), "--forcerun",
                       str(case.relative_to(work)))
    assert job.poll() is None, "the first run ended before the second was refused"
    assert second.returncode != 0
    assert "Directory cannot be locked" in second.stdout + second.stderr
    stopped = time.monotonic()
    os.killpg(job.pid, signal.SIGINT)
    job.wait(timeout=60)
    assert time.monotonic() - stopped < 20
    _wait_until_no_process_in(work, 30)
    assert not case.exists() and not list(case.parent.glob(f".{case.name}.*"))
    planned = planned_jobs(work, "--workflow-profile", "workflow/profiles/default",
                           str(case.relative_to(work)))
    assert planned == {"dem_chute": 1}


@slow
def test_a_users_parameter_file_reruns_on_its_values_not_its_comments(tiny_workflow, tmp_path):
    """continuum.parameters: a file of the user's, tracked by its parsed content as scenes
    are: a comment or spacing edit reruns nothing, a changed value its continuum runs."""
    work = copy_workflow(tiny_workflow, tmp_path)
    mine = work / "config" / "my_parameters.yaml"
    mine.write_text((REPO / "chuteflow" / "data" / "paper_values.yaml").read_text())
    config = work / "config" / "config.yaml"
    settings = yaml.safe_load(config.read_text())
    settings["continuum"]["parameters"] = "config/my_parameters.yaml"
    config.write_text(yaml.safe_dump(settings))
    runs = [f"results/continuum/mk_n1/en0.5/theta{a}/summary.json" for a in (28, 36)]
    done = snakemake(work, *runs)
    assert done.returncode == 0, done.stderr[-3000:]
    assert planned_jobs(work, *runs) == {}
    mine.write_text("# my own copy\n\n" + mine.read_text().replace(": ", ":   ", 3))
    assert planned_jobs(work, *runs) == {}
    text, n = re.subn(r"(mu_s:\s*)0\.", r"\g<1>0.0", mine.read_text(), count=1)
    assert n == 1
    mine.write_text(text)
    assert planned_jobs(work, *runs) == {"continuum_run": 2}


def test_with_the_workflows_own_fit_the_scenes_are_checked_without_it():
    """continuum.parameters: dem: the fit is made later, so an e_n the paper's table lacks
    passes; a bad override is still refused."""
    config = copy.deepcopy(TINY)
    config["continuum"]["parameters"] = "dem"
    config["continuum"]["runs"][0]["e_n"] = 0.3
    assert config_checks.check_continuum(config, REPO / "config" / "scenes") == []
    config["continuum"]["overrides"] = {"bed.h_min": -1}
    with pytest.raises(config_checks.ConfigError, match=r"continuum\.overrides.*bed\.h_min"):
        config_checks.check_continuum(config, REPO / "config" / "scenes")
