"""Files between LAMMPS, LIGGGHTS and the output contract (``lammps_inputs/OUTPUTS.md``).

* :func:`write_liggghts_data`: a LAMMPS ``write_data`` file of a settled bed -> a data file that
  LIGGGHTS 3.8 reads with ``read_data`` (atom style sphere, disk masses kept exactly).
* ``finish_*``: LIGGGHTS's raw outputs -> the contract's files, byte-for-byte in the formats the
  LAMMPS decks write, so that the analysis needs no engine-specific code: the dumps get
  ``ITEM: TIME`` (no ``dump_modify time`` in 3.8) and the contract's stress column names
  (``engines.LIGGGHTS_DUMP_COLUMNS``); ``fix print`` rows become series.dat (%.10g);
  ``fix ave/spatial`` blocks become the ``fix ave/chunk`` blocks of density_series.dat and
  chunks.dat.  Every raw file is removed once converted.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from chuteflow.atomic_io import write_text_atomic
from chuteflow.observables import SERIES_COLUMNS, SERIES_HEADER
from chuteflow.readers import read_text_checked

N_SERIES_COLUMNS = len(SERIES_COLUMNS)


class ConversionError(ValueError):
    """A file to convert is not what the deck that wrote it writes."""


# --- LAMMPS bed -> LIGGGHTS data file ---------------------------------------------------------

@dataclass(frozen=True)
class BedAtoms:
    """The atoms of a LAMMPS data file (atom style sphere), in file order."""

    box: np.ndarray  # (3, 2) lo, hi of x, y, z
    n_types: int
    atoms: np.ndarray  # (N, 10): id type diameter density x y z ix iy iz
    velocities: np.ndarray  # (N, 7): id vx vy vz wx wy wz


def _sections(lines: list[str]) -> dict[str, list[list[str]]]:
    names = {"Atoms", "Velocities", "Masses", "Pair Coeffs"}
    out: dict[str, list[list[str]]] = {"header": []}
    current = "header"
    for line in lines[1:]:
        text = line.split("#")[0].strip()
        if not text:
            continue
        if text in names:
            current = text
            out[current] = []
            continue
        out[current].append(text.split())
    return out


def read_lammps_data(path: Path) -> BedAtoms:
    """Parse the data file that export_bed.in writes (``write_data``, atom style sphere)."""
    lines = read_text_checked(path, "LAMMPS data file").splitlines()
    sec = _sections(lines)
    box = np.zeros((3, 2))
    n_atoms = n_types = -1
    for words in sec["header"]:
        if words[-1] == "atoms":
            n_atoms = int(words[0])
        elif words[-2:] == ["atom", "types"]:
            n_types = int(words[0])
        elif len(words) == 4 and words[2] in ("xlo", "ylo", "zlo"):
            box["xyz".index(words[2][0])] = float(words[0]), float(words[1])
    if "Atoms" not in sec or "Velocities" not in sec or n_atoms < 0:
        raise ConversionError(f"{path}: not a write_data file with Atoms and Velocities")
    atoms = np.array(sec["Atoms"], dtype=float)
    vel = np.array(sec["Velocities"], dtype=float)
    if atoms.shape != (n_atoms, 10) or vel.shape != (n_atoms, 7):
        raise ConversionError(
            f"{path}: expected {n_atoms} atoms of style sphere (id type diameter density x y z "
            f"ix iy iz) and their velocities, got arrays {atoms.shape} and {vel.shape}")
    return BedAtoms(box=box, n_types=n_types, atoms=atoms, velocities=vel)


def disk_masses(atoms: np.ndarray) -> np.ndarray:
    """The masses LAMMPS had: its write_data divides by the sphere volume 4/3 pi r^3 even in
    2D (22 Jul 2025); a 2D-aware version would divide by pi r^2.  Both are accepted."""
    radius, density = atoms[:, 2] / 2.0, atoms[:, 3]
    return density * 4.0 / 3.0 * math.pi * radius**3, density * math.pi * radius**2


def write_liggghts_data(lammps_data: Path, out: Path, rho_p: float) -> BedAtoms:
    """Write ``out``, the LIGGGHTS data file of the bed in ``lammps_data``.

    LIGGGHTS sets a 2D sphere's mass to ``pi r^2 density``, so every atom gets density
    ``rho_p``; refused unless that reproduces LAMMPS's masses to 1e-12.
    """
    bed = read_lammps_data(lammps_data)
    mass_3d_convention, mass_2d_convention = disk_masses(bed.atoms)
    wanted = rho_p * math.pi * (bed.atoms[:, 2] / 2.0) ** 2
    if not (np.allclose(mass_3d_convention, wanted, rtol=1e-12, atol=0)
            or np.allclose(mass_2d_convention, wanted, rtol=1e-12, atol=0)):
        raise ConversionError(f"{lammps_data}: the masses are not rho_p pi r^2 with rho_p = "
                              f"{rho_p}; is it a bed of lammps_inputs/settle.in?")
    lines = [f"LIGGGHTS data file of the LAMMPS bed {lammps_data.name} (liggghts_io.py)", "",
             f"{len(bed.atoms)} atoms", f"{bed.n_types} atom types", ""]
    for k, axis in enumerate("xyz"):
        lines.append(f"{float(bed.box[k, 0])!r} {float(bed.box[k, 1])!r} {axis}lo {axis}hi")
    lines += ["", "Atoms", ""]
    for row in bed.atoms:
        ids = int(row[0]), int(row[1])
        floats = " ".join(repr(float(v)) for v in (row[2], rho_p, row[4], row[5], row[6]))
        images = " ".join(str(int(v)) for v in row[7:10])
        lines.append(f"{ids[0]} {ids[1]} {floats} {images}")
    lines += ["", "Velocities", ""]
    for row in bed.velocities:
        lines.append(f"{int(row[0])} " + " ".join(repr(float(v)) for v in row[1:]))
    write_text_atomic(out, "\n".join(lines) + "\n")
    return bed


# --- dumps ------------------------------------------------------------------------------------

def finish_dump(path: Path, dt: float, columns: Mapping[str, str]) -> int:
    """Give every snapshot of a LIGGGHTS text dump ``ITEM: TIME`` (step * dt, before
    ``ITEM: TIMESTEP`` as LAMMPS writes it), rename the ``columns`` of ``ITEM: ATOMS`` and strip
    the trailing blanks of LIGGGHTS's lines.  Returns the number of snapshots."""
    lines = read_text_checked(path, "dump").splitlines()
    out: list[str] = []
    n_snap = 0
    k = 0
    while k < len(lines):
        line = lines[k].rstrip()
        if line == "ITEM: TIMESTEP":
            try:
                step = int(lines[k + 1])
            except (IndexError, ValueError) as exc:
                raise ConversionError(f"{path}: corrupt ITEM: TIMESTEP ({exc})") from None
            out += ["ITEM: TIME", f"{step * dt:.16g}", line, str(step)]
            n_snap += 1
            k += 2
            continue
        if line.startswith("ITEM: ATOMS "):
            names = line.split()[2:]
            line = "ITEM: ATOMS " + " ".join(columns.get(c, c) for c in names)
        out.append(line)
        k += 1
    write_text_atomic(path, "\n".join(out) + "\n")
    return n_snap


