"""Checked reading of the analysis' input files: every problem is a ValueError or
FileNotFoundError naming the file (the CLI turns them into ``error: ...``, exit 2).

* :func:`read_csv_checked` -- a CSV: exists, text, parses, has rows and the needed columns,
  no row cut short (every row as many fields as the header, the file ends with a newline).
* :func:`read_json_checked`, :func:`read_yaml_checked` -- a JSON / YAML mapping.
* :func:`read_steady_files` -- steady.csv files of `analysis case` for the fits and the
  rheology figure: every value a fit needs is a finite number, except in a row whose flags
  say why it has none (``at_rest = 1``, ``bulk_defined = 0``): such rows are marked to be
  left out, with the reason.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from chuteflow.yaml_text import yaml_problem

#: what a steady.csv row must give a rheology fit
STEADY_NEEDED = ("theta_deg", "I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk")
#: optional steady.csv columns that, when present, must be numbers too
STEADY_OPTIONAL = ("e_n", "is_steady", "at_rest", "bulk_defined", "I_bulk_err", "mu_bulk_err",
                   "phi_bulk_err", "N1_over_P_bulk_err", "mu_bulk_I_cov", "phi_bulk_I_cov",
                   "N1_over_P_bulk_I_cov")
FLAGS = ("is_steady", "at_rest", "bulk_defined")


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


def _text(path: Path, what: str = "file") -> str:
    if not path.exists():
        raise FileNotFoundError(f"{path}: {what} not found")
    if not path.is_file():
        raise ValueError(f"{path}: not a file")
    try:
        return path.read_text()
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file (binary?)") from None


def read_csv_checked(path: str | Path, columns: Iterable[str] = ()) -> pd.DataFrame:
    """Read a CSV; clear errors for a missing, binary, empty, header-only, truncated or
    wrong-column file."""
    path = Path(path)
    text = _text(path)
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
        data = json.loads(_text(path))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: top level must be a JSON object")
    return data


def read_yaml_checked(path: str | Path, what: str = "YAML file") -> dict:
    """Read a YAML mapping; clear errors for a missing, binary, malformed or non-mapping file."""
    path = Path(path)
    try:
        data = yaml.safe_load(_text(path, what))
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: malformed YAML{yaml_problem(exc)}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: top level must be a mapping, got a {type(data).__name__}")
    return data


def _numeric(frame: pd.DataFrame, path: Path) -> pd.DataFrame:
    """The fit's columns as numbers; an unexpected gap or text is an error naming the cell."""
    out = frame.copy()
    for name in [c for c in (*STEADY_NEEDED, *STEADY_OPTIONAL) if c in out.columns]:
        values = pd.to_numeric(out[name], errors="coerce")
        text = values.isna() & out[name].notna()
        if text.any():
            row = int(np.argmax(text.to_numpy()))
            raise ValueError(f"{path}: row {row + 1}: {name} = {out[name].iloc[row]!r} is not "
                             "a number")
        if not np.isfinite(values.dropna().to_numpy(dtype=float)).all():
            raise ValueError(f"{path}: {name} holds an infinite value")
        out[name] = values
    for flag in [f for f in FLAGS if f in out.columns]:
        bad = ~out[flag].isin([0, 1])
        if bad.any():
            raise ValueError(f"{path}: {flag} must be 0 or 1, got {out[flag][bad].iloc[0]!r}")
    return out


def why_left_out(row: pd.Series) -> str | None:
    """Why a steady.csv row has no bulk rheology to fit (flags), or None if it has."""
    if "at_rest" in row and row["at_rest"] == 1:
        return "at rest: the flow stopped (not on the flowing branch of mu(I))"
    if "bulk_defined" in row and row["bulk_defined"] == 0:
        return "bulk undefined: no disk or no defined strip in the bulk band"
    return None


def read_steady_files(paths: Iterable[str | Path]) -> pd.DataFrame:
    """All rows of the steady.csv files, checked, with ``source`` and ``left_out`` columns.

    ``left_out`` is "" for a row a fit can use, else the reason it has no bulk rheology
    (:func:`why_left_out`). A value the fit needs that is empty or not a number in a row whose
    flags do not explain it is an error naming the file, row and column (a corrupt or
    truncated file).
    """
    frames = []
    for path in map(Path, paths):
        frame = _numeric(read_csv_checked(path, STEADY_NEEDED), path)
        frame["source"] = str(path)
        reasons = []
        for k, row in frame.iterrows():
            reason = why_left_out(row)
            gaps = [c for c in (*STEADY_NEEDED, *STEADY_OPTIONAL)
                    if c in frame.columns and pd.isna(row[c])]
            if reason is None and gaps:
                raise ValueError(f"{path}: row {int(k) + 1}: {', '.join(gaps)} empty or NaN "
                                 "(a corrupt or truncated steady.csv?)")
            reasons.append(reason or "")
        frame["left_out"] = reasons
        frames.append(frame)
    if not frames:
        raise ValueError("no steady.csv given")
    return pd.concat(frames, ignore_index=True)


def parse_e_n(text: str) -> float:
    """--e-n as a restitution coefficient in (0, 1]."""
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--e-n must be a number in (0, 1], got {text!r}") from None
    if not 0.0 < value <= 1.0:
        raise ValueError(f"--e-n must be in (0, 1], got {text}")
    return value
