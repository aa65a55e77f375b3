"""The files of an uncertainty band (``python -m compare band``: band.csv and band.json
beside it): their quantities and quantiles (the writer, compare/bands.py, takes them from
here), one record type and one checked reader, which the comparison figure uses."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from chuteflow.readers import read_csv_checked, read_json_checked

#: the quantities a band holds, and the quantiles of each over the sampled runs
QUANTITIES = ("v_avg", "I_bulk", "phi_bulk", "h", "v_slip")
QUANTILES = {"q025": 0.025, "q16": 0.16, "q50": 0.5, "q84": 0.84, "q975": 0.975}
#: band.csv: the report time, the samples it holds, then <quantity>_<quantile>
BAND_COLUMNS = ("t", "n_samples", *(f"{q}_{s}" for q in QUANTITIES for s in QUANTILES))
#: band.json keys a reader needs
SUMMARY_KEYS = ("angle", "e_n", "scene", "what", "samples_used")


@dataclass
class Band:
    """One uncertainty band: its (e_n, angle), scene name, band.csv and band.json's label."""

    source: str
    theta: float
    e_n: float
    scene: str
    table: pd.DataFrame
    label: str  # what was sampled (band.json "what")
    runs: int  # sampled runs the quantiles are over (band.json "samples_used")


def read_band(path: str | Path) -> Band:
    """band.csv (or its folder) and band.json beside it."""
    path = Path(path)
    csv_path = path / "band.csv" if path.is_dir() else path
    summary_path = csv_path.with_suffix(".json")
    summary = read_json_checked(summary_path)
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise ValueError(f"{summary_path}: missing key(s) {', '.join(missing)}")
    table = read_csv_checked(csv_path, BAND_COLUMNS[:1] + BAND_COLUMNS[2:])
    return Band(source=str(csv_path), theta=float(summary["angle"]),
                e_n=float(summary["e_n"]), scene=str(summary["scene"]), table=table,
                label=str(summary["what"]), runs=int(summary["samples_used"]))
