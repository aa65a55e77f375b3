"""Result records built in memory, and written as their folders, for the tests that draw or
read them: an analysed DEM case (analysis.case_files) and a continuum run
(continuum.run_files), with only the tables a test gives."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from analysis.case_files import AnalysedCase
from continuum.run_files import TIMESERIES_COLUMNS, RunFiles


def analysed_case(theta: float, e_n: float, source: str, **tables: pd.DataFrame
                  ) -> AnalysedCase:
    """A case whose steady.csv row holds its angle and e_n only."""
    steady = pd.Series({"theta_deg": theta, "e_n": e_n})
    return AnalysedCase(Path(source), theta, e_n, steady, tables)


def continuum_run(theta: float, e_n: float, scene: str, timeseries: pd.DataFrame,
                  source: str | None = None) -> RunFiles:
    """A run with its summary's scene, angle and e_n, no profiles."""
    summary = {"scene": scene, "angle": theta, "e_n": e_n}
    return RunFiles(Path(source or scene), summary, timeseries, None)


def write_case_folder(folder: Path, case: AnalysedCase) -> Path:
    """steady.csv (angle, e_n) and every table of the case."""
    folder.mkdir(parents=True)
    for name, table in case.tables.items():
        table.to_csv(folder / f"{name}.csv", index=False)
    pd.DataFrame([case.steady]).to_csv(folder / "steady.csv", index=False)
    return folder


def write_run_folder(folder: Path, run: RunFiles) -> Path:
    """summary.json and timeseries.csv with every column the continuum writes (those the
    test's table lacks filled with 0)."""
    folder.mkdir(parents=True)
    table = run.timeseries.copy()
    for column in TIMESERIES_COLUMNS:
        if column not in table:
            table[column] = 0.0
    table.to_csv(folder / "timeseries.csv", index=False)
    (folder / "summary.json").write_text(json.dumps(run.summary))
    return folder
