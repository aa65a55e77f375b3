"""Inputs of the comparison rules (workflow/rules/paper_tables.smk)."""

from __future__ import annotations

from collections.abc import Iterable


def steady_files(cases: Iterable[tuple[str, str]], size: str, root: str = "results") -> list[str]:
    """steady.csv of every DEM case ``(e_n, angle)`` (wildcard text) of the config, under the
    results folder ``root``."""
    return [f"{root}/analysis/en{e}/{size}/theta{a}/steady.csv" for e, a in sorted(set(cases))]
