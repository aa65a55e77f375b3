"""Are the errors honest on real DEM data? z-scores between realisations (beds of different
seeds) of the same case, with the correlation-time errors of steady.csv and with the naive
errors of the same report windows (their standard deviation over sqrt(n)).

For every pair of realisations of a case and every quantity,
``z = (m_1 - m_2) / sqrt(e_1^2 + e_2^2)``; with honest errors |z| < 1 about 68 % of the time
and |z| < 2 about 95 %. Each realisation is analysed over the same time span (the latest
steady start of the case's realisations, or, where one is not steady, its last half), so the
pairs compare like with like.

    .venv/bin/python benchmarks/seed_spread.py [CASE_DIR ...] [--size tiny] [--t-final 300]
                                               [--angles 24 28] [--seeds 1 2 3]

CASE_DIRs are DEM case folders (``python -m lammps_inputs chute`` outputs); folders of the
same angle and e_n are realisations of one case. Without them the script runs its own: one
bed per seed (e_n 0.5) and every angle on each, in a temporary folder (the tiny bed to
t = 300: six LAMMPS runs, about two minutes of one core).
"""

from __future__ import annotations

import argparse
import itertools
import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from analysis import uncertainty
from analysis.case import CaseSettings, analyse_case, window_independence
from lammps_inputs.runner import chute, settle

QUANTITIES = ("I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk", "v_avg")


def window_means(layer: pd.DataFrame, t_from: float, tau: float) -> dict[str, tuple]:
    """Per quantity: (mean, correlation-time error, naive error) over windows >= t_from."""
    part = layer[(layer["t"] >= t_from) & (layer["bulk_sparse"] == 0)]
    n_eff = window_independence(part["t"].to_numpy(), tau)
    out = {}
    for q in QUANTITIES:
        values = part[q].dropna().to_numpy()
        mean = uncertainty.window_mean(values, n_eff)
        naive = float(np.std(values, ddof=1) / math.sqrt(values.size)) if values.size > 1 else 0
        out[q] = (mean.value, mean.err, naive, values.size)
    return out


def run_cases(root: Path, size: str, t_final: float, angles: list[float],
              seeds: list[int]) -> list[Path]:
    """One bed per seed and every angle on each (e_n 0.5, a dump window every 5 %)."""
    reports = [t_final * k / 20.0 for k in range(1, 21)]
    folders = []
    for seed in seeds:
        bed = root / f"bed_seed{seed}"
        settle(bed, 0.5, size, seed, progress=False)
        for theta in angles:
            folders.append(root / f"seed{seed}_theta{theta:g}")
            chute(folders[-1], bed, theta, t_final, reports, stress=True, progress=False)
            print(f"ran seed {seed}, {theta:g} deg", flush=True)
    return folders


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", type=Path)
    parser.add_argument("--size", default="tiny")
    parser.add_argument("--t-final", type=float, default=300.0, dest="t_final")
    parser.add_argument("--angles", type=float, nargs="+", default=[24.0, 28.0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cases = args.cases or run_cases(Path(tmp), args.size, args.t_final, args.angles,
                                        args.seeds)
        compare(cases)


def compare(cases: list[Path]) -> None:
    """Analyse ``cases`` and print the z-score table."""
    analysed = []
    for folder in cases:
        tables = analyse_case(folder, CaseSettings(), progress=lambda _: None)
        row = tables.steady.iloc[0]
        analysed.append((folder, row, tables.layer))
        print(f"{folder}: {row['steady_reason'][:110]}")
    groups: dict[tuple, list] = {}
    for folder, row, layer in analysed:
        groups.setdefault((row["e_n"], row["theta_deg"]), []).append((folder, row, layer))
    print()
    print(f"{'e_n':>4} {'theta':>5} {'quantity':>15} {'pair':>24} {'windows':>7} | "
          f"{'z (corr-time)':>13} {'z (naive)':>9}")
    z_new, z_old = [], []
    for (e_n, theta), members in sorted(groups.items()):
        starts = [row["t_steady"] if row["is_steady"] == 1 else 0.5 * float(layer["t"].max())
                  for _, row, layer in members]
        t_from = max(starts)
        stats = {folder: window_means(layer, t_from, float(row["correlation_time"]))
                 for folder, row, layer in members}
        for q in QUANTITIES:
            for a, b in itertools.combinations(stats, 2):
                (m1, e1, n1, k1), (m2, e2, n2, _) = stats[a][q], stats[b][q]
                new = (m1 - m2) / math.hypot(e1, e2) if math.isfinite(e1 + e2) else math.nan
                old = (m1 - m2) / math.hypot(n1, n2) if n1 + n2 > 0 else math.nan
                z_new.append(new)
                z_old.append(old)
                print(f"{e_n:4g} {theta:5g} {q:>15} {a.name + ' - ' + b.name:>24} {k1:7d} | "
                      f"{new:13.2f} {old:9.2f}")
    for label, z in (("correlation-time errors", z_new), ("naive window errors", z_old)):
        z = np.abs(np.array(z, dtype=float))
        z = z[np.isfinite(z)]
        if z.size:
            print(f"{label:>24}: {z.size} pairs, |z| < 1: {np.mean(z < 1):.0%} (nominal 68 %), "
                  f"|z| < 2: {np.mean(z < 2):.0%} (nominal 95 %)")


if __name__ == "__main__":
    main()
