"""Readers for the figure CLI: every input file checked (exists, columns, e_n) before plotting."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from chuteflow.paper import PAPER_VALUES

from . import figures_case, readers
from .readers import read_csv_checked


def folder_of(path: str | Path) -> Path:
    """A run/analysis folder, or the folder of a file inside it (Snakemake passes files)."""
    p = Path(path)
    return p.parent if p.is_file() else p


def read_steady_files(paths: list[str | Path]) -> pd.DataFrame:
    """steady.csv files (one per angle), checked; ``left_out`` says why a row has no bulk
    values to plot ("" if it has)."""
    return readers.read_steady_files(paths)


def read_rheology_yaml(path: str | Path) -> dict:
    """The whole YAML of a fit file or of the paper table (needs a ``rheology:`` mapping)."""
    data = readers.read_yaml_checked(path, "fit file")
    if not isinstance(data.get("rheology"), dict):
        raise ValueError(f"{path}: no 'rheology:' mapping (schema of paper_values.yaml)")
    return data


def check_fit_e_n(data: dict, path: str | Path, e_n: float) -> None:
    """A fit file records its e_n in ``fit_info.e_n``; refuse another one."""
    info = data.get("fit_info") or {}
    if not isinstance(info, dict):
        raise ValueError(f"{path}: fit_info must be a mapping")
    try:
        fit_e_n = float(info["e_n"]) if "e_n" in info else None
    except (TypeError, ValueError):
        raise ValueError(f"{path}: fit_info.e_n = {info['e_n']!r} is not a number") from None
    if fit_e_n is not None and abs(fit_e_n - e_n) > 1e-9:
        raise ValueError(f"{path}: fit_info.e_n = {info['e_n']}, expected e_n = {e_n:g}")


def read_paper() -> dict:
    return read_rheology_yaml(PAPER_VALUES)["rheology"]


@dataclass
class CaseCsvs:
    """One analysed case read back from its CSVs (steady.csv as its single row)."""

    profiles: pd.DataFrame
    layer: pd.DataFrame
    timeseries: pd.DataFrame
    spectrum: pd.DataFrame
    steady: pd.Series


def read_case_tables(analysis_dir: str | Path) -> CaseCsvs:
    """The five CSVs of one analysed case (``python -m analysis case`` output)."""
    folder = folder_of(analysis_dir)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: analysis folder not found")
    steady = read_csv_checked(folder / "steady.csv", figures_case.STEADY_COLUMNS)
    if len(steady) != 1:
        raise ValueError(f"{folder / 'steady.csv'}: expected one row, got {len(steady)}")
    return CaseCsvs(
        profiles=read_csv_checked(folder / "profiles.csv", figures_case.PROFILE_COLUMNS),
        layer=read_csv_checked(folder / "layer.csv", figures_case.LAYER_COLUMNS),
        timeseries=read_csv_checked(folder / "timeseries.csv", figures_case.SERIES_COLUMNS),
        spectrum=read_csv_checked(folder / "spectrum.csv", ["f"] + [
            f"A_{q}" for q in figures_case.SPECTRUM_QUANTITIES]),
        steady=steady.iloc[0],
    )
