"""config/README.md documents every configuration key: each key the workflow's JSON schema
allows (at any depth) and each key the shipped config files set is the first cell of one of
its table rows, written as its dotted path in backticks (``dem.cases[].angles``: ``[]`` for
the entries of a list of mappings). The keys of config/accuracy.yaml, a settings file of the
accuracy study rather than a Snakemake config, are documented in their own section, since
some share a name with a workflow key (``dem.t_final``, ``dem.seeds``)."""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator, Mapping
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "config" / "README.md"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
WORKFLOW_CONFIGS = ("config.yaml", "steady.yaml", "paper.yaml")
ACCURACY = ROOT / "config" / "accuracy.yaml"
#: mappings of config/accuracy.yaml whose keys are free (method names), documented whole
ACCURACY_FREE_MAPPINGS = {"continuum.method_tols"}
#: the modules that read config/accuracy.yaml, and the block each reads
ACCURACY_READERS = {"continuum": ROOT / "continuum" / "accuracy.py",
                    "dem": ROOT / "analysis" / "dem_accuracy.py"}
ROW_KEY = re.compile(r"^\|\s*`([^`]+)`\s*\|")


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def schema_paths(node: Mapping, prefix: str = "") -> Iterator[str]:
    """Every key path the schema allows below ``node``: the properties of objects, and the
    properties of the items of arrays (as ``key[].child``). An object without properties
    (``additionalProperties`` a schema: a free mapping, e.g. continuum.overrides) ends a path."""
    for name, child in (node.get("properties") or {}).items():
        path = _join(prefix, name)
        yield path
        yield from schema_paths(child, path)
    items = node.get("items")
    if isinstance(items, Mapping) and prefix:
        yield from schema_paths(items, f"{prefix}[]")


def _free_mappings(node: Mapping, prefix: str = "") -> Iterator[str]:
    """The paths of the schema's objects whose keys are free (no ``properties``)."""
    for name, child in (node.get("properties") or {}).items():
        path = _join(prefix, name)
        if isinstance(child.get("additionalProperties"), Mapping) and not child.get("properties"):
            yield path
        yield from _free_mappings(child, path)
    items = node.get("items")
    if isinstance(items, Mapping) and prefix:
        yield from _free_mappings(items, f"{prefix}[]")


def data_paths(value: object, free: set[str], prefix: str = "") -> Iterator[str]:
    """Every key path set in a config value: mapping keys, the keys of mappings inside lists
    (as ``key[].child``), not descending into the free mappings ``free``."""
    if isinstance(value, Mapping):
        if prefix in free:
            return
        for name, child in value.items():
            path = _join(prefix, str(name))
            yield path
            yield from data_paths(child, free, path)
    elif isinstance(value, list):
        for entry in value:
            yield from data_paths(entry, free, f"{prefix}[]")


def _sections(text: str) -> dict[str, str]:
    """The README's ``## `` sections by heading (the text before the first: key '')."""
    sections, heading = {"": []}, ""
    for line in text.splitlines():
        if line.startswith("## "):
            heading = line[3:].strip()
            sections[heading] = []
        else:
            sections[heading].append(line)
    return {h: "\n".join(lines) for h, lines in sections.items()}


def table_keys(text: str, header: str = "key") -> set[str]:
    """The backticked first cells of the rows of the tables of ``text`` whose first column is
    headed ``header``."""
    keys, inside = set(), False
    for line in text.splitlines():
        if not line.startswith("|"):
            inside = False
            continue
        first = line.strip("|").split("|")[0].strip()
        if not inside and first == header:
            inside = True
        elif inside and (m := ROW_KEY.match(line)):
            keys.add(m.group(1))
    return keys


def row_keys(text: str) -> set[str]:
    """The keys documented in ``text``: the first cells of its ``| key |`` tables."""
    return table_keys(text, "key")


def _readme_parts() -> tuple[str, str]:
    """(the workflow's sections, the accuracy study's section) of config/README.md."""
    sections = _sections(README.read_text())
    accuracy = [h for h in sections if "accuracy.yaml" in h]
    assert len(accuracy) == 1, f"one '## ' section on config/accuracy.yaml, found {accuracy}"
    workflow = "\n".join(body for h, body in sections.items() if h != accuracy[0])
    return workflow, sections[accuracy[0]]


def _load(path: Path) -> object:
    return yaml.safe_load(path.read_text())


def _schema() -> Mapping:
    return _load(SCHEMA)


def test_the_schema_walk_finds_nested_keys_and_array_items():
    paths = set(schema_paths(_schema()))
    assert {"dem", "dem.t_final", "dem.cases", "dem.cases[].angles", "continuum.runs[].scene",
            "continuum.overrides", "rheometer.cases[].inertial_numbers"} <= paths
    assert not any(p.startswith("continuum.overrides.") for p in paths)
    # a key added to the schema at any depth is one more path the README must hold
    grown = {"properties": {"dem": {"properties": {"cases": {"items": {"properties": {
        "new_key": {"type": "number"}}}}}}}}
    assert "dem.cases[].new_key" in set(schema_paths(grown))


def test_every_schema_key_is_a_row_of_the_readme():
    workflow, _ = _readme_parts()
    missing = sorted(set(schema_paths(_schema())) - row_keys(workflow))
    assert not missing, f"config/README.md lacks table rows for schema keys {missing}"


def test_every_readme_row_is_a_schema_key():
    workflow, _ = _readme_parts()
    stale = sorted(row_keys(workflow) - set(schema_paths(_schema())))
    assert not stale, f"config/README.md documents keys the schema does not allow: {stale}"


@pytest.mark.parametrize("name", WORKFLOW_CONFIGS)
def test_every_key_of_a_workflow_config_file_is_a_row_of_the_readme(name):
    workflow, _ = _readme_parts()
    free = set(_free_mappings(_schema()))
    paths = set(data_paths(_load(ROOT / "config" / name), free))
    assert paths, name
    missing = sorted(paths - row_keys(workflow))
    assert not missing, f"config/README.md lacks table rows for keys of config/{name}: {missing}"


def test_every_key_of_the_accuracy_settings_is_a_row_of_its_section():
    _, accuracy = _readme_parts()
    paths = set(data_paths(_load(ACCURACY), ACCURACY_FREE_MAPPINGS))
    assert {"continuum.reference.rtol", "dem.base.k_n", "dem.beds[].L"} <= paths
    missing = sorted(paths - row_keys(accuracy))
    assert not missing, f"config/README.md's accuracy section lacks rows for {missing}"


def _settings_keys(path: Path) -> set[str]:
    """The module's ``SETTINGS_KEYS`` (the keys its block may hold), read without importing."""
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "SETTINGS_KEYS" for t in node.targets):
            return set(ast.literal_eval(node.value))
    raise AssertionError(f"{path}: no SETTINGS_KEYS")


@pytest.mark.parametrize("block", sorted(ACCURACY_READERS))
def test_every_key_the_accuracy_readers_allow_is_a_row_of_its_section(block):
    _, accuracy = _readme_parts()
    allowed = {f"{block}.{key}" for key in _settings_keys(ACCURACY_READERS[block])}
    missing = sorted(allowed - row_keys(accuracy))
    assert not missing, f"config/README.md's accuracy section lacks rows for {missing}"


def _scene_names() -> set[str]:
    return {p.stem for p in (ROOT / "config" / "scenes").glob("*.yaml")}


def test_the_scene_table_lists_exactly_the_scene_files():
    workflow, _ = _readme_parts()
    assert table_keys(workflow, "scene") == _scene_names()
