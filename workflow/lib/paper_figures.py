"""The paper's figures (Figs. 1-21): one entry each in PAPER_FIGURES, saying what it reads.

A paper figure is its plotting function in reproduce/, registered with
``@figure("figNN_<what it shows>", ..., workflow={...})`` (chuteflow.figures), and its caption;
the ``workflow`` mapping is its entry here. A figure's key is its ``python -m reproduce
figure`` name;
from it follow its rule (``paper_figNN``), its PNG (results/paper/), its log
(results/logs/paper/) and its caption (workflow/report/paper/<name>.rst). Each family has one
rule, defined once per figure in a loop: ``dem`` (the DEM and the laws, Figs. 1-4, 16-21,
workflow/rules/paper_dem.smk) and ``compare`` (the DEM against the continuum, Figs. 5-15,
workflow/rules/paper_compare.smk).

A ``dem`` figure reads (each key optional; ``e_n``: that of its cases, runs or snapshot):

- ``cases``: these analysis tables of every DEM case of ``e_n`` (of every e_n without one);
  the first names the cases (``--cases``), and ``e_n`` is passed (``--e-n``);
- ``fit``: this workflow's rheology fit of ``e_n`` (``--fit``);
- ``snapshot``: the DEM case nearest that paper angle (paper_cases.nearest_case);
- ``bed``: the settled bed, of the snapshot (``--bed``) or of ``e_n`` (``--bed``, none if the
  config has no case of it);
- ``continuum``: every continuum run of that scene and ``e_n``, with its parameter file
  (``--runs``);
- ``args``: further command-line arguments.

A ``compare`` figure reads the DEM cases of ``e_n`` at the paper's angles (``dem``:
``nearest``, each angle or the config's nearest one; ``range``, every config angle in it; see
paper_compare_cases) and its lines (``solid``, ``dashed``): ``twin:<scene>``, the comparison's
continuum run of each of those DEM cases (``twin:compare``: the config's compare.scene), or
``run:<scene>``, the continuum runs of that scene at the paper angles ``runs`` the config has.

A figure whose cases the config lacks still runs and says so on the figure: its input lists
are then empty and their flags left out.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import paper_cases
import paper_compare_cases
import provenance


def _figure_decorators(tree: ast.AST):
    """(name, call) of every ``@figure("<name>", ...)`` decorating a function of ``tree``."""
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            for call in node.decorator_list:
                if (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)
                        and call.func.id == "figure" and call.args
                        and isinstance(call.args[0], ast.Constant)):
                    yield call.args[0].value, call


def registered_specs(package: Path) -> dict[str, dict]:
    """The ``workflow=`` mapping of every ``@figure("figNN_...", ..., workflow={...})`` in the
    package's modules, by figure name in the paper's order: read from the source (a literal),
    so that parsing the workflow imports neither the package nor matplotlib."""
    specs = {}
    for path in sorted(package.glob("*.py")):
        for name, call in _figure_decorators(ast.parse(path.read_text(), str(path))):
            for keyword in (k for k in call.keywords if k.arg == "workflow"):
                try:
                    specs[name] = ast.literal_eval(keyword.value)
                except ValueError as error:
                    raise ValueError(f"{path.name}: figure {name}: workflow= must be a "
                                     "literal mapping") from error
    return dict(sorted(specs.items()))


#: the paper figures of the reproduce package the rules' ``python -m`` runs (from the working
#: directory, as provenance finds it)
PAPER_FIGURES = registered_specs(provenance.locate_packages(["reproduce"])["reproduce"])

#: the keys an entry of each family may have
FAMILY_KEYS = {"dem": {"family", "e_n", "cases", "fit", "snapshot", "bed", "continuum", "args"},
               "compare": {"family", "e_n", "dem", "runs", "solid", "dashed"}}


def check_table(table: dict[str, dict]) -> None:
    """A ValueError naming the entry for a name that is not figNN_..., an unknown family or
    key, or a line that is neither twin:<scene> nor run:<scene>."""
    for name, spec in table.items():
        if not (name[:3] == "fig" and name[3:5].isdigit() and name[5:6] == "_"):
            raise ValueError(f"paper figure {name}: the name must be figNN_<what it shows>")
        keys = FAMILY_KEYS.get(spec.get("family"))
        if keys is None:
            raise ValueError(f"paper figure {name}: family must be one of {sorted(FAMILY_KEYS)}")
        if unknown := set(spec) - keys:
            raise ValueError(f"paper figure {name}: unknown keys {sorted(unknown)}")
        for role in ("solid", "dashed"):
            if role in spec and spec[role].split(":")[0] not in ("twin", "run"):
                raise ValueError(f"paper figure {name}: {role} must be twin:<scene> or "
                                 "run:<scene>")


check_table(PAPER_FIGURES)

#: the files a compare figure reads of a DEM case and of a continuum run
COMPARE_DEM_TABLES = ("steady.csv", "layer.csv", "timeseries.csv", "profiles.csv")
COMPARE_RUN_FILES = ("summary.json", "timeseries.csv", "profiles.csv")
#: the files a dem figure reads of each continuum run (``continuum``), by input name
DEM_RUN_FILES = {"summaries": "summary.json", "timeseries": "timeseries.csv",
                 "profiles": "profiles.csv"}


@dataclass(frozen=True)
class Figure:
    """One paper figure: its ``reproduce`` name, its table entry and what follows from it."""

    name: str
    spec: dict

    @property
    def family(self) -> str:
        return self.spec["family"]

    @property
    def rule(self) -> str:
        return f"paper_{self.name.split('_')[0]}"

    def output(self, root: str = "results") -> str:
        """The figure's PNG under the results folder ``root``."""
        return f"{root}/paper/{self.name}.png"

    def log(self, root: str = "results") -> str:
        """The log of the figure's rule under the results folder ``root``."""
        return f"{root}/logs/paper/{self.name}.log"

    @property
    def caption(self) -> str:
        """The caption file, relative to the rule files (workflow/rules/), as report() takes it."""
        return f"../report/paper/{self.name}.rst"

    @property
    def e_n(self) -> str | None:
        """The figure's e_n as wildcard text; None: every e_n."""
        return paper_compare_cases.fmt(self.spec["e_n"]) if "e_n" in self.spec else None