# --- series -----------------------------------------------------------------------------------

def _series_rows(path: Path) -> list[list[str]]:
    rows = [line.split() for line in read_text_checked(path, "series").splitlines()
            if line.strip() and not line.startswith("#")]
    bad = [r for r in rows if len(r) != N_SERIES_COLUMNS]
    if bad:
        raise ConversionError(f"{path}: a row has {len(bad[0])} values, not {N_SERIES_COLUMNS}")
    return rows


def finish_series(folder: Path, out_name: str = "series.dat") -> Path:
    """``series0.raw`` (the t = 0 row) + ``series.raw`` (fix print) -> series.dat in the
    format of LAMMPS's fix ave/time: the header, an empty line, ``step`` then ``%.10g``."""
    raw0, raw = folder / "series0.raw", folder / "series.raw"
    rows = _series_rows(raw0) + _series_rows(raw)
    text = [SERIES_HEADER, ""]
    for row in rows:
        text.append(str(int(float(row[0]))) + "".join(f" {float(v):.10g}" for v in row[1:]))
    path = write_text_atomic(folder / out_name, "\n".join(text) + "\n")
    raw0.unlink()
    raw.unlink()
    return path


# --- fix ave/spatial -> fix ave/chunk blocks ----------------------------------------------------

@dataclass(frozen=True)
class SpatialBlock:
    """One output of LIGGGHTS's fix ave/spatial (1d bins): columns Bin Coord Ncount values..."""

    step: int
    rows: np.ndarray  # (n_bins, 3 + n_values)


