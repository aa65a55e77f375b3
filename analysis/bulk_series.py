"""Dense h_bulk(t) from LAMMPS's solids-fraction profile every series_dt (density_series.dat).

The DEM writes, every 0.1 from t = 0, the centre-binned area fraction ``phi_k(t)`` of the
flowing disks in bins of thickness 1 d from the top of the base (``fix ave/chunk ...
density/mass`` with rho_p = 1: mass per bin area = area fraction; format in
lammps_inputs/OUTPUTS.md).  The mass-equivalent bulk height is the definition of layer.csv,

    h_bulk(t) = A / (L phi_bulk(t)),   phi_bulk(t) = mean of phi_k(t) over the bins whose
    centre lies in [0.2 h, 0.8 h],

with A the total flowing-disk area and L the box length, and here h = h_bulk(t) itself: a
fixed point, iterated from a start guess (2 com_y) for all times at once.  The map is
piecewise constant in h (the band changes by whole bins), so the iteration stops exactly when
the band stops changing; a band that cycles between bin sets (a 2-cycle, or longer ones on a
dilute steep-angle layer: 3-cycles seen at 60 deg) is resolved by averaging the heights of the
cycle and counted in :class:`BulkSeries`. A row whose band holds no disk (phi_bulk = 0: h_bulk
undefined) or that does not become periodic raises :class:`BulkSeriesUndefined`; the case
analysis then falls back to 2 com_y and says why (steady.csv ``h_bulk_series_source``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from chuteflow.dem_files import DENSITY_SERIES
from chuteflow.readers import read_text_checked

from .layer import BULK_RANGE, check_bulk_range

MAX_ITERATIONS = 50
MAX_PERIOD = 10  # longest cycle of bands looked for (each step of the map is exact in floats)


class BulkSeriesUndefined(ValueError):
    """The fixed point h_bulk(t) does not exist for some row (valid physics, not bad input)."""


@dataclass(frozen=True)
class DensityProfiles:
    """phi[t, k] of bins k (centres y_mid[k] = k + 1/2, thickness 1) at the series steps."""

    steps: np.ndarray  # (T,) time steps of the blocks
    y_mid: np.ndarray  # (B,) bin centres from the top of the base
    phi: np.ndarray  # (T, B) area fraction, 0 in bins LAMMPS did not write (empty)
    count: np.ndarray  # (T,) disks counted in the bins (all below density_ymax)


def read_density_series(path: str | Path) -> DensityProfiles:
    """Read a ``fix ave/chunk`` file of ``bin/1d`` chunks with a ``density/mass`` column.

    Bins may be compressed (only occupied ones written, with their ``Coord1``); they are put
    back on the full grid of unit bins from y = 0.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"density series not found: {path}")
    lines = read_text_checked(path, "density series").splitlines()
    header = [ln for ln in lines if ln.startswith("#")]
    if len(header) < 3:
        raise ValueError(f"{path}: not a fix ave/chunk file (needs its three '#' header lines)")
    names = header[2].lstrip("#").split()
    for needed in ("Coord1", "density/mass"):
        if needed not in names:
            raise ValueError(f"{path}: no column {needed!r} in the header {names}")
    i_y, i_phi = names.index("Coord1"), names.index("density/mass")
    body = [ln.split() for ln in lines if ln.strip() and not ln.startswith("#")]
    steps, counts, starts, sizes = [], [], [], []
    k = 0
    while k < len(body):
        if len(body[k]) != 3:
            raise ValueError(f"{path}: expected a 'timestep n_chunks total' line, got {body[k]}")
        n_chunks = int(body[k][1])
        steps.append(int(body[k][0]))
        counts.append(float(body[k][2]))
        starts.append(k + 1)
        sizes.append(n_chunks)
        k += 1 + n_chunks
    if not steps:
        raise ValueError(f"{path}: no data blocks")
    if k != len(body):
        raise ValueError(f"{path}: last block (step {steps[-1]}) is truncated")
    rows = [r for s, n in zip(starts, sizes, strict=True) for r in body[s : s + n]]
    if any(len(r) != len(names) for r in rows):
        raise ValueError(f"{path}: a row has not the {len(names)} columns of the header")
    table = np.array(rows, dtype=float).reshape(-1, len(names))
    if not np.isfinite(table).all():
        raise ValueError(f"{path}: non-finite values")
    bins = np.floor(table[:, i_y]).astype(np.intp)
    if (bins < 0).any() or not np.allclose(table[:, i_y], bins + 0.5):
        raise ValueError(f"{path}: Coord1 must be the centres k + 1/2 of unit bins from y = 0")
    which = np.repeat(np.arange(len(steps)), sizes)
    phi = np.zeros((len(steps), int(bins.max()) + 1 if bins.size else 1))
    phi[which, bins] = table[:, i_phi]
    return DensityProfiles(np.array(steps), np.arange(phi.shape[1]) + 0.5, phi,
                           np.array(counts))


