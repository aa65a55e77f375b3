"""Readers of the DEM-against-continuum paper figures (Figs. 5-15): every file checked (exists,
columns) before anything is drawn; a problem is a ValueError naming the file (exit 2).

The DEM side and the continuum time series reuse the comparison figure's readers
(:mod:`compare.readers`); this module adds what the paper's figures need on top: the case's
steady.csv row (the slip fit of Fig. 8), its profiles.csv and dense timeseries.csv, and the
continuum run's profiles.csv and model (summary.json ``effects``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from analysis.figures_io import folder_of
from analysis.readers import read_csv_checked, read_json_checked, require_columns
from compare.readers import read_continuum_run, read_dem_case

#: DEM profiles.csv columns the profile panels use (analysis/OUTPUTS.md)
DEM_PROFILE_COLUMNS = ("t", "y_mid", "n_disks", "vx", "gdot", "I", "phi", "tau_yx", "P", "eta",
                       "rheology_defined")
#: continuum profiles.csv columns (continuum/outputs.py)
CONTINUUM_PROFILE_COLUMNS = ("t", "y", "v", "gdot", "I", "phi", "tau", "P", "eta")
#: steady.csv columns of the slip fit (Fig. 8); v_ss, t_s, slip_scatter empty unless fit ok
SLIP_COLUMNS = ("theta_deg", "e_n", "slip_fit_ok", "slip_fit_reason", "v_ss", "t_s",
                "slip_scatter")


@dataclass
class DemTables:
    """One analysed DEM case: its angle, e_n and tables."""

    source: str
    theta: float
    e_n: float
    layer: pd.DataFrame
    steady: dict
    timeseries: pd.DataFrame
    profiles: pd.DataFrame


@dataclass
class ContinuumTables:
    """One continuum run: its angle, e_n, model label and tables."""

    source: str
    theta: float
    e_n: float
    model: str
    timeseries: pd.DataFrame
    profiles: pd.DataFrame
    ended_early: str = ""  # why the run ended before its t_final and steady state ('' if not)


def model_label(effects: dict) -> str:
    """Short name of a continuum model from summary.json ``effects`` (e.g. 'MK + N1')."""
    label = str(effects.get("rheology", "?")).upper()
    if effects.get("n1"):
        label += " + N1"
    elif label == "MK":
        label += ", no N1"
    if effects.get("dilation") is False:
        label += ", constant h"
    return label


def read_dem_tables(path: str | Path) -> DemTables:
    """Every table of an analysed case a paper figure reads: steady.csv (angle, e_n, slip
    fit), layer.csv (report times), timeseries.csv (dense) and profiles.csv."""
    folder = folder_of(path)
    case = read_dem_case(folder)
    require_columns(case.layer, ("v_slip",), str(folder / "layer.csv"))
    steady = read_csv_checked(folder / "steady.csv", SLIP_COLUMNS)
    return DemTables(source=case.source, theta=case.theta, e_n=case.e_n, layer=case.layer,
                     steady=steady.iloc[0].to_dict(),
                     timeseries=read_csv_checked(folder / "timeseries.csv", ("t",)),
                     profiles=read_csv_checked(folder / "profiles.csv", DEM_PROFILE_COLUMNS))


def read_continuum_tables(path: str | Path) -> ContinuumTables:
    """summary.json (angle, e_n, model), timeseries.csv and profiles.csv of a continuum run."""
    folder = folder_of(path)
    run = read_continuum_run(folder)
    require_columns(run.timeseries, ("v_slip",), str(folder / "timeseries.csv"))
    summary = read_json_checked(folder / "summary.json")
    effects = summary.get("effects")
    if not isinstance(effects, dict):
        raise ValueError(f"{folder / 'summary.json'}: missing mapping 'effects'")
    return ContinuumTables(
        source=run.source, theta=run.theta, e_n=run.e_n, model=model_label(effects),
        timeseries=run.timeseries,
        profiles=read_csv_checked(folder / "profiles.csv", CONTINUUM_PROFILE_COLUMNS),
        ended_early=ended_early(summary))


def ended_early(summary: dict) -> str:
    """'model limit (<kind>) at t = T' for a run the model ended (continuum/limits.py), ''
    for one that reached its steady state or t_final."""
    if summary.get("stop") != "model limit":
        return ""
    limit = summary.get("model_limit") or {}
    t_end = summary.get("t_end", limit.get("t"))
    when = f" at t = {float(t_end):.4g}" if isinstance(t_end, (int, float)) else ""
    return f"model limit ({limit.get('kind', 'unknown')}){when}"


def read_many(reader):
    """A Tables reader of a list of paths (``many=True``) from the reader of one."""

    def read(paths: list[Path]) -> list:
        return [reader(p) for p in paths]

    read.__doc__ = f"{reader.__name__} of every path given"
    return read
