"""continuum/OUTPUTS.md documents what ``python -m continuum run`` writes, and no more.

Three short real runs (the CLI's ``main``, in-process) cover the kinds of scene whose files
differ: the full model with base slip, the linear law without N1 or dilatancy (and without
profiles.csv), and MK without N1 at 60 deg, which stops at a model limit. For every file a run
writes, every CSV column, every key of summary.json and every key of its nested objects must
be a backticked name in the first column of the table under the heading that names the file
or the object. A name documented there that the run did not write must say when it is written
("only with ..."). A key that is null in a run must say when it is null.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest

from continuum.__main__ import main
from continuum.outputs import summary_json


def test_summary_json_is_strict_json_with_null_for_an_undefined_number():
    summary = {"t_steady": float("nan"), "errors": {"v_avg": np.float64(np.inf), "h": 1e-3},
               "times": [1.0, np.float32("nan"), np.int64(3)], "verdict": "t_final"}
    text = summary_json(summary)

    def refuse(constant):
        raise ValueError(f"{constant} in summary.json")

    parsed = json.loads(text, parse_constant=refuse)  # NaN, Infinity: not JSON
    assert parsed == {"t_steady": None, "errors": {"v_avg": None, "h": 1e-3},
                      "times": [1.0, None, 3], "verdict": "t_final"}

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "continuum" / "OUTPUTS.md"
SCENES = REPO / "config" / "scenes"

#: a documented name the files may lack must say when they have it
CONDITIONAL = re.compile(r"\bonly (with|when|if)\b", re.I)

#: label -> (scene file, --set overrides): short runs, each a kind of scene whose files differ
RUNS = {
    "full model with slip": ("mk_n1.yaml", [
        "numerics.t_final=5", "numerics.report_times=[0, 5]",
        "effects.slip={exponential: {v_ss: 20, t_s: 100}}"]),
    "linear, no profiles": ("linear.yaml", [
        "numerics.t_final=5", "numerics.report_times=[5]", "outputs.profiles=false"]),
    "model limit": ("mk_no_n1.yaml", [
        "angle=60", "numerics.t_final=100", "numerics.report_times=[5, 100]"]),
}


def doc_sections(text: str) -> dict[str, tuple[str, list[tuple[list[str], str]]]]:
    """Heading name (its first backticked word) -> (the section's text, its table rows), a row
    being (the backticked names of its first cell, the whole row)."""
    sections: dict[str, tuple[str, list[tuple[list[str], str]]]] = {}
    current = None
    for line in text.splitlines():
        if line.startswith("#"):
            name = re.search(r"`([^`]+)`", line)
            current = name.group(1) if name else None
            if current is not None:
                assert current not in sections, f"OUTPUTS.md: two sections `{current}`"
                sections[current] = ("", [])
            continue
        if current is None:
            continue
        prose, rows = sections[current]
        sections[current] = (prose + line + "\n", rows)
        if line.startswith("|"):
            names = re.findall(r"`([^`]+)`", line.strip().strip("|").split("|")[0])
            if names:  # not the header or the separator row
                rows.append((names, line))
    return sections


def written(folder: Path) -> tuple[dict[str, set[str]], list[tuple[str, str]]]:
    """What one run folder holds: section -> names (each file: its CSV header or its keys;
    each object in summary.json: its keys, named by its dotted path), and the (section, key)
    of every null in summary.json."""
    names: dict[str, set[str]] = {"files": {p.name for p in folder.iterdir()}}
    nulls: list[tuple[str, str]] = []
    for path in sorted(folder.glob("*.csv")):
        with path.open(newline="") as handle:
            names[path.name] = set(next(csv.reader(handle)))

    def walk(section: str, prefix: str, obj: dict) -> None:
        names[section] = set(obj)
        for key, value in obj.items():
            if value is None:
                nulls.append((section, key))
            elif isinstance(value, dict):
                path = f"{prefix}.{key}" if prefix else key
                walk(path, path, value)

    walk("summary.json", "", json.loads((folder / "summary.json").read_text()))
    return names, nulls


def problems(doc: str, runs: dict[str, tuple[dict[str, set[str]], list[tuple[str, str]]]]
             ) -> list[str]:
    """Every disagreement between OUTPUTS.md and what the runs wrote (empty: none)."""
    sections = doc_sections(doc)
    documented_files = {name for name in sections if name.endswith((".csv", ".json"))}
    found = []
    for label, (names, nulls) in runs.items():
        for name in sorted(names["files"] - documented_files):
            found.append(f"{label}: {name} is written but has no section in OUTPUTS.md")
        for name in sorted(documented_files - names["files"]):
            if not CONDITIONAL.search(sections[name][0]):
                found.append(f"{label}: {name} is documented but not written, and its "
                             "section does not say when it is")
        for section, keys in names.items():
            if section == "files" or section not in sections:
                if section != "files":
                    found.append(f"{label}: `{section}` is written but has no table in "
                                 "OUTPUTS.md")
                continue
            rows = sections[section][1]
            documented = {name for row_names, _ in rows for name in row_names}
            for key in sorted(keys - documented):
                found.append(f"{label}: {section}: `{key}` is written but not documented")
            for row_names, row in rows:
                for name in row_names:
                    if name not in keys and not CONDITIONAL.search(row):
                        found.append(f"{label}: {section}: `{name}` is documented but not "
                                     "written, and its row does not say when it is")
        for section, key in nulls:
            rows = sections.get(section, ("", []))[1]
            if not any(key in row_names and "null" in row for row_names, row in rows):
                found.append(f"{label}: {section}: `{key}` is null, and OUTPUTS.md does not "
                             "say when")
    seen = set().union(*(names for names, _ in runs.values()))
    for section in sorted(set(sections) - seen):
        found.append(f"OUTPUTS.md documents `{section}`, which no run wrote")
    return found


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple[dict[str, set[str]], list[tuple[str, str]]]]:
    out = {}
    for k, (label, (scene, settings)) in enumerate(RUNS.items()):
        folder = tmp_path_factory.mktemp("continuum_outputs") / f"run{k}"
        sets = [arg for item in [*settings, "outputs.progress=false"] for arg in ("--set", item)]
        assert main(["run", str(SCENES / scene), "--out", str(folder), *sets]) == 0, label
        out[label] = written(folder)
    return out


def test_the_runs_cover_the_scene_kinds(runs):
    names = {label: names for label, (names, _) in runs.items()}
    assert "profiles.csv" in names["full model with slip"]["files"]
    assert "profiles.csv" not in names["linear, no profiles"]["files"]
    assert "model_limit" in names["model limit"]  # an object there, null in the others
    assert "exact_steady_state" in names["full model with slip"]
    assert names["linear, no profiles"]["evaluations"] == {"evaluate"}


def test_outputs_doc_documents_every_file_column_and_key_and_no_more(runs):
    assert problems(DOC.read_text(), runs) == []


def test_the_check_fails_on_a_column_or_key_the_doc_lacks_or_invents(runs):
    doc = DOC.read_text()
    full = "full model with slip"
    names, nulls = runs[full]
    grown = {**names, "timeseries.csv": names["timeseries.csv"] | {"v_new"},
             "well_posedness": names["well_posedness"] | {"extra_key"}}
    assert problems(doc, {**runs, full: (grown, nulls)}) == [
        f"{full}: timeseries.csv: `v_new` is written but not documented",
        f"{full}: well_posedness: `extra_key` is written but not documented"]

    row = next(line for line in doc.splitlines() if line.startswith("| `v_surface` |"))
    assert f"{full}: timeseries.csv: `v_surface` is written but not documented" in problems(
        doc.replace(row + "\n", ""), runs)

    invented = doc.replace(row, row + "\n| `v_base` | sqrt(g d) | made up |")
    assert f"{full}: timeseries.csv: `v_base` is documented but not written, and its row " \
           "does not say when it is" in problems(invented, runs)
    conditional = doc.replace(row, row + "\n| `v_base` | sqrt(g d) | only with a base |")
    assert problems(conditional, runs) == []
