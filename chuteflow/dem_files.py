"""The DEM's output folders (lammps_inputs/OUTPUTS.md): a settled bed and a chute case, each
with its one record type and reader, which the runner itself, the analysis, compare and
reproduce use. It lives here, beneath them all, because the analysis may not depend on the
runner: ``lammps_inputs`` writes the folders, through these names.

* a bed (``settle``): run.json (kind settle), bed.restart, bed.dump (the settled packing);
* a chute case (``chute``): run.json (kind chute: theta, e_n, t_final, report times, the
  dump windows), series.dat, density_series.dat, dumps/window_t<T>.lammpstrj[.gz].

A problem is a :class:`DemFolderError` (a ValueError) naming the file.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

from .dumps import Snapshot, read_last_snapshot
from .readers import first_number

RUN_INFO = "run.json"
SERIES = "series.dat"
DENSITY_SERIES = "density_series.dat"
BED_DUMP = "bed.dump"
DUMP_FOLDER = "dumps"
_WINDOW = re.compile(r"^window_t(?P<t>[0-9.eE+-]+)\.lammpstrj(\.gz)?$")


class DemFolderError(ValueError):
    """A DEM output folder, or its run.json, is missing or not what the runner writes."""


def window_name(report_time: float) -> str:
    """The dump window of a report time, as the runner names it (inside the case folder)."""
    return f"{DUMP_FOLDER}/window_t{report_time:g}.lammpstrj"


def read_run_info(folder: str | Path, kind: str | None = None) -> dict:
    """The run.json of a settle or chute output folder (of ``kind``, if given)."""
    folder = Path(folder)
    what = f"{kind} output" if kind else "settle/chute output"
    if not folder.exists():
        raise DemFolderError(f"{folder} not found")
    if not folder.is_dir():
        raise DemFolderError(f"{folder} is not a folder (a {what} folder is expected)")
    path = folder / RUN_INFO
    if not path.is_file():
        raise DemFolderError(f"{path}: file not found (is {folder} a finished {what}?)")
    try:
        info = json.loads(path.read_text())
    except UnicodeDecodeError:
        raise DemFolderError(f"{path}: not a text file (binary?)") from None
    except json.JSONDecodeError as exc:
        raise DemFolderError(f"{path}: not valid JSON ({exc})") from None
    except OSError as err:
        raise DemFolderError(f"{path}: cannot be read: {err.strerror}") from None
    if not isinstance(info, dict):
        raise DemFolderError(f"{path}: holds a JSON {type(info).__name__}, not a mapping")
    if kind is not None and info.get("kind") != kind:
        raise DemFolderError(f"{folder} is not a {what} folder: {path} has kind = "
                             f"{info.get('kind')!r}")
    return info


@dataclass(frozen=True)
class ChuteCase:
    """A chute case folder: its run.json, and the files named in it."""

    folder: Path
    info: dict

    @property
    def where(self) -> str:
        return str(self.folder / RUN_INFO)

    @property
    def series(self) -> Path:
        """series.dat, the dense global time series (chuteflow.observables)."""
        return self.folder / SERIES

    def number(self, *keys: str) -> float:
        """A required number of run.json (the first of ``keys`` it has)."""
        value = first_number(self.info, keys, self.where)
        if value is None:
            raise DemFolderError(f"{self.where}: missing key {' or '.join(keys)}")
        return value

    @property
    def theta(self) -> float:
        return self.number("theta", "theta_deg")

    @property
    def e_n(self) -> float:
        return self.number("e_n")

    @property
    def t_final(self) -> float:
        return self.number("t_final")

    @property
    def report_times(self) -> list[float]:
        try:
            return [float(t) for t in self.info.get("report_times") or []]
        except (TypeError, ValueError):
            raise DemFolderError(f"{self.where}: report_times must be a list of numbers") from None

    def listed_windows(self) -> dict[float, str] | None:
        """{T: path inside the folder} of the dump windows run.json lists (``dumps``, else
        one per ``report_times``), or None if it lists none."""
        dumps, times = self.info.get("dumps"), self.info.get("report_times")
        try:
            if isinstance(dumps, dict) and dumps:
                return {float(t): str(rel) for t, rel in dumps.items()}
            if isinstance(times, list) and times:
                return {float(t): window_name(float(t)) for t in times}
        except (TypeError, ValueError):
            raise DemFolderError(f"{self.where}: 'dumps' / 'report_times' must hold numbers "
                                 "(times)") from None
        if dumps not in (None, {}) or times not in (None, []):
            raise DemFolderError(f"{self.where}: 'dumps' must be a mapping and 'report_times' "
                                 "a list")
        return None

    def windows(self) -> list[tuple[float, Path]]:
        """Every dump window of the folder, sorted by report time. When run.json lists them,
        the folder must hold exactly those: a listed window that is missing, or a window on
        disk run.json does not list, is an error."""
        folder = self.folder / DUMP_FOLDER
        found: dict[float, Path] = {}
        if folder.is_dir():
            for path in sorted(folder.iterdir()):
                match = _WINDOW.match(path.name)
                if match:
                    t = float(match["t"])
                    if t in found:
                        raise DemFolderError(f"{folder}: two dump files for t = {t:g}: "
                                             f"{found[t].name}, {path.name}")
                    found[t] = path
        listed = self.listed_windows()
        if listed is not None:
            missing = [f"t = {t:g} ({rel})" for t, rel in sorted(listed.items())
                       if t not in found]
            if missing:
                raise FileNotFoundError(f"{self.where} lists dump window(s) missing from "
                                        f"{folder}: {', '.join(missing)}")
            extra = sorted(t for t in found if t not in listed)
            if extra:
                raise DemFolderError(f"{folder}: window(s) t = "
                                     f"{', '.join(f'{t:g}' for t in extra)} not listed in "
                                     f"{self.where} (from another run?)")
        if not found:
            raise FileNotFoundError(f"{folder}: no window_t<T>.lammpstrj[.gz] dump files")
        return sorted(found.items())

    def bed_folder(self) -> Path:
        """The bed the case was tilted from (run.json ``bed``; beside the case if moved)."""
        if not self.info.get("bed"):
            raise DemFolderError(f"{self.where}: no 'bed' key")
        bed = Path(str(self.info["bed"]))
        candidates = [bed] if bed.is_absolute() else [bed, self.folder.parent / bed.name]
        for folder in candidates:
            if (folder / RUN_INFO).is_file():
                return folder
        raise FileNotFoundError(f"bed run.json not found (tried "
                                f"{', '.join(str(c / RUN_INFO) for c in candidates)})")


def read_chute(folder: str | Path, missing_ok: bool = False) -> ChuteCase:
    """The chute case in ``folder``. ``missing_ok``: a folder without run.json gives an
    empty record (a hand-made case whose knobs come from elsewhere)."""
    folder = Path(folder)
    if missing_ok and not (folder / RUN_INFO).exists():
        return ChuteCase(folder, {})
    info = read_run_info(folder)
    if info.get("kind", "chute") != "chute":  # a hand-written run.json may leave kind out
        raise DemFolderError(f"{folder / RUN_INFO}: kind = {info['kind']!r}, expected a chute "
                             "case (not the bed)")
    return ChuteCase(folder, info)


@dataclass(frozen=True)
class Bed:
    """A settled bed folder: its run.json and bed.dump."""

    folder: Path
    info: dict

    @property
    def dump(self) -> Path:
        return self.folder / BED_DUMP

    def snapshot(self) -> Snapshot:
        """The settled bed (t = 0 of every chute run): the last snapshot of bed.dump, its
        time set to 0."""
        snap = read_last_snapshot(self.dump)
        return Snapshot(snap.source, 0.0, snap.x, snap.y, snap.radius, snap.kind, snap.box)

    @property
    def settled_height(self) -> float:
        """The free surface of the settled packing, run.json ``settled.h_max`` (max of y + r
        of the flowing disks at rest)."""
        path = self.folder / RUN_INFO
        settled = self.info.get("settled")
        try:
            value = float(settled["h_max"])
        except (KeyError, TypeError, ValueError):
            raise DemFolderError(f"{path}: no number settled.h_max (the settled bed's free "
                                 "surface)") from None
        if not (math.isfinite(value) and value > 0):
            raise DemFolderError(f"{path}: settled.h_max = {value} must be a positive number")
        return value


def read_bed(folder: str | Path) -> Bed:
    """The settled bed in ``folder``."""
    info = read_run_info(folder)
    if info.get("kind", "settle") != "settle":  # a hand-written run.json may leave kind out
        raise DemFolderError(f"{Path(folder) / RUN_INFO}: kind = {info['kind']!r}, expected a "
                             "settled bed")
    return Bed(Path(folder), info)
