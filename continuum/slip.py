"""Base slip velocity v(0, t) = v_slip(t) (BC 2, Eq. 18c): none, exponential fit or a series.

A series is a table (t_k, v_k) given in the scene or read from a CSV file (the DEM analysis'
``timeseries.csv``: columns ``t``, ``v_slip`` and, optional, ``n_slip``), interpolated
linearly in t. Before its first time it holds the first value, after its last time the last
value (the slip of a flow that has reached its steady state stays there).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: columns a slip series file must have (``n_slip``, when present, marks rows without a disk)
SERIES_FILE_COLUMNS = ("t", "v_slip")


@dataclass(frozen=True)
class Slip:
    """Base slip v(0, t): ``kind`` none | exponential (v_ss, t_s) | series (t, v).

    A series read from a file keeps its path and bin width (``file``, ``bin``) and holds the
    binned table in ``t``, ``v``."""

    kind: str = "none"
    v_ss: float = 0.0
    t_s: float = 1.0
    t: tuple[float, ...] = ()
    v: tuple[float, ...] = ()
    file: str = ""
    bin: float = 0.0


def slip_velocity(slip: Slip, t: float) -> float:
    """v_slip(t): 0; v_ss (1 - exp(-t / t_s)); or the series linearly interpolated (held after)."""
    if slip.kind == "none":
        return 0.0
    if slip.kind == "exponential":
        return slip.v_ss * -math.expm1(-t / slip.t_s)
    if slip.kind == "series":
        return float(np.interp(t, slip.t, slip.v))
    raise ValueError(f"unknown slip kind '{slip.kind}'")


def steady_slip_velocity(slip: Slip) -> float:
    """The slip velocity as t -> infinity (v_ss, or the last value of the series)."""
    if slip.kind == "exponential":
        return slip.v_ss
    if slip.kind == "series":
        return slip.v[-1]
    return 0.0


def _numbers(rows: list[dict], column: str, path: Path) -> np.ndarray:
    values = []
    for k, row in enumerate(rows, 1):
        try:
            value = float(row[column])
        except (TypeError, ValueError):
            raise ValueError(f"{path}: column {column}, data row {k}: {row[column]!r} is not "
                             "a number") from None
        if not math.isfinite(value):
            raise ValueError(f"{path}: column {column}, data row {k}: {value!r} is not finite")
        values.append(value)
    return np.array(values)


def read_series_file(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(t, v_slip) of a slip series CSV, rows with ``n_slip = 0`` left out (the DEM writes
    v_slip = 0 where the base strip holds no disk). Every problem raises ValueError naming
    the file: missing, unreadable, no header / columns, a value that is not a finite number,
    times that do not increase strictly, no row left."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: slip series file not found")
    try:
        with path.open(newline="") as handle:
            reader = csv.DictReader(handle)
            header = reader.fieldnames or []
            rows = list(reader)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{path}: slip series file unreadable ({exc})") from None
    missing = [c for c in SERIES_FILE_COLUMNS if c not in header]
    if missing:
        raise ValueError(f"{path}: slip series file lacks column(s) {', '.join(missing)} "
                         f"(has {', '.join(header) or 'no header'})")
    if any(None in row.values() or None in row for row in rows):
        raise ValueError(f"{path}: a row has fewer or more fields than the header (cut short?)")
    t, v = _numbers(rows, "t", path), _numbers(rows, "v_slip", path)
    if "n_slip" in header:
        occupied = _numbers(rows, "n_slip", path) > 0
        t, v = t[occupied], v[occupied]
    if t.size == 0:
        raise ValueError(f"{path}: slip series file has no data row (with a disk in the strip)")
    if t[0] < 0 or np.any(np.diff(t) <= 0):
        raise ValueError(f"{path}: column t must be >= 0 and increase strictly")
    return t, v


def bin_series(t: np.ndarray, v: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Means of t and v over bins [k w, (k + 1) w) (empty bins dropped); ``width = 0``: as is.

    The first row is kept as it is in front of the bin means, so the binned series starts
    where the DEM starts (at rest at t = 0) instead of at the first bin's mean.
    """
    if width == 0 or t.size < 2:
        return t, v
    ids = np.floor(t / width).astype(np.int64)
    _, first, counts = np.unique(ids, return_index=True, return_counts=True)
    t_mean = np.add.reduceat(t, first) / counts
    v_mean = np.add.reduceat(v, first) / counts
    keep = t_mean > t[0]
    return np.concatenate([t[:1], t_mean[keep]]), np.concatenate([v[:1], v_mean[keep]])
