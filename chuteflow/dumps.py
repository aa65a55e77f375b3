"""Fast reader for LAMMPS ``dump custom`` text files (plain or ``.gz``).

The header of every snapshot is checked (timestep, optional time, atom count, box, column
names); the atom lines of all snapshots are parsed in one vectorised call (pandas' C parser),
so there is no per-line Python. A truncated or corrupt file raises :class:`DumpError` naming
the file and the snapshot, before anything is written downstream.
"""

from __future__ import annotations

import gzip
import io
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

_TIMESTEP = b"ITEM: TIMESTEP"

#: Columns every analysed dump must carry (data contract, lammps_inputs/OUTPUTS.md).
REQUIRED_COLUMNS = ("id", "type", "radius", "x", "y", "vx", "vy")
#: Per-atom virial (contact) stress columns, pressure x area units in 2D.
STRESS_COLUMNS = ("sxx", "syy", "sxy")


class DumpError(ValueError):
    """A dump file is missing, truncated, corrupt or lacks required columns."""


@dataclass(frozen=True)
class DumpWindow:
    """All snapshots of one dump file.

    ``data`` has shape ``(n_snapshots, n_atoms, n_columns)``; ``columns`` names the last axis.
    ``times`` is the ``ITEM: TIME`` value per snapshot or None when the dump has no time.
    ``box`` is ``(n_snapshots, 2, 2)``: ``[[xlo, xhi], [ylo, yhi]]``.
    """

    path: Path
    timesteps: np.ndarray
    times: np.ndarray | None
    box: np.ndarray
    columns: tuple[str, ...]
    data: np.ndarray

    @property
    def n_snapshots(self) -> int:
        return int(self.data.shape[0])

    @property
    def n_atoms(self) -> int:
        return int(self.data.shape[1])

    def column(self, name: str) -> np.ndarray:
        """``(n_snapshots, n_atoms)`` view of one column."""
        try:
            k = self.columns.index(name)
        except ValueError:
            raise DumpError(
                f"{self.path}: no column {name!r}; the dump has {', '.join(self.columns)}"
            ) from None
        return self.data[:, :, k]

    def has(self, name: str) -> bool:
        return name in self.columns

    def box_length_x(self) -> float:
        """Periodic x extent L (checked constant over the window)."""
        lx = self.box[:, 0, 1] - self.box[:, 0, 0]
        if not np.allclose(lx, lx[0], rtol=1e-12, atol=0):
            raise DumpError(f"{self.path}: box x extent changes within the window: {lx.min()}..")
        return float(lx[0])


def _read_bytes(path: Path) -> bytes:
    if not path.exists():
        raise DumpError(f"dump file not found: {path}")
    try:
        if path.suffix == ".gz":
            with gzip.open(path, "rb") as handle:
                return handle.read()
        return path.read_bytes()
    except (EOFError, OSError, zlib.error) as exc:
        raise DumpError(f"{path}: cannot read (truncated or corrupt gzip?): {exc}") from exc


def _header_value(lines: list[bytes], item: bytes, path: Path, snap: int) -> list[bytes]:
    for k, line in enumerate(lines):
        if line.startswith(item):
            return lines[k:]
    raise DumpError(f"{path}: snapshot {snap}: header lacks '{item.decode()}'")


def _preamble_time(preamble: bytes, path: Path, snap: int) -> float | None:
    """LAMMPS writes ``ITEM: UNITS`` / ``ITEM: TIME`` *before* ``ITEM: TIMESTEP``."""
    lines = preamble.strip().split(b"\n") if preamble.strip() else []
    time = None
    for k, line in enumerate(lines):
        if line.startswith(b"ITEM: TIME"):
            try:
                time = float(lines[k + 1])
            except (IndexError, ValueError) as exc:
                raise DumpError(f"{path}: snapshot {snap}: corrupt ITEM: TIME ({exc})") from exc
        elif line.startswith(b"ITEM:") or (k > 0 and lines[k - 1].startswith(b"ITEM:")):
            continue
        else:
            raise DumpError(f"{path}: snapshot {snap}: unexpected text before ITEM: TIMESTEP")
    return time


def _parse_header(header: bytes, path: Path, snap: int) -> tuple[int, float | None, int, list]:
    """Return (timestep, time or None, n_atoms, [box lines, columns])."""
    lines = header.split(b"\n")
    try:
        timestep = int(lines[1])
        rest = lines[2:]
        time = None
        if rest and rest[0].startswith(b"ITEM: TIME"):
            time = float(rest[1])
            rest = rest[2:]
        rest = _header_value(rest, b"ITEM: NUMBER OF ATOMS", path, snap)
        n_atoms = int(rest[1])
        rest = _header_value(rest, b"ITEM: BOX BOUNDS", path, snap)
        box = [[float(v) for v in rest[k].split()[:2]] for k in (1, 2)]
        rest = _header_value(rest, b"ITEM: ATOMS", path, snap)
        columns = rest[0].split()[2:]
    except (IndexError, ValueError) as exc:
        raise DumpError(f"{path}: snapshot {snap}: corrupt or truncated header ({exc})") from exc
    return timestep, time, n_atoms, [box, [c.decode() for c in columns]]