@dataclass(frozen=True)
class BulkSeries:
    """h_bulk(t), phi_bulk(t) and how the fixed point ended."""

    h_bulk: np.ndarray
    phi_bulk: np.ndarray
    iterations: int  # iterations until every row was periodic
    periods: np.ndarray  # (T,) cycle length per row: 1 = fixed point, p > 1 = p heights averaged

    @property
    def n_two_cycles(self) -> int:
        """Times whose band flipped between two bin sets."""
        return int(np.sum(self.periods == 2))

    @property
    def n_cycling(self) -> int:
        """Times whose band cycled (any period > 1; heights of the cycle averaged)."""
        return int(np.sum(self.periods > 1))


def _phi_bulk(phi: np.ndarray, y_mid: np.ndarray, h: np.ndarray,
              bulk: tuple[float, float]) -> np.ndarray:
    lo, hi = bulk
    band = (y_mid[None, :] >= lo * h[:, None]) & (y_mid[None, :] <= hi * h[:, None])
    n_band = band.sum(axis=1)
    if (n_band == 0).any():
        t = int(np.argmax(n_band == 0))
        raise BulkSeriesUndefined(
            f"no bin centre lies in the bulk [{lo} h, {hi} h] with h = {h[t]:.3g} (series row "
            f"{t}; bins from y = 0 to {y_mid[-1] + 0.5:g})")
    phi_bulk = (phi * band).sum(axis=1) / n_band
    if not (phi_bulk > 0).all():
        t = int(np.argmax(~(phi_bulk > 0)))
        raise BulkSeriesUndefined(f"bulk solids fraction is 0 at series row {t} (h = {h[t]:.3g}): "
                         "h_bulk undefined")
    return phi_bulk


def bulk_height_series(
    phi: np.ndarray, y_mid: np.ndarray, area_per_length: float, h_start: np.ndarray,
    bulk: tuple[float, float] = BULK_RANGE, band_height: np.ndarray | None = None,
) -> BulkSeries:
    """h_bulk(t) = (A / L) / phi_bulk(t), band [lo h, hi h] with h = h_bulk (fixed point).

    ``phi`` (T, B) on bins centred ``y_mid``; ``area_per_length`` = A / L; ``h_start`` (T,)
    the first guess (2 com_y, the height of a uniform layer with that centre of mass).
    ``band_height`` (T,) fixes h of the band instead (layer.csv's choice, h = h_max).
    """
    check_bulk_range(*bulk)
    if band_height is not None:  # a given band height (e.g. h_max, as layer.csv): no iteration
        h_band = np.asarray(band_height, dtype=float)
        phi_bulk = _phi_bulk(np.atleast_2d(phi), np.asarray(y_mid, float), h_band, bulk)
        return BulkSeries(area_per_length / phi_bulk, phi_bulk, 0, np.ones(h_band.size, int))
    phi = np.asarray(phi, dtype=float)
    y_mid = np.asarray(y_mid, dtype=float)
    h = np.asarray(h_start, dtype=float).copy()
    if phi.ndim != 2 or phi.shape != (h.size, y_mid.size):
        raise ValueError(f"phi must be (times, bins) = ({h.size}, {y_mid.size}), got "
                         f"{phi.shape}")
    if not area_per_length > 0:
        raise ValueError(f"flowing disk area per length must be > 0, got {area_per_length}")
    history = [h]
    for iteration in range(1, MAX_ITERATIONS + 1):
        history.append(area_per_length / _phi_bulk(phi, y_mid, history[-1], bulk))
        past = np.array(history[-1 - min(MAX_PERIOD, iteration):])  # oldest first
        periods = np.zeros(h.size, dtype=int)
        for period in range(1, past.shape[0]):
            hit = (periods == 0) & (past[-1] == past[-1 - period])
            periods[hit] = period
        if (periods > 0).all():
            h_out = past[-1].copy()
            for period in np.unique(periods[periods > 1]):
                rows = periods == period
                h_out[rows] = past[-period:, rows].mean(axis=0)
            return BulkSeries(h_out, area_per_length / h_out, iteration, periods)
    raise BulkSeriesUndefined(
        f"h_bulk fixed point: {int(np.sum(periods == 0))} series row(s) not periodic (cycle "
        f"<= {MAX_PERIOD}) after {MAX_ITERATIONS} iterations")


def h_bulk_series(case_dir: str | Path, area_per_length: float, h_start: np.ndarray,
                  n_rows: int, bulk: tuple[float, float] = BULK_RANGE) -> BulkSeries | None:
    """h_bulk(t) of a case folder from its density_series.dat, or None if it has none.

    ``n_rows`` is the length of series.dat: the two files must hold the same times.
    """
    path = Path(case_dir) / DENSITY_SERIES
    if not path.is_file():
        return None
    prof = read_density_series(path)
    if prof.phi.shape[0] != n_rows:
        raise ValueError(f"{path}: {prof.phi.shape[0]} profiles but series.dat has {n_rows} "
                         "rows (both are written every series_dt)")
    return bulk_height_series(prof.phi, prof.y_mid, area_per_length, h_start, bulk)