#: the shell command of every paper figure's rule: a literal template, filled per job from its
#: own params (a rule defined in a loop runs its command when the loop is long over, so the
#: command may not refer to the loop's variable)
COMMAND = "python -m reproduce figure {params.figure} {params.args} --out {output} 2> {log}"


def figures(family: str | None = None) -> list[Figure]:
    """Every paper figure (of one family), in the paper's order."""
    return [Figure(name, spec) for name, spec in PAPER_FIGURES.items()
            if family is None or spec["family"] == family]


def rule_names() -> list[str]:
    """The rule of every paper figure."""
    return [figure.rule for figure in figures()]


@dataclass(frozen=True)
class Study:
    """The config as the paper's figures read it (built by common.smk's paper_study)."""

    cases: tuple[tuple[str, str], ...]  # (e_n, angle) of every DEM case, wildcard text
    size: str  # the DEM bed
    runs: tuple[tuple[str, str, str], ...]  # (scene, e_n, angle) of every continuum run
    compare_scene: str  # the comparison's scene, compare.scene
    fit_file: Callable[[str, str], str]  # this workflow's fit of (e_n, size)
    parameter_files: Callable[[str], list[str]]  # what a continuum run of e_n reads
    root: str = "results"  # the run's results folder (workflow/lib/results_root.py)


def _flag(option: str, name: str):
    """A params entry: ``option`` with the files of input ``name``, nothing without files."""
    return lambda wildcards, input: paper_cases.flag(option, getattr(input, name))