def _snapshot_starts(raw: bytes, path: Path) -> list[int]:
    """Offsets of every ``ITEM: TIMESTEP`` and the end of the file."""
    starts = []
    pos = raw.find(_TIMESTEP)
    if pos < 0:
        raise DumpError(f"{path}: empty window: no 'ITEM: TIMESTEP' found (0 snapshots)")
    while pos >= 0:
        starts.append(pos)
        pos = raw.find(_TIMESTEP, pos + len(_TIMESTEP))
    starts.append(len(raw))
    return starts


@dataclass
class _Snapshots:
    """The checked headers of every snapshot and their atom lines (still text)."""

    timesteps: list[int]
    times: list[float | None]
    boxes: list
    blocks: list[bytes]
    columns: list[str]
    n_atoms: int


def _split_snapshots(raw: bytes, path: Path, required: Sequence[str]) -> _Snapshots:
    """Every snapshot's header parsed and checked against the first (columns, atom count)
    and its atom lines counted; a truncated file is an error naming the snapshot."""
    starts = _snapshot_starts(raw, path)
    timesteps, times, boxes, blocks = [], [], [], []
    columns: list[str] | None = None
    n_atoms0 = -1
    preamble = raw[: starts[0]]
    for snap in range(len(starts) - 1):
        chunk = raw[starts[snap] : starts[snap + 1]]
        atoms_at = chunk.find(b"ITEM: ATOMS")
        if atoms_at < 0:
            raise DumpError(f"{path}: snapshot {snap}: truncated header (no 'ITEM: ATOMS')")
        line_end = chunk.find(b"\n", atoms_at)
        if line_end < 0:
            raise DumpError(f"{path}: snapshot {snap}: truncated after the 'ITEM: ATOMS' line")
        timestep, time, n_atoms, (box, cols) = _parse_header(chunk[:line_end], path, snap)
        if time is None:
            time = _preamble_time(preamble, path, snap)
        if columns is None:
            columns, n_atoms0 = cols, n_atoms
            missing = [c for c in required if c not in columns]
            if missing:
                raise DumpError(
                    f"{path}: missing column(s) {', '.join(missing)}; the dump has "
                    f"{' '.join(columns)} (need at least {' '.join(required)})"
                )
        elif cols != columns:
            raise DumpError(f"{path}: snapshot {snap} (step {timestep}): columns changed")
        if n_atoms != n_atoms0:
            raise DumpError(
                f"{path}: snapshot {snap} (step {timestep}): {n_atoms} atoms, first snapshot "
                f"had {n_atoms0} (atoms lost?)"
            )
        block = chunk[line_end + 1 :]
        next_item = block.find(b"ITEM:")  # the next snapshot's ITEM: TIME / UNITS lines
        preamble = b""
        if next_item >= 0:
            block, preamble = block[:next_item], block[next_item:]
        n_lines = block.count(b"\n")
        if n_lines != n_atoms or (n_atoms and not block.endswith(b"\n")):
            raise DumpError(
                f"{path}: snapshot {snap} (step {timestep}) is truncated or corrupt: "
                f"{n_lines} complete atom line(s), header says {n_atoms}"
            )
        timesteps.append(timestep)
        times.append(time)
        boxes.append(box)
        blocks.append(block)
    if preamble.strip():
        raise DumpError(
            f"{path}: snapshot {len(blocks)} is truncated: header starts "
            f"({preamble.strip().splitlines()[0].decode(errors='replace')}) but no ITEM: TIMESTEP"
        )
    assert columns is not None
    return _Snapshots(timesteps, times, boxes, blocks, columns, n_atoms0)


