"""Readers of the DEM figures: analysed DEM cases (steady.csv and the tables beside it), one
snapshot of a dump window or of the settled bed, the settled bed's height. Every file is
checked (exists, parses, has the columns) before anything is drawn; a problem is a
ValueError or FileNotFoundError naming the file (the CLI: ``error: ...``, exit 2)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.readers import first_number, read_csv_checked, read_json_checked
from chuteflow.dumps import read_dump


@dataclass(frozen=True)
class DemCase:
    """One analysed DEM case: its angle, e_n, steady.csv row and the tables read beside it."""

    folder: Path
    theta: float
    e_n: float
    steady: pd.Series
    tables: dict[str, pd.DataFrame]

    @property
    def label(self) -> str:
        return f"{self.theta:g} deg"


def _steady_row(path: Path, columns: Sequence[str]) -> pd.Series:
    frame = read_csv_checked(path, ("theta_deg", "e_n", *columns))
    if len(frame) != 1:
        raise ValueError(f"{path}: expected one row (one case), got {len(frame)}")
    row = frame.iloc[0]
    for key in ("theta_deg", "e_n"):
        value = pd.to_numeric(row[key], errors="coerce")
        if not math.isfinite(value):
            raise ValueError(f"{path}: {key} = {row[key]!r} is not a number")
    return row


def read_cases(paths: Iterable[str | Path], steady: Sequence[str] = (),
               **tables: Sequence[str]) -> list[DemCase]:
    """The cases named by their steady.csv files (or analysis folders), sorted by e_n and
    angle; ``tables``: name -> columns of the CSVs read beside each steady.csv (e.g.
    ``timeseries=("t", "com_y")``). Two files of one (e_n, angle) are an error."""
    cases: dict[tuple[float, float], DemCase] = {}
    for path in map(Path, paths):
        if not path.exists():
            raise FileNotFoundError(f"{path}: not found (a steady.csv or an analysis folder)")
        folder = path if path.is_dir() else path.parent
        row = _steady_row(folder / "steady.csv", steady)
        theta, e_n = float(row["theta_deg"]), float(row["e_n"])
        if (e_n, theta) in cases:
            raise ValueError(f"{folder}: a second case of e_n = {e_n:g}, theta = {theta:g} deg "
                             f"(also {cases[(e_n, theta)].folder})")
        read = {name: read_csv_checked(folder / f"{name}.csv", columns)
                for name, columns in tables.items()}
        cases[(e_n, theta)] = DemCase(folder, theta, e_n, row, read)
    return [cases[key] for key in sorted(cases)]


def case_reader(steady: Sequence[str] = (), **tables: Sequence[str]
                ) -> Callable[[list[Path] | None], list[DemCase]]:
    """A ``Tables`` reader: :func:`read_cases` with these columns (no files: no cases)."""
    return lambda paths: read_cases(paths or (), steady, **tables)


def only_e_n(cases: Sequence[DemCase], e_n: float) -> list[DemCase]:
    """The cases, refused if one is of another e_n (the figure is for one e_n)."""
    other = [c for c in cases if abs(c.e_n - e_n) > 1e-9]
    if other:
        raise ValueError(f"{other[0].folder}: e_n = {other[0].e_n:g}, the figure is for "
                         f"e_n = {e_n:g} only")
    return list(cases)


def flag(row: pd.Series, name: str) -> bool:
    """A 0/1 column of steady.csv as a bool (absent: False)."""
    value = pd.to_numeric(row.get(name, 0), errors="coerce")
    return bool(value == 1)


def number(row: pd.Series, name: str) -> float | None:
    """A steady.csv value as a float; None for an empty cell (undefined, see its flag)."""
    value = pd.to_numeric(row.get(name), errors="coerce")
    return float(value) if value is not None and math.isfinite(value) else None


@dataclass(frozen=True)
class Snapshot:
    """The disks of one dump snapshot: type 2 = frozen base, type 1 = flowing."""

    source: Path
    time: float
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    kind: np.ndarray
    box: np.ndarray  # [[xlo, xhi], [ylo, yhi]]

    @property
    def n_base(self) -> int:
        return int(np.sum(self.kind == 2))


def read_last_snapshot(path: str | Path) -> Snapshot:
    """The last snapshot of a dump file (plain or .gz); its time from ``ITEM: TIME``."""
    window = read_dump(path, required=("type", "radius", "x", "y"))
    if window.times is None:
        raise ValueError(f"{path}: no 'ITEM: TIME' in the dump (the time of the snapshot)")
    last = window.n_snapshots - 1
    return Snapshot(Path(path), float(window.times[last]), window.column("x")[last].copy(),
                    window.column("y")[last].copy(), window.column("radius")[last].copy(),
                    window.column("type")[last].astype(int), window.box[last].copy())


def _window_file(folder: Path, t: float) -> str:
    """The dump window of report time t (plain or .gz) as the DEM names it."""
    name = f"dumps/window_t{t:g}.lammpstrj"
    return name + ".gz" if (folder / f"{name}.gz").is_file() else name


def case_dumps(case_dir: str | Path) -> dict[float, Path]:
    """Report time -> dump file of a DEM case folder, as its run.json lists them."""
    folder = Path(case_dir)
    info = read_json_checked(folder / "run.json")
    dumps = info.get("dumps")
    if dumps is None and isinstance(info.get("report_times"), list):
        dumps = {t: _window_file(folder, float(t)) for t in info["report_times"]}
    if not isinstance(dumps, dict) or not dumps:
        raise ValueError(f"{folder / 'run.json'}: no 'dumps' mapping (report time -> file) "
                         "and no 'report_times'")
    out = {}
    for key, name in dumps.items():
        path = folder / str(name)
        if not path.is_file():
            raise FileNotFoundError(f"{path}: dump window listed in run.json not found")
        out[float(key)] = path
    return dict(sorted(out.items()))


def case_angle(case_dir: str | Path) -> tuple[float, float]:
    """(theta_deg, e_n) of a DEM case folder from its run.json."""
    path = Path(case_dir) / "run.json"
    info = read_json_checked(path)
    theta = first_number(info, ("theta_deg", "theta"), str(path))
    e_n = first_number(info, ("e_n",), str(path))
    if theta is None or e_n is None:
        raise ValueError(f"{path}: needs the numbers 'theta' (or 'theta_deg') and 'e_n'")
    return theta, e_n


def bed_snapshot(bed_dir: str | Path) -> Snapshot:
    """The settled bed (t = 0 of every chute run): the last snapshot of ``bed.dump``, its
    time set to 0."""
    snap = read_last_snapshot(Path(bed_dir) / "bed.dump")
    return Snapshot(snap.source, 0.0, snap.x, snap.y, snap.radius, snap.kind, snap.box)


def settled_height(bed_dir: str | Path) -> float:
    """h_min of Fig. 18b: the free surface of the settled (packed) bed, ``settled.h_max`` of
    the bed's run.json."""
    path = Path(bed_dir) / "run.json"
    settled = read_json_checked(path).get("settled")
    try:
        value = float(settled["h_max"])
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{path}: needs 'settled: {{h_max: <number>}}'") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{path}: settled.h_max = {value} must be a positive number")
    return value
