"""LAMMPS's own strip profile (``compute chunk/atom bin/1d`` + ``fix ave/chunk``) as a check.

The DEM writes ``chunks.dat`` (columns ``Chunk Coord1 Ncount density/number density/mass vx
vy``, ``norm all``, one block per dump window). LAMMPS credits each disk wholly to the bin of
its centre and averages ``vx`` per disk (number weighted). :func:`chunk_check` puts, strip by
strip, LAMMPS's numbers next to ours computed the same way (centre binned, number weighted:
these must agree to the file's printed precision) and next to our partial-area values (these
differ by the weighting, by a small amount in the bulk).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.readers import read_text_checked

from .strips import strip_gather, strip_sums


def read_ave_chunk(path: str | Path) -> dict[int, pd.DataFrame]:
    """All blocks of a ``fix ave/chunk`` file, keyed by timestep; columns from its header."""
    path = Path(path)
    lines = read_text_checked(path, "fix ave/chunk file").splitlines()
    header = [ln for ln in lines if ln.startswith("#")]
    if len(header) < 3:
        raise ValueError(f"{path}: not a fix ave/chunk file (needs its three '#' header lines)")
    names = header[2].lstrip("#").split()
    body = [ln.split() for ln in lines if ln.strip() and not ln.startswith("#")]
    blocks: dict[int, pd.DataFrame] = {}
    k = 0
    while k < len(body):
        if len(body[k]) != 3:
            raise ValueError(f"{path}: expected a 'timestep n_chunks total' line, got {body[k]}")
        step, n_chunks = int(body[k][0]), int(body[k][1])
        rows = body[k + 1 : k + 1 + n_chunks]
        if len(rows) != n_chunks or any(len(r) != len(names) for r in rows):
            raise ValueError(f"{path}: block at step {step} is truncated or malformed")
        blocks[step] = pd.DataFrame(np.array(rows, dtype=float), columns=names)
        k += 1 + n_chunks
    if not blocks:
        raise ValueError(f"{path}: no data blocks")
    return blocks


def centre_binned_number_profile(
    y: np.ndarray, radius: np.ndarray, vx: np.ndarray, box_length: float, n_strips: int,
    rho_p: float = 1.0,
) -> pd.DataFrame:
    """What ``bin/1d`` + ``ave/chunk norm all`` computes: count, mass density, per-disk vx."""
    y = np.asarray(y, dtype=float)
    n_snap = y.shape[0] if y.ndim > 1 else 1
    y = y.ravel()
    radius = np.broadcast_to(np.asarray(radius, dtype=float), (n_snap, y.size // n_snap)).ravel()
    first = np.floor(y).astype(np.intp)  # strips of thickness 1 from y = 0
    gather = strip_gather(first, np.ones((y.size, 1)), n_strips)
    count = strip_sums(gather, np.ones(y.size))
    mass = strip_sums(gather, rho_p * math.pi * radius * radius)
    vsum = strip_sums(gather, np.asarray(vx, dtype=float).ravel())
    safe = np.where(count > 0, count, 1.0)
    return pd.DataFrame({
        "n_disks_centre": count / n_snap,
        "density_mass_centre": mass / (n_snap * box_length),
        "vx_centre_number": np.where(count > 0, vsum / safe, 0.0),
    })  # fmt: skip


def chunk_check(
    block: pd.DataFrame, ours_partial: pd.DataFrame, ours_centre: pd.DataFrame
) -> pd.DataFrame:
    """Strip-by-strip comparison table for one window (strips present in both)."""
    n = min(len(block), len(ours_partial))
    lam = block.iloc[:n]
    return pd.DataFrame({
        "strip": np.arange(n),
        "y_mid": ours_partial["y_mid"].to_numpy()[:n],
        "n_disks_lammps": lam["Ncount"].to_numpy(),
        "n_disks_centre": ours_centre["n_disks_centre"].to_numpy()[:n],
        "density_mass_lammps": lam["density/mass"].to_numpy(),
        "density_mass_centre": ours_centre["density_mass_centre"].to_numpy()[:n],
        "phi_partial": ours_partial["phi"].to_numpy()[:n],
        "vx_lammps": lam["vx"].to_numpy(),
        "vx_centre_number": ours_centre["vx_centre_number"].to_numpy()[:n],
        "vx_partial": ours_partial["vx"].to_numpy()[:n],
    })  # fmt: skip
