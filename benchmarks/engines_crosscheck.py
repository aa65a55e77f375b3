"""LAMMPS against LIGGGHTS on the same bed: prints two tables, measured in one run.

1. Throughput: atom-steps/s of both engines on the same settled small bed (L = 20, 500 disks,
   e_n = 0.5, seed 1; LIGGGHTS's bed is that bed settled again, lammps_inputs/liggghts_runner.py),
   bare chute runs at 28 deg (outputs = 0), interleaved, median of ``--repeats``; per wall
   second of the time-stepping loops and per CPU second (robust to a shared machine).
2. Flow: the bed tilted to 24 and 32 deg with both engines (the two engines of one angle side
   by side on the two cores) to ``--t-final``.  Late window t >= t_final / 2: bulk I, phi, mu
   and v_avg per dump window (one every 6 time units, from the analysis package:
   analysis.case), and the dominant frequency of the centre of mass com_y(t) (every 0.1) in
   three equal sub-blocks.  Each value is the mean over the blocks +- its block standard error,
   the fluctuation about the blocks' straight-line trend (the flows still accelerate) over
   sqrt(n_blocks).  z = difference / combined error; |z| < 2 counts as agreement.  That error
   is the one of the time average of one realisation; it does not contain the spread between
   realisations of a flow that is still accelerating (when it starts to move, how fast it
   gains speed).  So a control runs LAMMPS on a second bed (seed 2, same size): a difference
   of the engines no larger than the difference of the two LAMMPS beds is "within the
   bed-to-bed spread", not a difference of the engines.

Usage: nice python benchmarks/engines_crosscheck.py [--t-final 150] [--repeats 3] [--workdir DIR]
(needs liggghts: apt-get install liggghts; about 10 min on 2 shared cores at t_final = 150)
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from analysis import series
from analysis.case import CaseSettings, analyse_case
from lammps_inputs.engines import liggghts_available
from lammps_inputs.runner import chute, settle

ENGINES = ("lammps", "liggghts")
ANGLES = (24.0, 32.0)
E_N = 0.5
WINDOW_EVERY = 6.0  # report-time spacing: the 60-snapshot windows (5.9 long) do not overlap
QUANTITIES = ("I_bulk", "phi_bulk", "mu_bulk", "v_avg")
N_FREQ_BLOCKS = 3


def _table(title: str, header: list[str], rows: list[list[object]]) -> None:
    print(f"\n### {title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join(" --- " for _ in header) + "|")
    for row in rows:
        cells = [f"{c:.4g}" if isinstance(c, float) else str(c) for c in row]
        print("| " + " | ".join(cells) + " |")
    sys.stdout.flush()


def block_mean(values: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    """Mean of per-block values and its standard error from the scatter about their linear
    trend in time (ddof = 2: the line's two parameters), over sqrt(n)."""
    values, t = np.asarray(values, float), np.asarray(t, float)
    n = values.size
    if n < 3:
        raise ValueError(f"need at least 3 blocks for a detrended error, got {n}")
    slope, intercept = np.polyfit(t, values, 1)
    resid = values - (slope * t + intercept)
    return float(values.mean()), float(math.sqrt(np.sum(resid**2) / (n - 2)) / math.sqrt(n))


CONTROL = "lammps seed 2"


def beds(work: Path) -> dict[str, Path]:
    start = time.monotonic()
    lammps_bed = work / "bed_lammps"
    settle(lammps_bed, e_n=E_N, size="small", seed=1, progress=False)
    liggghts_bed = work / "bed_liggghts"
    info = settle(liggghts_bed, e_n=E_N, size="small", seed=1, engine="liggghts",
                  from_bed=lammps_bed, progress=False)
    control_bed = work / "bed_lammps_seed2"
    settle(control_bed, e_n=E_N, size="small", seed=2, progress=False)
    print(f"beds settled in {time.monotonic() - start:.0f} s; LIGGGHTS moved the LAMMPS bed by "
          f"at most {info['resettle_max_displacement']:.2g} d while settling it again")
    return {"lammps": lammps_bed, "liggghts": liggghts_bed, CONTROL: control_bed}


def throughput(work: Path, bed: dict[str, Path], repeats: int, t_run: float) -> None:
    rates: dict[str, list[tuple[float, float]]] = {e: [] for e in ENGINES}
    for k in range(repeats):  # interleaved, so a drifting machine load hits both alike
        for engine in ENGINES:
            info = chute(work / f"speed_{engine}_{k}", bed[engine], theta=28, t_final=t_run,
                         report_times=[t_run], overrides={"outputs": 0}, engine=engine,
                         progress=False)
            rates[engine].append((info["run"]["atom_steps_per_s"],
                                  info["run"]["atom_steps_per_cpu_s"]))
    wall = {e: statistics.median(r[0] for r in rates[e]) for e in ENGINES}
    cpu = {e: statistics.median(r[1] for r in rates[e]) for e in ENGINES}
    rows = [[e, wall[e] / 1e6, cpu[e] / 1e6,
             " ".join(f"{r[0] / 1e6:.2f}" for r in rates[e])] for e in ENGINES]
    rows.append(["ratio LAMMPS / LIGGGHTS", wall["lammps"] / wall["liggghts"],
                 cpu["lammps"] / cpu["liggghts"], ""])
    _table(f"1. Throughput, same small bed (510 atoms), 28 deg, bare runs of {t_run:g} time "
           f"units, median of {repeats}", ["engine", "M atom-steps/s (loop wall)",
                                           "M atom-steps per CPU s", "each run (wall)"], rows)


def report_times(t_final: float) -> list[float]:
    """Window ends T = t_final, t_final - 6, ... whose windows lie in [t_final / 2, t_final]."""
    ends, t = [], t_final
    while t - 5.9 >= t_final / 2 - 1e-9:
        ends.append(round(t, 6))
        t -= WINDOW_EVERY
    return sorted(ends)


def late_statistics(case: Path, t_final: float) -> dict[str, tuple[float, float]]:
    tables = analyse_case(case, CaseSettings(), progress=lambda _msg: None)
    layer = tables.layer[tables.layer["t"] >= t_final / 2]
    stats = {q: block_mean(layer[q].to_numpy(), layer["t"].to_numpy()) for q in QUANTITIES}
    dense = tables.timeseries[tables.timeseries["t"] >= t_final / 2]
    dt = float(np.median(np.diff(dense["t"])))
    com_y = dense["com_y"].to_numpy()
    blocks = np.array_split(np.arange(com_y.size), N_FREQ_BLOCKS)
    freqs = [series.dominant_peak(com_y[b], dt).frequency for b in blocks]
    mids = [float(dense["t"].to_numpy()[b].mean()) for b in blocks]
    stats["f_com_y"] = block_mean(np.array(freqs), np.array(mids))
    stats["n_windows"] = (float(len(layer)), 0.0)
    return stats


def flows(work: Path, bed: dict[str, Path], t_final: float) -> None:
    ends = report_times(t_final)
    rows = []
    for theta in ANGLES:
        start = time.monotonic()

        def run(case: str, theta: float = theta) -> Path:
            out = work / f"flow_{case.replace(' ', '_')}_theta{theta:g}"
            chute(out, bed[case], theta=theta, t_final=t_final, report_times=ends,
                  stress=True, engine=case.split()[0], progress=False)
            return out

        names = (*ENGINES, CONTROL)
        with ThreadPoolExecutor(max_workers=2) as pool:
            cases = dict(zip(names, pool.map(run, names), strict=True))
        stats = {name: late_statistics(cases[name], t_final) for name in names}
        print(f"theta = {theta:g}: both engines and the control to t = {t_final:g} in "
              f"{time.monotonic() - start:.0f} s", flush=True)
        for q in (*QUANTITIES, "f_com_y"):
            (a, ea), (b, eb), (c, ec) = (stats[name][q] for name in names)
            z = (b - a) / math.hypot(ea, eb)
            z_seed = (c - a) / math.hypot(ea, ec)
            if abs(z) < 2:
                verdict = "agree"
            elif abs(b - a) <= abs(c - a):
                verdict = "within bed-to-bed spread"
            else:
                verdict = "differ"
            rows.append([f"{theta:g}", q, f"{a:.4g} +- {ea:.2g}", f"{b:.4g} +- {eb:.2g}",
                         f"{100 * (b - a) / a:+.1f} %", f"{z:+.1f}",
                         f"{c:.4g} +- {ec:.2g}", f"{z_seed:+.1f}", verdict])
    n_win = len(ends)
    _table(f"2. Late window t in [{t_final / 2:g}, {t_final:g}] of the same small bed, e_n = "
           f"{E_N}: mean +- block standard error ({n_win} dump windows for I, phi, mu, v_avg; "
           f"{N_FREQ_BLOCKS} sub-blocks of com_y(t) for its dominant frequency f_com_y); "
           "z = (LIGGGHTS - LAMMPS) / error; control: LAMMPS on the bed of seed 2",
           ["theta", "quantity", "LAMMPS", "LIGGGHTS", "LIGGGHTS - LAMMPS", "z",
            "LAMMPS seed 2", "z (seed 2 - seed 1)", "verdict"], rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-final", type=float, default=150.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--t-throughput", type=float, default=10.0)
    parser.add_argument("--workdir", type=Path, default=None)
    args = parser.parse_args()
    reason = liggghts_available()
    if reason is not None:  # make bench goes on without it
        print(f"skipped: {reason}")
        return 0
    if len(report_times(args.t_final)) < 3:
        print("error: --t-final must give at least 3 windows in its second half (>= 42)",
              file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(dir=args.workdir, prefix="engines.") as tmp:
        work = Path(tmp)
        bed = beds(work)
        throughput(work, bed, args.repeats, args.t_throughput)
        flows(work, bed, args.t_final)
    return 0


if __name__ == "__main__":
    sys.exit(main())
