"""The figure registry (chuteflow/figures.py): a new figure is one registered plotting function
(here a throwaway one, in this test alone) drawn by the generic CLI path from its tables, plus
one rule that adds itself to the workflow's figure targets."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from figure_helpers import is_png, xy

from analysis.__main__ import main
from analysis.plots import plt
from chuteflow import figures
from chuteflow.figures import Tables, figure, with_default_figure
from chuteflow.readers import read_csv_checked
from reproduce.__main__ import FIGURE_MODULES as REPRODUCE_FIGURES

ROOT = Path(__file__).resolve().parents[1]


#: The modules that register the package CLIs' figures.
FIGURE_MODULES = ("analysis.plots_case", "analysis.plots_rheology", "analysis.plots_ensemble",
                  "analysis.plots_locality", "compare.plots", "continuum.plots",
                  *REPRODUCE_FIGURES)


@pytest.fixture
def registry(monkeypatch):
    """The real registry's figures in a copy: what a test registers goes with the test. The
    figure modules are imported here, not at collection: tests/test_reproduce_dem.py unloads
    the reproduce package (and its figures) when it is done, in whichever order they run."""
    for name in FIGURE_MODULES:
        importlib.import_module(name)
    monkeypatch.setattr(figures, "FIGURES", dict(figures.FIGURES))
    return figures.FIGURES


@pytest.fixture
def throwaway(registry):
    """A figure 'throwaway' of the analysis CLI: y against x of one table, scaled by an
    option of its own; every Figure it draws is kept for the test to inspect."""
    drawn = []

    def options(parser):
        parser.add_argument("--scale", type=float, default=1.0)

    @figure("throwaway", Tables("table", lambda path: read_csv_checked(path, ("x", "y")),
                                help="a CSV with x and y"),
            options=options, package="analysis")
    def plot_throwaway(table: pd.DataFrame, scale: float):
        """y against x, scaled."""
        fig, ax = plt.subplots()
        (line,) = ax.plot(table["x"], scale * table["y"])
        line.set_gid("throwaway:y")
        drawn.append(fig)
        return fig

    return drawn


def test_a_registered_figure_is_drawn_by_the_generic_cli_from_its_table(tmp_path, throwaway):
    table = tmp_path / "table.csv"
    pd.DataFrame({"x": [0.0, 1.0, 2.0, 3.0], "y": [1.0, 4.0, 9.0, 16.0]}).to_csv(table,
                                                                               index=False)
    out = tmp_path / "fig" / "throwaway.png"
    assert main(["figure", "throwaway", str(table), "--out", str(out), "--scale", "2"]) == 0
    assert is_png(out, min_size=5_000)
    (fig,) = throwaway
    x, y = xy(fig, "throwaway:y")
    np.testing.assert_array_equal(x, [0.0, 1.0, 2.0, 3.0])
    np.testing.assert_array_equal(y, [2.0, 8.0, 18.0, 32.0])
    assert sorted(p.name for p in out.parent.iterdir()) == ["throwaway.png"]


def test_a_registered_figure_refuses_a_bad_table_by_name_and_writes_nothing(
        tmp_path, throwaway, capsys):
    table = tmp_path / "no_y.csv"
    pd.DataFrame({"x": [0.0, 1.0]}).to_csv(table, index=False)
    out = tmp_path / "throwaway.png"
    assert main(["figure", "throwaway", str(table), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no_y.csv" in err and "y" in err
    assert not out.exists() and not throwaway


def test_the_registered_figures_are_those_of_the_package_clis(registry):
    packages = {name: entry.package for name, entry in registry.items()}
    assert {n: p for n, p in packages.items() if p != "reproduce"} == {
        "case": "analysis", "rheology": "analysis", "ensemble": "analysis",
        "locality": "analysis", "compare": "compare", "continuum": "continuum"}
    # the paper's figures: one per paper figure our data make (Figs. 1-21), by number
    paper = sorted(n for n, p in packages.items() if p == "reproduce")
    assert [n[:5] for n in paper if n.startswith("fig")] == [f"fig{k:02d}" for k in range(1, 22)]
    assert set(paper) - {n for n in paper if n.startswith("fig")} == {"steady_bulk_vs_laws"}


def test_a_figure_name_is_registered_once(registry):
    with pytest.raises(ValueError, match="figure 'case' is registered twice"):
        figure("case")(lambda: None)


def test_a_package_keeps_its_figure_command_without_a_name(registry):
    runs = ["figure", "results/continuum/a", "--out", "f.png"]
    assert with_default_figure(runs, "continuum", "continuum")[:2] == ["figure", "continuum"]
    named = ["figure", "continuum", "run", "--out", "f.png"]
    assert with_default_figure(named, "continuum", "continuum") == named
    # a folder named like another package's figure is still a run folder of this one
    assert with_default_figure(["figure", "case"], "continuum", "continuum")[1] == "continuum"
    assert with_default_figure(["run", "s.yaml"], "continuum", "continuum") == ["run", "s.yaml"]


def test_every_figure_rule_adds_itself_to_the_figure_targets():
    """A rule writing a PNG under <results>/figures/ or <results>/paper/ is a target of `rule all`
    through its FIGURES line. The paper's Figs. 1-21 are rules made in a loop, one per entry
    of workflow/lib/paper_figures.py: tests/test_workflow_figures.py checks those (and every
    figure rule) against the workflow Snakemake parses."""
    rules, added = set(), set()
    for smk in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        text = smk.read_text()
        for name, body in re.findall(r"^rule (\w+):\n((?:[ \t]+.*\n|\n)*)", text, re.M):
            output = body.split("params:")[0].split("output:")[-1]
            if re.search(r'results_path\("(figures|paper)/[^"]*\.png', output):
                rules.add(name)
        added.update(re.findall(r"^FIGURES\.append\(\(rules\.(\w+),", text, re.M))
    paper = {"paper_steady_bulk_figure"}
    assert rules == {"analysis_case_figure", "analysis_rheology_figure", "continuum_figure",
                     "compare_figure", "analysis_ensemble_figure",
                     "analysis_locality_figure"} | paper
    assert added == rules