def _atom_table(blocks: list[bytes], path: Path, n_atoms: int, n_col: int) -> np.ndarray:
    """The atom lines of all snapshots parsed in one call, ``(n_snap * n_atoms, n_col)``."""
    n_snap = len(blocks)
    try:
        table = pd.read_csv(
            io.BytesIO(b"".join(blocks)), sep=r"\s+", header=None, engine="c", dtype=np.float64
        ).to_numpy()
    except (ValueError, pd.errors.ParserError) as exc:
        raise DumpError(f"{path}: corrupt atom data ({exc})") from exc
    if table.shape != (n_snap * n_atoms, n_col) or not np.isfinite(table).all():
        bad_rows = np.nonzero(~np.isfinite(table).all(axis=1))[0] if table.ndim == 2 else [0]
        snap = int(bad_rows[0] // n_atoms) if len(bad_rows) else -1
        raise DumpError(
            f"{path}: corrupt atom data near snapshot {snap}: parsed shape {table.shape}, "
            f"expected ({n_snap * n_atoms}, {n_col}) finite numbers"
        )
    return table


def read_dump(
    path: str | Path,
    required: Sequence[str] = REQUIRED_COLUMNS,
    expected_snapshots: int | None = None,
    expected_atoms: int | None = None,
) -> DumpWindow:
    """Read every snapshot of a LAMMPS text dump; validate header, columns, completeness and
    the contract (ids unique and sorted, every atom inside the box).

    ``required`` columns must all be present (error lists the missing ones and what the file
    has). ``expected_snapshots`` (e.g. 60 for one profile window) makes a short file an error,
    ``expected_atoms`` (the bed's) a snapshot with atoms lost or added.
    """
    path = Path(path)
    snaps = _split_snapshots(_read_bytes(path), path, required)
    n_snap, n_atoms, n_col = len(snaps.blocks), snaps.n_atoms, len(snaps.columns)
    if expected_snapshots is not None and n_snap != expected_snapshots:
        raise DumpError(
            f"{path}: {n_snap} snapshot(s), expected {expected_snapshots} (incomplete window)"
        )
    if n_atoms == 0:
        raise DumpError(f"{path}: empty window: snapshots hold 0 atoms")
    if expected_atoms is not None and n_atoms != expected_atoms:
        raise DumpError(f"{path}: {n_atoms} atoms in every snapshot, the bed has "
                        f"{expected_atoms} (atoms lost or added?)")
    table = _atom_table(snaps.blocks, path, n_atoms, n_col)
    have_time = all(t is not None for t in snaps.times)
    window = DumpWindow(
        path=path,
        timesteps=np.asarray(snaps.timesteps, dtype=np.int64),
        times=np.asarray(snaps.times, dtype=float) if have_time else None,
        box=np.asarray(snaps.boxes, dtype=float),
        columns=tuple(snaps.columns),
        data=table.reshape(n_snap, n_atoms, n_col),
    )
    _check_contract(window)
    return window


def _first_bad(bad: np.ndarray, window: DumpWindow) -> tuple[int, int, str]:
    """(snapshot, atom row within it, 'step N') of the first True of ``bad`` (S, N)."""
    snap, row = (int(k) for k in np.argwhere(bad)[0])
    return snap, row, f"step {int(window.timesteps[snap])}"


def _check_contract(window: DumpWindow) -> None:
    """The dump contract (lammps_inputs/OUTPUTS.md): atom ids unique and sorted in every
    snapshot (``dump_modify sort id``), every atom inside the box, allowing one disk diameter
    for a periodic image not yet wrapped and a disk past a shrink-wrapped face between
    re-neighbourings. A refusal names the file, the snapshot and the first bad atom row."""
    path = window.path
    if window.has("id"):
        ids = window.column("id")
        unsorted = np.diff(ids, axis=1) <= 0
        if unsorted.any():
            snap, row, step = _first_bad(unsorted, window)
            what = "repeats" if ids[snap, row + 1] == ids[snap, row] else "is out of order"
            raise DumpError(f"{path}: snapshot {snap} ({step}), atom row {row + 2}: id "
                            f"{ids[snap, row + 1]:.0f} {what} (after id {ids[snap, row]:.0f}); "
                            "ids must be unique and sorted (dump_modify sort id)")
    slack = 2.0 * float(window.column("radius").max()) if window.has("radius") else 0.0
    for axis, name in enumerate(("x", "y")):
        if not window.has(name):
            continue
        values = window.column(name)
        lo = window.box[:, axis, 0][:, None] - slack
        hi = window.box[:, axis, 1][:, None] + slack
        outside = (values < lo) | (values > hi)
        if outside.any():
            snap, row, step = _first_bad(outside, window)
            box = window.box[snap, axis]
            raise DumpError(f"{path}: snapshot {snap} ({step}), atom row {row + 1}: {name} = "
                            f"{values[snap, row]:.6g} is outside the box [{box[0]:.6g}, "
                            f"{box[1]:.6g}] (by more than one diameter, {slack:.3g})")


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


def write_dump(
    path: str | Path,
    timesteps: Sequence[int],
    times: Sequence[float] | None,
    box: Sequence[Sequence[float]],
    columns: Sequence[str],
    data: np.ndarray,
) -> Path:
    """Write snapshots ``data[s, atom, column]`` in LAMMPS ``dump custom`` text layout.

    Used for synthetic test/benchmark input in the contract format; ``.gz`` suffix gzips.
    """
    path = Path(path)
    data = np.asarray(data, dtype=float)
    out = io.StringIO()
    (xlo, xhi), (ylo, yhi) = box
    int_cols = {k for k, c in enumerate(columns) if c in ("id", "type")}
    fmt = " ".join("%d" if k in int_cols else "%.9g" for k in range(len(columns)))
    for s, step in enumerate(timesteps):
        out.write(f"ITEM: TIMESTEP\n{int(step)}\n")
        if times is not None:
            out.write(f"ITEM: TIME\n{times[s]:.10g}\n")
        out.write(f"ITEM: NUMBER OF ATOMS\n{data.shape[1]}\n")
        out.write(f"ITEM: BOX BOUNDS pp ff pp\n{xlo} {xhi}\n{ylo} {yhi}\n-0.5 0.5\n")
        out.write("ITEM: ATOMS " + " ".join(columns) + "\n")
        np.savetxt(out, data[s], fmt=fmt)
    text = out.getvalue().encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".gz":
        text = gzip.compress(text, compresslevel=1)
    path.write_bytes(text)
    return path
