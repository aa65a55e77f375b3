"""Readers for the comparison figure: every input file checked (exists, columns) before
plotting."""

from __future__ import annotations

from pathlib import Path

from analysis.figures_io import folder_of
from analysis.readers import read_csv_checked, read_json_checked

from . import figure


def read_dem_case(analysis_dir: str | Path) -> figure.DemCase:
    """theta and e_n from steady.csv, the time series from layer.csv."""
    folder = folder_of(analysis_dir)
    steady = read_csv_checked(folder / "steady.csv", ("theta_deg", "e_n"))
    layer = read_csv_checked(folder / "layer.csv", figure.DEM_COLUMNS)
    return figure.DemCase(source=str(folder), theta=float(steady["theta_deg"].iloc[0]),
                                   e_n=float(steady["e_n"].iloc[0]), layer=layer)


def read_continuum_run(run_dir: str | Path) -> figure.ContinuumRun:
    """angle, e_n and scene from summary.json, the time series from timeseries.csv."""
    folder = folder_of(run_dir)
    summary = read_json_checked(folder / "summary.json")
    missing = [k for k in ("angle", "e_n") if k not in summary]
    if missing:
        raise ValueError(f"{folder / 'summary.json'}: missing key(s) {', '.join(missing)}")
    ts = read_csv_checked(folder / "timeseries.csv", figure.CONTINUUM_COLUMNS)
    return figure.ContinuumRun(
        source=str(folder), theta=float(summary["angle"]), e_n=float(summary["e_n"]),
        scene=str(summary.get("scene", folder.name)), timeseries=ts,
    )


def read_band(path: str | Path) -> figure.Band:
    """band.csv of ``python -m compare band`` (or its folder) and band.json beside it."""
    from .bands import QUANTILES, QUANTITIES

    path = Path(path)
    csv_path = path / "band.csv" if path.is_dir() else path
    summary_path = csv_path.with_suffix(".json")
    summary = read_json_checked(summary_path)
    missing = [k for k in ("angle", "e_n", "scene", "what", "samples_used") if k not in summary]
    if missing:
        raise ValueError(f"{summary_path}: missing key(s) {', '.join(missing)}")
    columns = ["t", *[f"{q}_{s}" for q in QUANTITIES for s in QUANTILES]]
    table = read_csv_checked(csv_path, columns)
    return figure.Band(source=str(csv_path), theta=float(summary["angle"]),
                       e_n=float(summary["e_n"]), scene=str(summary["scene"]), table=table,
                       label=str(summary["what"]), runs=int(summary["samples_used"]))