def read_ave_spatial(path: Path, n_values: int) -> list[SpatialBlock]:
    """Blocks ``<step> <n_bins>`` then ``<bin> <coord> <count> <values...>`` per bin."""
    body = [line.split() for line in read_text_checked(path, "ave/spatial file").splitlines()
            if line.strip() and not line.startswith("#")]
    blocks, k = [], 0
    while k < len(body):
        head = body[k]
        if len(head) != 2:
            raise ConversionError(f"{path}: expected a '<step> <bins>' line, got {head}")
        n_bins = int(head[1])
        rows = body[k + 1 : k + 1 + n_bins]
        if len(rows) != n_bins or any(len(r) != 3 + n_values for r in rows):
            raise ConversionError(f"{path}: block of step {head[0]} is truncated or malformed")
        blocks.append(SpatialBlock(int(head[0]), np.array(rows, dtype=float).reshape(n_bins, -1)))
        k += 1 + n_bins
    return blocks


def _num(value: float) -> str:
    return f"{value:.8g}"


def finish_density_series(folder: Path, density_ymax: float,
                          out_name: str = "density_series.dat") -> Path:
    """density_series.raw -> density_series.dat as ../density_series.in writes it: occupied
    bins with centre in (0, density_ymax) only (``compress yes``, ``bound``/``discard``), rows
    ``Chunk OrigID Coord1 Ncount density/mass``, block line ``<step> <bins> <disks binned>``."""
    raw = folder / "density_series.raw"
    text = ["# Chunk-averaged data for fix density_series and group flow "
            "(LIGGGHTS fix ave/spatial, converted)",
            "# Timestep Number-of-chunks Total-count",
            "# Chunk OrigID Coord1 Ncount density/mass"]
    for block in read_ave_spatial(raw, n_values=1):
        coord, count, phi = block.rows[:, 1], block.rows[:, 2], block.rows[:, 3]
        keep = (coord > 0) & (coord < density_ymax) & (count > 0)
        text.append(f"{block.step} {int(keep.sum())} {_num(float(count[keep].sum()))}")
        for chunk, (y, n, p) in enumerate(zip(coord[keep], count[keep], phi[keep],
                                              strict=True), start=1):
            text.append(f"  {chunk} {int(math.floor(y)) + 1} {_num(y)} {_num(n)} {_num(p)}")
    path = write_text_atomic(folder / out_name, "\n".join(text) + "\n")
    raw.unlink()
    return path


def finish_chunks(folder: Path, names: Iterable[str], chunk_dy: float, chunk_ymax: float,
                  out_name: str = "chunks.dat") -> Path:
    """chunks_t<T>.raw (one fix ave/spatial block per window) -> chunks.dat as ../chunks.in
    and ../chunks_window.in write it: the bins from y = 0 up to chunk_ymax, empty ones (above
    the box) as zeros, rows ``Chunk Coord1 Ncount density/number density/mass vx vy``."""
    n_bins = int(round(chunk_ymax / chunk_dy))
    text = ["# Chunk-averaged data for fix profile and group flow "
            "(LIGGGHTS fix ave/spatial, converted)",
            "# Timestep Number-of-chunks Total-count",
            "# Chunk Coord1 Ncount density/number density/mass vx vy"]
    raws = [folder / f"chunks_t{name}.raw" for name in names]
    for raw in raws:
        blocks = read_ave_spatial(raw, n_values=4)
        if len(blocks) != 1:
            raise ConversionError(f"{raw}: {len(blocks)} blocks instead of one per window")
        rows = blocks[0].rows
        table = np.zeros((n_bins, 6))
        table[:, 0] = (np.arange(n_bins) + 0.5) * chunk_dy
        index = np.floor(rows[:, 1] / chunk_dy).astype(int)
        inside = (rows[:, 1] > 0) & (index < n_bins)
        table[index[inside], 1:] = rows[inside, 2:]
        text.append(f"{blocks[0].step} {n_bins} {float(table[:, 1].sum())!r}")
        for chunk, row in enumerate(table, start=1):
            text.append(f"  {chunk} " + " ".join(f"{v:g}" for v in row))
    path = write_text_atomic(folder / out_name, "\n".join(text) + "\n")
    for raw in raws:
        raw.unlink()
    return path
