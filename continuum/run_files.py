"""The files of a run folder (summary.json, timeseries.csv, profiles.csv): columns, checked reader.

The figure reads what ``outputs.py`` wrote; a file that is missing, not text, garbage, cut off
mid-row (our CSVs always end with a newline), lacks a column or holds a non-number raises
:class:`RunFileError` naming the file, before anything is drawn.
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

TIMESERIES_COLUMNS = ("t", "h", "v_avg", "v_surface", "v_slip", "I_bulk", "phi_bulk", "steps",
                      "newton_iterations")
PROFILE_COLUMNS = ("t", "y", "v", "gdot", "I", "phi", "tau", "P", "eta")
SUMMARY_KEYS = {"scene": str, "angle": (int, float), "e_n": (int, float)}
EXACT_KEYS = ("I", "h", "v_avg", "v_surface", "v_slip")


class RunFileError(ValueError):
    """A file of a run folder is missing or not what ``continuum run`` writes."""


@dataclass(frozen=True)
class RunFiles:
    """One run read back: summary, time series and (if written) profiles."""

    folder: Path
    summary: dict
    timeseries: pd.DataFrame
    profiles: pd.DataFrame | None

    @property
    def source(self) -> str:
        return str(self.folder)

    @property
    def theta(self) -> float:
        """The inclination (summary.json ``angle``), in degrees."""
        return float(self.summary["angle"])

    @property
    def e_n(self) -> float:
        return float(self.summary["e_n"])

    @property
    def scene(self) -> str:
        return str(self.summary["scene"])

    @property
    def model(self) -> str:
        """Short name of the run's model from summary.json ``effects`` (e.g. 'MK + N1')."""
        return model_label(self.summary.get("effects") or {})

    @property
    def ended_early(self) -> str:
        """'model limit (<kind>) at t = T' for a run the model ended (continuum/limits.py),
        '' for one that reached its steady state or t_final."""
        if self.summary.get("stop") != "model limit":
            return ""
        limit = self.summary.get("model_limit") or {}
        t_end = self.summary.get("t_end", limit.get("t"))
        when = f" at t = {float(t_end):.4g}" if isinstance(t_end, (int, float)) else ""
        return f"model limit ({limit.get('kind', 'unknown')}){when}"

    def require_profiles(self) -> pd.DataFrame:
        """profiles.csv, which this reader of the run needs (``outputs.profiles: true``)."""
        if self.profiles is None:
            raise RunFileError(f"{self.folder / 'profiles.csv'}: not found (the run was made "
                               "with outputs.profiles: false?)")
        return self.profiles


def model_label(effects: dict) -> str:
    """Short name of a continuum model from summary.json ``effects`` (e.g. 'MK + N1')."""
    label = str(effects.get("rheology", "?")).upper()
    if effects.get("n1"):
        label += " + N1"
    elif label == "MK":
        label += ", no N1"
    if effects.get("dilation") is False:
        label += ", constant h"
    return label


def run_folder(path: str | Path) -> Path:
    """The run folder named by ``path`` (the folder itself or a file inside it)."""
    p = Path(path)
    if p.is_file():
        return p.parent
    if p.is_dir():
        return p
    raise RunFileError(f"run folder '{path}' not found")


def _text(path: Path) -> str:
    if not path.is_file():
        raise RunFileError(f"{path}: not found (is this a folder written by continuum run?)")
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RunFileError(f"{path}: not UTF-8 text (a binary or corrupted file)") from None
    except OSError as err:
        raise RunFileError(f"{path}: cannot be read: {err.strerror}") from None


def read_summary(path: Path) -> dict:
    """summary.json: a JSON mapping with scene, angle, e_n and an exact steady state or null."""
    try:
        data = json.loads(_text(path))
    except json.JSONDecodeError as err:
        raise RunFileError(f"{path}: not valid JSON ({err.msg} at line {err.lineno})") from None
    if not isinstance(data, dict):
        raise RunFileError(f"{path}: must hold a JSON object, got {type(data).__name__}")
    for key, kind in SUMMARY_KEYS.items():
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, kind):
            raise RunFileError(f"{path}: '{key}' missing or not a {_kind_name(kind)} "
                               f"(got {value!r})")
    if not math.isfinite(data["angle"]):
        raise RunFileError(f"{path}: 'angle' = {data['angle']!r} is not finite")
    exact = data.get("exact_steady_state")
    if exact is not None:
        if not isinstance(exact, dict):
            raise RunFileError(f"{path}: 'exact_steady_state' must be an object or null")
        for key in EXACT_KEYS:
            value = exact.get(key)
            if (isinstance(value, bool) or not isinstance(value, (int, float))
                    or not math.isfinite(value)):
                raise RunFileError(f"{path}: exact_steady_state.{key} missing or not a finite "
                                   f"number (got {value!r})")
    return data


def _kind_name(kind) -> str:
    return "text" if kind is str else "number"


def read_table(path: Path, columns: tuple[str, ...]) -> pd.DataFrame:
    """A CSV written by ``outputs.py``: complete last row, the expected columns, finite values."""
    text = _text(path)
    if not text.strip():
        raise RunFileError(f"{path}: empty file")
    if not text.endswith("\n"):
        raise RunFileError(f"{path}: ends mid-row (no final newline): the file was cut off")
    try:
        frame = pd.read_csv(io.StringIO(text))
    except (pd.errors.ParserError, ValueError) as err:
        first = str(err).strip().splitlines()[0] if str(err).strip() else "unreadable"
        raise RunFileError(f"{path}: not a readable CSV ({first})") from None
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise RunFileError(f"{path}: lacks column(s) {', '.join(missing)} "
                           f"(expected {', '.join(columns)})")
    if frame.empty:
        raise RunFileError(f"{path}: header only, no rows")
    values = frame[list(columns)].apply(pd.to_numeric, errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = (int(x[0]) for x in np.nonzero(bad))
        raise RunFileError(f"{path}: row {row + 1}, column {columns[col]}: not a finite number "
                           "(a cut-off or corrupted row)")
    return frame


def read_run(path: str | Path) -> RunFiles:
    """Read and check one run folder (or the folder of a file inside it)."""
    folder = run_folder(path)
    summary = read_summary(folder / "summary.json")
    series = read_table(folder / "timeseries.csv", TIMESERIES_COLUMNS)
    if np.any(np.diff(series["t"].to_numpy(dtype=float)) <= 0):
        raise RunFileError(f"{folder / 'timeseries.csv'}: t is not increasing")
    prof_path = folder / "profiles.csv"
    profiles = read_table(prof_path, PROFILE_COLUMNS) if prof_path.exists() else None
    return RunFiles(folder, summary, series, profiles)