def dem_inputs(figure: Figure, study: Study) -> dict[str, str | list[str]]:
    """The files a dem figure reads, by input name."""
    spec, e_n, inputs = figure.spec, figure.e_n, {}
    for table in spec.get("cases", ()):
        inputs[table] = paper_cases.analysis_files(study.cases, study.size, f"{table}.csv", e_n,
                                                    study.root)
    if spec.get("fit"):
        inputs["fit"] = paper_cases.fit(study.cases, study.size, study.fit_file, e_n)
    if "snapshot" in spec:
        inputs["case"] = paper_cases.nearest_case(study.cases, study.size,
                                                  float(spec["snapshot"]), e_n, study.root)
    if spec.get("bed"):
        inputs["bed"] = (paper_cases.bed_of(inputs["case"]) if "snapshot" in spec
                         else paper_cases.bed(study.cases, study.size, e_n, study.root))
    if "continuum" in spec:
        for name, file in DEM_RUN_FILES.items():
            inputs[name] = paper_cases.scene_runs(study.runs, spec["continuum"], file, e_n,
                                                  study.root)
        inputs["parameters"] = study.parameter_files(e_n)
    return inputs


def dem_arguments(figure: Figure):
    """A params entry: the command-line arguments of a dem figure, made from the job's input
    files (so the rule's command is one literal template for every figure of the family)."""
    spec, e_n = figure.spec, figure.e_n

    def arguments(wildcards, input) -> str:
        words = []
        if "cases" in spec:
            if e_n is not None:
                words.append(f"--e-n {e_n}")
            words.append(paper_cases.flag("--cases", getattr(input, spec["cases"][0])))
        if spec.get("fit"):
            words.append(paper_cases.flag("--fit", input.fit))
        if spec.get("bed") and "snapshot" not in spec:
            words.append(paper_cases.flag("--bed", input.bed))
        if "continuum" in spec:
            words.append(paper_cases.flag("--runs", input.summaries))
        if "snapshot" in spec:
            words.append(str(input.case))
            if spec.get("bed"):
                words.append(f"--bed {input.bed}")
        if "args" in spec:
            words.append(spec["args"])
        return " ".join(word for word in words if word)

    return arguments


def _compare_angles(figure: Figure, study: Study) -> list[str]:
    """The DEM angles (of the figure's e_n) a compare figure reads."""
    if "dem" not in figure.spec:
        return []
    available = [a for e, a in study.cases if e == figure.e_n]
    return paper_compare_cases.pick(available, figure.spec["dem"])


def _dem_folders(figure: Figure, study: Study) -> list[str]:
    return [f"{study.root}/analysis/en{figure.e_n}/{study.size}/theta{a}"
            for a in _compare_angles(figure, study)]


def _line_folders(figure: Figure, study: Study, role: str) -> list[str]:
    """The continuum run folders of a compare figure's ``solid`` or ``dashed`` lines."""
    if role not in figure.spec:
        return []
    kind, scene = figure.spec[role].split(":")
    e_n = figure.e_n
    if kind == "twin":
        scene = study.compare_scene if scene == "compare" else scene
        return [f"{study.root}/compare/{scene}/en{e_n}/{study.size}/theta{a}/continuum"
                for a in _compare_angles(figure, study)]
    available = [a for s, e, a in study.runs if s == scene and e == e_n]
    return [f"{study.root}/continuum/{scene}/en{e_n}/theta{a}"
            for a in paper_compare_cases.exact(available, figure.spec["runs"])]


def compare_inputs(figure: Figure, study: Study) -> dict[str, list[str]]:
    """The files a compare figure reads, by role: dem, solid, dashed."""
    inputs = {"dem": [f"{d}/{n}" for d in _dem_folders(figure, study)
                      for n in COMPARE_DEM_TABLES]}
    for role in ("solid", "dashed"):
        inputs[role] = [f"{d}/{n}" for d in _line_folders(figure, study, role)
                        for n in COMPARE_RUN_FILES]
    return inputs


def inputs(figure: Figure, study: Study) -> dict[str, str | list[str]]:
    """The files a figure of either family reads, by input name."""
    return (dem_inputs if figure.family == "dem" else compare_inputs)(figure, study)


def compare_args(figure: Figure, study: Study) -> str:
    """--dem / --solid / --dashed with one file per case (a flag without files is left out)."""
    groups = [("--dem", [f"{d}/steady.csv" for d in _dem_folders(figure, study)])]
    groups += [(f"--{role}", [f"{d}/summary.json" for d in _line_folders(figure, study, role)])
               for role in ("solid", "dashed")]
    return " ".join(f"{flag} {' '.join(files)}" for flag, files in groups if files)
