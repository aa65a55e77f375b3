"""How a YAML parse error is told to the user (every reader of ours says it the same way)."""

from __future__ import annotations

from pathlib import Path

import yaml


def yaml_problem(err: yaml.YAMLError) -> str:
    """Where and what a YAML parse error is: ``" at line 3, column 5: <problem>"``."""
    mark = getattr(err, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    problem = getattr(err, "problem", None) or str(err).splitlines()[0]
    return f"{where}: {problem}"


def settings_block(path, name: str, allowed: set[str]) -> dict:
    """The ``name:`` mapping of a settings YAML file (e.g. config/accuracy.yaml), its keys
    checked against ``allowed``; ValueError naming the file and key otherwise."""
    data = yaml.safe_load(Path(path).read_text()) or {}
    block = data.get(name)
    if not isinstance(block, dict):
        raise ValueError(f"{path}: no '{name}:' mapping")
    unknown = sorted(set(block) - allowed)
    if unknown:
        raise ValueError(f"{path}: {name}.{unknown[0]}: unknown key; allowed: "
                         f"{', '.join(sorted(allowed))}")
    return block
