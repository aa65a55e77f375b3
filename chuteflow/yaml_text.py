"""YAML as every reader of ours parses it: strictly (a key given twice in one mapping is an
error naming both lines, where plain YAML lets the last one win), and a parse error told the
same way everywhere."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A mapping gives one key twice (its marks: the second key; the message: both lines)."""


class _StrictLoader(yaml.SafeLoader):
    """yaml.SafeLoader refusing a key given twice in one mapping."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        first: dict[Any, yaml.Node] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                earlier = first.get(key)
            except TypeError:  # an unhashable key: SafeLoader's own error follows
                continue
            if earlier is not None:
                raise DuplicateKeyError(
                    "while constructing a mapping", node.start_mark,
                    f"duplicate key {key!r} (first given at line {earlier.start_mark.line + 1})",
                    key_node.start_mark)
            first[key] = key_node
        return super().construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                              _StrictLoader.construct_mapping)


def strict_load(text: str) -> Any:
    """``yaml.safe_load`` that raises DuplicateKeyError (a yaml.YAMLError) for a key given
    twice in one mapping, at any depth."""
    return yaml.load(text, Loader=_StrictLoader)  # noqa: S506  (a SafeLoader subclass)


def yaml_problem(err: yaml.YAMLError) -> str:
    """Where and what a YAML parse error is: ``" at line 3, column 5: <problem>"``."""
    mark = getattr(err, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    problem = getattr(err, "problem", None) or str(err).splitlines()[0]
    return f"{where}: {problem}"


def settings_block(path, name: str, allowed: set[str]) -> dict:
    """The ``name:`` mapping of a settings YAML file (e.g. config/accuracy.yaml), its keys
    checked against ``allowed``; ValueError naming the file and key otherwise."""
    try:
        data = strict_load(Path(path).read_text()) or {}
    except yaml.YAMLError as err:
        raise ValueError(f"{path}: malformed YAML{yaml_problem(err)}") from None
    block = data.get(name)
    if not isinstance(block, dict):
        raise ValueError(f"{path}: no '{name}:' mapping")
    unknown = sorted(set(block) - allowed)
    if unknown:
        raise ValueError(f"{path}: {name}.{unknown[0]}: unknown key; allowed: "
                         f"{', '.join(sorted(allowed))}")
    return block
