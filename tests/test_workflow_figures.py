"""The workflow's table of the paper's figures (workflow/lib/paper_figures.py) against the
workflow Snakemake parses: one rule per entry, each with its caption, a local rule and a
target of `rule all`, and the entries exactly the paper figures `reproduce` registers."""

from __future__ import annotations

import importlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from workflow_helpers import REPO, TINY, make_workdir

from reproduce.__main__ import FIGURE_MODULES

sys.path.insert(0, str(REPO / "workflow" / "lib"))

import paper_figures  # noqa: E402

pytestmark = pytest.mark.timeout(300)

#: Each rule of the workflow as Snakemake parses it, written as JSON to argv[1].
PARSE = """
import json, sys
from pathlib import Path
from snakemake.api import SnakemakeApi
from snakemake.settings.types import OutputSettings, ResourceSettings

with SnakemakeApi(OutputSettings()) as api:
    workflow = api.workflow(resource_settings=ResourceSettings(), snakefile=Path("Snakefile"),
                            workdir=Path.cwd())._workflow
    targets = [str(f) for f in workflow.get_rule("all").input]
    rules = {}
    for rule in workflow.rules:
        reports = [f.flags["report"] for f in rule.output if "report" in f.flags]
        rules[rule.name] = {
            "output": [str(f) for f in rule.output],
            "shell": rule.shellcmd,
            "params": {k: v for k, v in rule.params.items() if isinstance(v, str)},
            "local": rule.name in workflow._localrules,
            "captions": [str(Path(r.caption).resolve()) for r in reports if r.caption],
            "targets": [t for t in targets if rule.is_producer(t)],
        }
Path(sys.argv[1]).write_text(json.dumps(rules))
"""


