"""The paper's tables (``data/paper_values.yaml``: Sections II-IV, Tables I-IV, Fig. 3a)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from .yaml_text import strict_load

PAPER_VALUES = Path(__file__).with_name("data") / "paper_values.yaml"


@cache
def _paper_text() -> str:
    return PAPER_VALUES.read_text()


def paper_values() -> dict:
    """The whole table as a fresh mapping (callers may change their copy)."""
    return strict_load(_paper_text())


def band(section: str, key: str = "bulk_region") -> tuple[float, float]:
    """A ``[lo, hi]`` pair of the table (e.g. ``dem.bulk_region``), checked 0 <= lo < hi <= 1."""
    lo, hi = (float(v) for v in paper_values()[section][key])
    if not 0.0 <= lo < hi <= 1.0:
        raise ValueError(f"{PAPER_VALUES}: {section}.{key} = [{lo}, {hi}] must have "
                         "0 <= lo < hi <= 1")
    return lo, hi
