"""Checked reading of our files: every problem is a ValueError or FileNotFoundError naming
the file (the command lines turn them into ``error: ...``, exit 2).

* :func:`read_csv_checked` -- a CSV: exists, text, parses, has rows and the needed columns,
  no row cut short (every row as many fields as the header, the file ends with a newline).
* :func:`read_json_checked`, :func:`read_yaml_checked` -- a JSON / YAML mapping.
* :func:`read_text_checked` -- any text file (the dumps, series and profiles readers).
* :func:`first_number`, :func:`require_columns` -- a number among a mapping's keys, the
  columns a table must have.

The reader of each result folder (chuteflow/dem_files.py, analysis/case_files.py,
analysis/fit_files.py, continuum/run_files.py, ...) builds on these.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import pandas as pd
import yaml

from .yaml_text import strict_load, yaml_problem


def first_number(info: Mapping, keys: Sequence[str], where: str) -> float | None:
    """The first of ``keys`` that ``info`` (a run.json, a fit_info) holds, not null, as a
    float; None if it holds none of them. A value that is not a number names ``where``."""
    for key in keys:
        if info.get(key) is not None:
            try:
                return float(info[key])
            except (TypeError, ValueError):
                raise ValueError(f"{where}: key {key!r} = {info[key]!r} is not a number") from None
    return None


def require_columns(frame: pd.DataFrame, columns: Iterable[str], what: str) -> None:
    """Raise ValueError naming ``what`` and every missing column."""
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"{what}: missing column(s) {', '.join(missing)} "
                         f"(has: {', '.join(map(str, frame.columns))})")


def read_text_checked(path: str | Path, what: str = "file") -> str:
    """A text file's content; a missing, non-file, binary or unreadable one is an error naming
    it (FileNotFoundError or ValueError)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: {what} not found")
    if not path.is_file():
        raise ValueError(f"{path}: not a file")
    try:
        return path.read_text()
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file (binary?)") from None
    except OSError as err:
        raise ValueError(f"{path}: cannot be read ({err.strerror or err})") from None


def read_csv_checked(path: str | Path, columns: Iterable[str] = ()) -> pd.DataFrame:
    """Read a CSV; clear errors for a missing, binary, empty, header-only, truncated or
    wrong-column file."""
    path = Path(path)
    text = read_text_checked(path)
    if not text.strip():
        raise ValueError(f"{path}: empty file")
    rows = list(csv.reader(io.StringIO(text)))
    width = len(rows[0])
    short = [k for k, row in enumerate(rows[1:], 2) if row and len(row) != width]
    if short:
        raise ValueError(f"{path}: line {short[0]} has {len(rows[short[0] - 1])} field(s), the "
                         f"header {width} (file truncated or corrupt?)")
    if not text.endswith("\n"):
        raise ValueError(f"{path}: last line cut short (no newline at the end: truncated?)")
    try:
        frame = pd.read_csv(io.StringIO(text))
    except (ValueError, pd.errors.ParserError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None
    if len(frame) == 0:
        raise ValueError(f"{path}: no data rows (header only)")
    require_columns(frame, columns, str(path))
    return frame


def read_json_checked(path: str | Path) -> dict:
    """Read a JSON mapping; clear errors for a missing, binary or invalid file."""
    path = Path(path)
    try:
        data = json.loads(read_text_checked(path))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: top level must be a JSON object")
    return data


def read_yaml_checked(path: str | Path, what: str = "YAML file") -> dict:
    """Read a YAML mapping; clear errors for a missing, binary, malformed or non-mapping file."""
    path = Path(path)
    try:
        data = strict_load(read_text_checked(path, what))
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: malformed YAML{yaml_problem(exc)}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: top level must be a mapping, got a {type(data).__name__}")
    return data
