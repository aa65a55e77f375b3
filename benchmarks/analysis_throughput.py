"""Throughput of the analysis on a synthetic paper-size bed (2000 flowing disks, L = 40).

Prints one table:

* strip binning (full profile: phi, velocity, contact + kinetic stress, I, mu, eta), in
  particle-snapshots per second, partial areas and centre binning side by side;
* dump parsing in MB/s of text, plain and gzipped;
* the cost of analysing one case, compared with the DEM atom-steps it summarises.

    .venv/bin/python benchmarks/analysis_throughput.py [--snapshots 3000] [--parse-snapshots 300]

Timings are best of ``--repeat`` on a shared machine: read them as orders of magnitude.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.profiles import strip_profile
from analysis.synthetic import DUMP_COLUMNS, SyntheticBed, snapshots
from chuteflow.dumps import read_dump, write_dump

WINDOW = 60


def _best(func, repeat: int) -> float:
    """Best wall time of ``repeat`` calls; also records the matching CPU time in _CPU."""
    best = math.inf
    for _ in range(repeat):
        start, cpu = time.perf_counter(), time.process_time()
        func()
        wall = time.perf_counter() - start
        if wall < best:
            best = wall
            _CPU[func] = time.process_time() - cpu
    return best


_CPU: dict = {}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--snapshots", type=int, default=3000, help="binning: total snapshots")
    parser.add_argument("--parse-snapshots", type=int, default=300, help="parsing: snapshots")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--dem-rate", type=float, default=16e6,
                        help="DEM atom-steps/s to compare with (DESIGN.md quotes ~16e6 on 1 core)")
    parser.add_argument("--dem-dt", type=float, default=1e-4, help="DEM time step")
    args = parser.parse_args()

    bed = SyntheticBed(box_length=40, n_rows=50)  # 2000 flowing disks + 20 base disks
    rng = np.random.default_rng(0)
    window = snapshots(bed, WINDOW, rng)
    flow = window[0, :, 1] == 1
    cols = {c: window[:, flow, DUMP_COLUMNS.index(c)] for c in DUMP_COLUMNS}
    stress = np.stack([cols["sxx"], cols["syy"], cols["sxy"]], axis=-1)
    n_windows = max(args.snapshots // WINDOW, 1)
    n_ps = n_windows * WINDOW * int(flow.sum())
    print(f"bed: {int(flow.sum())} flowing disks, L = {bed.box_length}; binning "
          f"{n_windows} windows x {WINDOW} snapshots = {n_ps:.3g} particle-snapshots")

    def binning(centre: bool) -> None:
        for _ in range(n_windows):  # same window each time: the cost does not depend on data
            strip_profile(cols["y"], cols["radius"], cols["vx"], cols["vy"], 40.0, stress,
                          centre_binned=centre)

    rows = []
    partial, centre = (lambda: binning(False)), (lambda: binning(True))
    t_partial = _best(partial, args.repeat)
    t_centre = _best(centre, args.repeat)
    for name, func, wall in (("partial areas", partial, t_partial),
                             ("centre (LAMMPS-like)", centre, t_centre)):
        cpu = _CPU[func]
        rows.append((f"binning, {name}", f"{n_ps / wall:.3g} particle-snapshots/s",
                     f"{wall:.3f} s wall ({n_ps / cpu:.3g}/s per CPU-second)"))
    rows.append(("ratio partial / centre time", f"{t_partial / t_centre:.2f}", ""))

    n_parse = args.parse_snapshots
    with tempfile.TemporaryDirectory() as tmp:
        reps = -(-n_parse // WINDOW)
        data = np.concatenate([window] * reps)[:n_parse]
        times = 0.1 * np.arange(n_parse)
        steps = np.arange(n_parse) * 1000
        box = ((0.0, 40.0), (-2.0, 60.0))
        plain = write_dump(Path(tmp) / "big.lammpstrj", steps, times, box, DUMP_COLUMNS, data)
        gz = write_dump(Path(tmp) / "win.lammpstrj.gz", steps[:WINDOW], times[:WINDOW], box,
                        DUMP_COLUMNS, window)
        mb = plain.stat().st_size / 1e6
        t_plain = _best(lambda: read_dump(plain), args.repeat)
        win_text_mb = mb * WINDOW / n_parse
        t_gz = _best(lambda: read_dump(gz), args.repeat)
        rows.append((f"parse plain ({n_parse} snapshots, {mb:.0f} MB)", f"{mb / t_plain:.3g} MB/s",
                     f"{t_plain:.3f} s"))
        rows.append(("parse .gz (one 60-snapshot window)",
                     f"{win_text_mb / t_gz:.3g} MB/s of text", f"{t_gz:.3f} s"))

        # one case = n report windows: parse + full profile per window
        t_window = t_gz + t_partial / n_windows
        dem_steps_per_window = WINDOW * 0.1 / args.dem_dt
        dem_window_s = dem_steps_per_window * data.shape[1] / args.dem_rate
        rows.append(("analysis of one window (parse .gz + profile)", f"{t_window:.3f} s", ""))
        rows.append((f"DEM time for that window's 6 time units at {args.dem_rate:.3g} atom-steps/s",
                     f"{dem_window_s:.2f} s", f"ratio {t_window / dem_window_s:.3f}"))
    width = max(len(r[0]) for r in rows)
    print(f"{'measure':<{width}}  {'throughput':<32} time")
    for name, value, extra in rows:
        print(f"{name:<{width}}  {value:<32} {extra}")


if __name__ == "__main__":
    main()
