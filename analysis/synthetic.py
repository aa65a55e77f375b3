"""Synthetic DEM case folders in the DEM -> analysis contract format (tests, benchmark).

A jittered square-lattice bed of flowing disks (type 1) over one row of base disks (type 2),
with a prescribed velocity field ``vx = v_slip + gdot * y`` plus noise, and per-atom virial
columns for a prescribed uniform granular stress. Not physics: known input for the reader,
the strip averaging and the CLI.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from chuteflow.dumps import write_dump
from chuteflow.observables import SERIES_COLUMNS, SERIES_HEADER

DUMP_COLUMNS = ("id", "type", "radius", "x", "y", "vx", "vy", "omegaz", "sxx", "syy", "sxy")


@dataclass(frozen=True)
class SyntheticBed:
    box_length: int = 20
    n_rows: int = 20
    gdot: float = 0.2
    v_slip: float = 0.5
    noise: float = 0.05
    sigma: tuple[float, float, float] = (10.0, 9.0, -3.0)  # granular xx, yy, xy
    snapshot_interval: float = 0.1
    seed: int = 0

    @property
    def n_flow(self) -> int:
        return self.box_length * self.n_rows


def snapshots(bed: SyntheticBed, n_snap: int, rng: np.random.Generator) -> np.ndarray:
    """Array ``(n_snap, n_base + n_flow, len(DUMP_COLUMNS))`` of synthetic atoms."""
    n_base = bed.box_length // 2
    n_flow = bed.n_flow
    n = n_base + n_flow
    radius = np.concatenate([np.full(n_base, 1.0), rng.uniform(0.475, 0.525, n_flow)])
    col, row = np.meshgrid(np.arange(bed.box_length), np.arange(bed.n_rows))
    x0 = np.concatenate([2.0 * np.arange(n_base) + 1.0, col.ravel() + 0.5])
    y0 = np.concatenate([np.full(n_base, -1.0), row.ravel() + 0.5])
    out = np.empty((n_snap, n, len(DUMP_COLUMNS)))
    for s in range(n_snap):
        jitter = rng.normal(0.0, 0.02, (2, n_flow))
        y = y0.copy()
        x = x0.copy()
        y[n_base:] += jitter[1]
        x[n_base:] = (x[n_base:] + jitter[0]) % bed.box_length
        vx = np.where(np.arange(n) < n_base, 0.0, bed.v_slip + bed.gdot * y)
        vx[n_base:] += rng.normal(0.0, bed.noise, n_flow)
        vy = np.zeros(n)
        vy[n_base:] = rng.normal(0.0, bed.noise, n_flow)
        # virial of a uniform stress: -sigma x Voronoi cell area (1 on the unit lattice)
        sxx, syy, sxy = (np.full(n, -c) for c in bed.sigma)
        out[s] = np.column_stack([
            np.arange(1, n + 1), np.where(np.arange(n) < n_base, 2, 1), radius, x, y, vx, vy,
            np.zeros(n), sxx, syy, sxy,
        ])  # fmt: skip
    return out


def write_case(
    case_dir: str | Path,
    bed: SyntheticBed,
    report_times: tuple[float, ...] = (10.0, 20.0, 30.0),
    n_snap: int = 60,
    t_end: float = 100.0,
    ke_period: float = 10.0,
    gz: bool = False,
    slip: Callable[[np.ndarray], np.ndarray] | None = None,
) -> Path:
    """Write ``dumps/window_t<T>.lammpstrj``, ``series.dat`` and ``run.json`` for ``bed``.

    ``slip(t)`` gives series.dat its dense base-strip columns: ``v_slip = slip(t)`` (noise
    included by the caller) and ``n_slip`` = the bed's bottom row (``box_length`` disks).
    Without it the two columns are left out, as in a case folder written before them (the
    analysis then fits the slip to the report windows).
    """
    case_dir = Path(case_dir)
    rng = np.random.default_rng(bed.seed)
    dt_md = 1e-4
    for report in report_times:
        times = report - bed.snapshot_interval * np.arange(n_snap - 1, -1, -1)
        steps = np.rint(times / dt_md).astype(int)
        data = snapshots(bed, n_snap, rng)
        name = f"window_t{report:g}.lammpstrj" + (".gz" if gz else "")
        write_dump(case_dir / "dumps" / name, steps, times,
                   ((0.0, bed.box_length), (-2.0, bed.n_rows + 5.0)), DUMP_COLUMNS, data)
    t = np.arange(0.0, t_end + 1e-9, bed.snapshot_interval)
    ke = 10.0 * (1.0 - np.exp(-t / 5.0)) + 0.2 * np.sin(2 * np.pi * t / ke_period)
    ke += rng.normal(0.0, 0.05, t.size)
    com_y = 0.5 * bed.n_rows + 0.1 * np.sin(2 * np.pi * t / ke_period) + rng.normal(0, 0.01, t.size)
    h_max = bed.n_rows + 0.5 + rng.normal(0, 0.05, t.size)
    columns = {"step": [f"{s:d}" for s in np.rint(t / dt_md).astype(int)],
               "time": [f"{v:.4f}" for v in t], "ke": [f"{v:.8g}" for v in ke],
               "com_y": [f"{v:.8g}" for v in com_y], "h_max": [f"{v:.8g}" for v in h_max],
               "vcom_x": ["1"] * t.size, "n_flow": [str(bed.n_flow)] * t.size}
    names = list(SERIES_COLUMNS)
    if slip is None:
        names = [n for n in names if n not in ("v_slip", "n_slip")]
    else:
        columns["v_slip"] = [f"{v:.10g}" for v in np.broadcast_to(slip(t), t.shape)]
        columns["n_slip"] = [str(bed.box_length)] * t.size
    rows = zip(*(columns.get(name, ["0"] * t.size) for name in names), strict=True)
    header = SERIES_HEADER if slip is not None else "# " + " ".join(names)
    lines = [header, "", *(" ".join(row) for row in rows)]  # as fix ave/time writes
    (case_dir / "series.dat").write_text("\n".join(lines) + "\n")
    run = {"theta_deg": 24.0, "e_n": 0.5, "dt": dt_md, "L": bed.box_length, "y_origin": 0.0,
           "n_flow": bed.n_flow, "rho_p": 1.0, "report_times": list(report_times)}
    (case_dir / "run.json").write_text(json.dumps(run, indent=1))
    return case_dir