@pytest.fixture(scope="module")
def parsed(tmp_path_factory) -> dict[str, dict]:
    """Every rule of the workflow on the tiny config with a second seed (whose ensemble
    figure is then asked for), as Snakemake parses it."""
    work = make_workdir(tmp_path_factory.mktemp("parse"),
                        {**TINY, "dem": {**TINY["dem"], "seeds": [2]}})
    out = work / "rules.json"
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    run = subprocess.run([sys.executable, "-c", PARSE, str(out)], cwd=work, env=env,
                         capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, run.stderr[-4000:]
    return json.loads(out.read_text())


def test_every_figure_of_the_table_is_a_local_rule_with_its_caption_and_a_target(parsed):
    for figure in paper_figures.figures():
        rule = parsed[figure.rule]
        assert rule["output"] == [figure.output()], figure.name
        assert rule["local"], f"{figure.rule} is not in the localrules"
        assert rule["targets"] == [figure.output()], f"{figure.rule} is not a target of rule all"
        caption = REPO / "workflow" / "report" / "paper" / f"{figure.name}.rst"
        assert caption.is_file() and caption.read_text().strip(), caption
        assert [Path(c).name for c in rule["captions"]] == [caption.name]
        # a rule defined in a loop runs its command when the loop is over: the command is
        # one literal template, and the figure's name reaches it through the rule's own params
        assert rule["shell"] == paper_figures.COMMAND, figure.name
        assert rule["params"]["figure"] == figure.name
    paper_rules = {name for name in parsed if re.fullmatch(r"paper_fig\d\d", name)}
    assert paper_rules == set(paper_figures.rule_names())
    captions = {p.stem for p in (REPO / "workflow" / "report" / "paper").glob("*.rst")}
    assert captions == set(paper_figures.PAPER_FIGURES)  # no caption left without its figure


def test_every_figure_rule_is_a_target_of_rule_all(parsed):
    """A rule writing a PNG under results/figures/ or results/paper/ adds its outputs to
    `rule all` (FIGURES in common.smk): the tiny config asks for each at least once."""
    figure_rules = {name for name, rule in parsed.items()
                    if any(re.match(r"results/(figures|paper)/.*\.png$", o)
                           for o in rule["output"])}
    assert set(paper_figures.rule_names()) < figure_rules
    assert all(parsed[name]["targets"] for name in figure_rules), [
        name for name in figure_rules if not parsed[name]["targets"]]


def test_the_cost_estimate_knows_the_local_rules_snakemake_does(parsed):
    spec = importlib.util.spec_from_file_location(
        "grid_cost", REPO / "workflow" / "scripts" / "grid_cost.py")
    grid = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(grid)
    assert grid.local_rules() == {name for name, rule in parsed.items() if rule["local"]}


def test_the_table_holds_exactly_the_paper_figures_reproduce_registers(parsed):
    from chuteflow import figures

    for module in FIGURE_MODULES:
        importlib.import_module(module)
    registered = {name for name, entry in figures.FIGURES.items() if entry.package == "reproduce"}
    assert set(paper_figures.PAPER_FIGURES) == {name for name in registered
                                                if name.startswith("fig")}
    # the table read from the source is what the imported decorators registered
    assert paper_figures.PAPER_FIGURES == {name: figures.FIGURES[name].workflow
                                           for name in paper_figures.PAPER_FIGURES}
    # every registered figure of reproduce is drawn by exactly one rule
    drawn = [rule["params"]["figure"] if rule["shell"] == paper_figures.COMMAND else m.group(1)
             for rule in parsed.values() if rule["shell"]
             for m in [re.match(r"python -m reproduce figure (\S+) ", rule["shell"])] if m]
    assert sorted(drawn) == sorted(registered)


@pytest.mark.parametrize(("entry", "message"), [
    ({"fig99": {"family": "dem"}}, "the name must be figNN_"),
    ({"fig99_x": {"family": "laws"}}, "family must be one of"),
    ({"fig99_x": {"family": "dem", "snapshots": 32}}, r"unknown keys \['snapshots'\]"),
    ({"fig99_x": {"family": "compare", "solid": "jfp"}}, "solid must be twin:<scene>"),
])
def test_a_bad_entry_of_the_table_is_refused_by_name(entry, message):
    with pytest.raises(ValueError, match=message):
        paper_figures.check_table(entry)


def test_the_table_is_read_from_the_decorators_and_a_computed_entry_is_refused(tmp_path):
    (tmp_path / "plots_b.py").write_text(
        '@figure("fig02_b", Tables("x", read), workflow={"family": "dem", "e_n": 0.5})\n'
        "def b(x):\n    pass\n\n\n"
        '@figure("steady_like", Tables("x", read))\ndef c(x):\n    pass\n')
    (tmp_path / "plots_a.py").write_text(
        '@other("fig00_x", workflow={"family": "dem"})\ndef x():\n    pass\n\n\n'
        '@figure("fig01_a", help="A", workflow={"family": "compare", "runs": [20, 24]})\n'
        "def a():\n    pass\n")
    assert paper_figures.registered_specs(tmp_path) == {
        "fig01_a": {"family": "compare", "runs": [20, 24]},
        "fig02_b": {"family": "dem", "e_n": 0.5}}
    assert list(paper_figures.registered_specs(tmp_path)) == ["fig01_a", "fig02_b"]
    (tmp_path / "plots_c.py").write_text(
        'SPEC = {"family": "dem"}\n\n\n@figure("fig03_c", workflow=SPEC)\n'
        "def c():\n    pass\n")
    with pytest.raises(ValueError, match="plots_c.py: figure fig03_c: workflow= must be a "
                                         "literal mapping"):
        paper_figures.registered_specs(tmp_path)


def test_each_figure_reads_what_its_entry_says_on_the_tiny_config():
    """The selections of the table on TINY: nearest angles, ranges, twins, runs, the bed."""
    study = paper_figures.Study(
        cases=tuple(("0.5", f"{a:g}") for a in TINY["dem"]["cases"][0]["angles"]),
        size="tiny", runs=(("mk_n1", "0.5", "28"), ("mk_n1", "0.5", "36")),
        compare_scene="mk_n1", fit_file=lambda e, s: f"results/analysis/en{e}/{s}/fit.yaml",
        parameter_files=lambda e_n: [])
    by_name = {f.name: f for f in paper_figures.figures()}
    snapshot = paper_figures.inputs(by_name["fig16_bed_snapshots"], study)
    assert snapshot == {"case": "results/dem/en0.5/tiny/theta32",
                        "bed": "results/dem/en0.5/tiny/bed"}
    assert arguments(by_name["fig16_bed_snapshots"], snapshot) == (
        "results/dem/en0.5/tiny/theta32 --bed results/dem/en0.5/tiny/bed --paper-angle 42")
    fig11 = by_name["fig11_mk_36deg"]  # nearest 36 and 32-40: 32 only
    assert paper_figures.compare_args(fig11, study) == (
        "--dem results/analysis/en0.5/tiny/theta32/steady.csv"
        " --solid results/compare/mk_n1/en0.5/tiny/theta32/continuum/summary.json"
        " --dashed results/compare/jfp/en0.5/tiny/theta32/continuum/summary.json")
    assert paper_figures.compare_inputs(by_name["fig12_series_en01"], study) == {
        "dem": [], "solid": [], "dashed": []}  # no e_n = 0.1 case: drawn, saying so
    assert paper_figures.compare_args(by_name["fig14_constant_h_profiles"], study) == (
        "--solid results/continuum/mk_n1/en0.5/theta36/summary.json")
    fig03 = by_name["fig03_linear_rheology"]
    inputs = paper_figures.inputs(fig03, study)
    assert list(inputs) == ["steady", "layer", "timeseries", "fit"]
    assert arguments(fig03, inputs) == (
        "--e-n 0.5 --cases " + " ".join(inputs["steady"]) + " --fit "
        "results/analysis/en0.5/tiny/fit.yaml")
    fig04 = by_name["fig04_parez_numerical"]  # no linear runs on TINY: the flag is left out
    assert arguments(fig04, paper_figures.inputs(fig04, study)) == "--theta 24"


def arguments(figure, inputs: dict) -> str:
    """A dem figure's arguments made from these input files, as for a job."""
    return paper_figures.dem_arguments(figure)(None, SimpleNamespace(**inputs))
