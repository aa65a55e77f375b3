"""The folder of one analysed DEM case (``python -m analysis case``): its contract, its one
record type and its one reader, which every consumer uses (the analysis' own figures and
fits, compare, reproduce).

The folder holds profiles.csv, layer.csv, timeseries.csv, spectrum.csv and steady.csv (one
row); their columns are declared here (``WRITTEN_COLUMNS``, documented in
analysis/OUTPUTS.md) and :mod:`analysis.case` writes exactly those. A consumer names the
tables and the columns it needs; each named column must be a declared one (a typo or a
renamed column fails at once), and every file is checked (exists, text, parses, has those
columns) before anything is computed or drawn: a problem is a ValueError or
FileNotFoundError naming the file.

:func:`read_steady_files` reads the steady.csv of many cases as one table for the fits.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.observables import analysis_columns
from chuteflow.readers import read_csv_checked

#: the tables of an analysis folder (<name>.csv)
CASE_TABLES = ("profiles", "layer", "timeseries", "spectrum", "steady")
# The columns of each table analysis/case.py writes (analysis/OUTPUTS.md), in their order;
# its ``write_case`` refuses a table that differs, so readers can rely on them.
#: a strip profile of one window (analysis/profiles.py), and profiles.csv: one per report time
PROFILE_COLUMNS = (
    "strip", "y_lo", "y_mid", "phi", "n_disks", "vx", "vy", "gdot",
    "sigma_xx_contact", "sigma_yy_contact", "tau_yx_contact",
    "sigma_xx_kinetic", "sigma_yy_kinetic", "tau_yx_kinetic",
    "sigma_xx", "sigma_yy", "tau_yx", "P", "N1", "mu", "I", "eta", "rheology_defined",
)  # fmt: skip
PROFILES_COLUMNS = ("t", *PROFILE_COLUMNS)
LAYER_COLUMNS = ("t", "h_max", "h_bulk", "v_avg", "v_slip", "phi_bulk", "I_bulk", "mu_bulk",
                 "P_bulk", "N1_over_P_bulk", "eta_bulk", "Re_hmax", "Re_hbulk",
                 "n_bulk_strips", "bulk_defined", "bulk_sparse", "has_contact_stress")
#: timeseries.csv: always these, then (when the case has them) phi_bulk from the density
#: series and the series.dat columns passed through
TIMESERIES_COLUMNS = ("t", *(c for c in analysis_columns("required") if c != "time"),
                      "h_bulk")
TIMESERIES_OPTIONAL = ("phi_bulk", *analysis_columns("passed"))
#: the series whose amplitude spectra spectrum.csv holds (A_<quantity>) and steady.csv rates
SPECTRUM_QUANTITIES = ("com_y", "h_bulk", "ke")
SPECTRUM_COLUMNS = ("f", *(f"A_{q}" for q in SPECTRUM_QUANTITIES))
PEAK_COLUMNS = tuple(f"{q}_{k}" for q in SPECTRUM_QUANTITIES
                     for k in ("verdict", "f_peak", "A_peak", "A_peak_err", "peak_power_ratio"))
STEADY_COLUMNS = (
    "theta_deg", "e_n", "is_steady", "at_rest", "t_steady", "steady_reason", "n_windows",
    "n_windows_sparse", "ke_steady", "ke_drift", "ke_drift_err", "trend_quantity", "trend_z",
    "trend_z_critical", "n_eff_series", "correlation_time", "n_eff_windows", "bulk_defined",
    "I_bulk", "I_bulk_err", "mu_bulk", "mu_bulk_err", "N1_over_P_bulk", "N1_over_P_bulk_err",
    "phi_bulk", "phi_bulk_err", "errors_determined", "errors_reason", "mu_bulk_I_cov",
    "phi_bulk_I_cov", "N1_over_P_bulk_I_cov", "P_bulk", "eta_bulk", "h_bulk", "Re_hmax",
    "Re_hbulk", "v_avg", "v_avg_err", "h_max", "v_slip", "v_ss", "v_ss_err", "t_s", "t_s_err",
    "v_ss_t_s_corr", "slip_scatter", "slip_fit_ok", "slip_fit_reason", "slip_fit_source",
    "spectrum_t_start", "h_bulk_series_source", "delta_h_bulk", *PEAK_COLUMNS,
)  # fmt: skip
#: the written columns of each case table: (always, when the case has them)
WRITTEN_COLUMNS = {"profiles": (PROFILES_COLUMNS, ()), "layer": (LAYER_COLUMNS, ()),
                   "timeseries": (TIMESERIES_COLUMNS, TIMESERIES_OPTIONAL),
                   "spectrum": (SPECTRUM_COLUMNS, ()),
                   "steady": (STEADY_COLUMNS, ("n_realisations",))}


def check_written_columns(name: str, columns: list[str]) -> None:
    """Refuse a case table whose columns are not the declared ones (a bug of this module)."""
    always, optional = WRITTEN_COLUMNS[name]
    extra = [c for c in columns[len(always):] if c not in optional]
    if columns[:len(always)] != list(always) or extra:
        raise AssertionError(f"{name}.csv: columns {columns}, declared {list(always)}"
                             + (f" then some of {list(optional)}" if optional else ""))


#: what a steady.csv row must give a rheology fit
STEADY_NEEDED = ("theta_deg", "I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk")
#: steady.csv columns that, when present, must be numbers too (the fits' errors and flags)
STEADY_OPTIONAL = ("e_n", "is_steady", "at_rest", "bulk_defined", "errors_determined",
                   "I_bulk_err", "mu_bulk_err",
                   "phi_bulk_err", "N1_over_P_bulk_err", "mu_bulk_I_cov", "phi_bulk_I_cov",
                   "N1_over_P_bulk_I_cov")
FLAGS = ("is_steady", "at_rest", "bulk_defined", "errors_determined")
#: steady.csv errors and covariances that are empty where ``errors_determined = 0``
WINDOW_ERROR_COLUMNS = ("I_bulk_err", "mu_bulk_err", "phi_bulk_err", "N1_over_P_bulk_err",
                        "v_avg_err", "mu_bulk_I_cov", "phi_bulk_I_cov", "N1_over_P_bulk_I_cov")


def folder_of(path: str | Path) -> Path:
    """The analysis folder named by ``path``: the folder itself or a file inside it
    (Snakemake passes files)."""
    p = Path(path)
    return p.parent if p.is_file() else p


@dataclass(frozen=True)
class AnalysedCase:
    """One analysed DEM case: its angle, e_n, steady.csv row and the tables read with it."""

    folder: Path
    theta: float
    e_n: float
    steady: pd.Series
    tables: Mapping[str, pd.DataFrame] = field(default_factory=dict)

    @property
    def source(self) -> str:
        return str(self.folder)

    @property
    def label(self) -> str:
        return f"{self.theta:g} deg"

    def table(self, name: str) -> pd.DataFrame:
        """A table read with the case (``read_case(..., name=columns)``)."""
        if name not in self.tables:
            raise ValueError(f"{self.folder}: {name}.csv was not read for this figure "
                             f"(read: {', '.join(sorted(self.tables)) or 'steady.csv only'})")
        return self.tables[name]

    @property
    def profiles(self) -> pd.DataFrame:
        return self.table("profiles")

    @property
    def layer(self) -> pd.DataFrame:
        return self.table("layer")

    @property
    def timeseries(self) -> pd.DataFrame:
        return self.table("timeseries")

    @property
    def spectrum(self) -> pd.DataFrame:
        return self.table("spectrum")


def _declared(name: str, columns: Sequence[str]) -> tuple[str, ...]:
    """``columns`` of table ``name``, each one the writer declares."""
    if name not in WRITTEN_COLUMNS:
        raise ValueError(f"no table {name!r} in an analysis folder ({', '.join(CASE_TABLES)})")
    always, optional = WRITTEN_COLUMNS[name]
    unknown = [c for c in columns if c not in always and c not in optional]
    if unknown:
        raise ValueError(f"{name}.csv has no column(s) {', '.join(unknown)} "
                         "(analysis/case.py WRITTEN_COLUMNS)")
    return tuple(columns)


def _steady_row(path: Path, columns: Sequence[str]) -> pd.Series:
    frame = read_csv_checked(path, _declared("steady", ("theta_deg", "e_n", *columns)))
    if len(frame) != 1:
        raise ValueError(f"{path}: expected one row (one case), got {len(frame)}")
    row = frame.iloc[0]
    for key in ("theta_deg", "e_n"):
        value = pd.to_numeric(row[key], errors="coerce")
        if not math.isfinite(value):
            raise ValueError(f"{path}: {key} = {row[key]!r} is not a number")
    return row


def read_case(path: str | Path, steady: Sequence[str] = (),
              **tables: Sequence[str]) -> AnalysedCase:
    """The case of an analysis folder (or a file in it): steady.csv (its angle, e_n and the
    ``steady`` columns; a file named instead of the folder, other than the case's other
    tables, is read as the steady table)
    and each table of ``tables`` (name -> the columns needed), e.g.
    ``read_case(folder, layer=("t", "v_avg"))``."""
    folder = folder_of(path)
    if not folder.exists():
        raise FileNotFoundError(f"{folder}: not found (an analysis folder or its steady.csv)")
    named = Path(path)
    others = {f"{name}.csv" for name in CASE_TABLES if name != "steady"}
    row = _steady_row(named if named.is_file() and named.name not in others else
                      folder / "steady.csv", steady)
    read = {name: read_csv_checked(folder / f"{name}.csv", _declared(name, columns))
            for name, columns in tables.items()}
    return AnalysedCase(folder, float(row["theta_deg"]), float(row["e_n"]), row, read)


def read_cases(paths: Iterable[str | Path], steady: Sequence[str] = (),
               **tables: Sequence[str]) -> list[AnalysedCase]:
    """:func:`read_case` of every path, sorted by e_n and angle; two folders of one
    (e_n, angle) are an error."""
    cases: dict[tuple[float, float], AnalysedCase] = {}
    for path in paths:
        case = read_case(path, steady, **tables)
        key = (case.e_n, case.theta)
        if key in cases:
            raise ValueError(f"{case.folder}: a second case of e_n = {case.e_n:g}, theta = "
                             f"{case.theta:g} deg (also {cases[key].folder})")
        cases[key] = case
    return [cases[key] for key in sorted(cases)]


def case_reader(steady: Sequence[str] = (), **tables: Sequence[str]
                ) -> Callable[[list[Path] | None], list[AnalysedCase]]:
    """A figure's ``Tables`` reader: :func:`read_cases` with these columns (no files: no
    cases)."""
    for name, columns in {"steady": steady, **tables}.items():
        _declared(name, columns)  # a wrong column fails when the figure is registered
    return lambda paths: read_cases(paths or (), steady, **tables)


def only_e_n(cases: Sequence[AnalysedCase], e_n: float) -> list[AnalysedCase]:
    """The cases, refused if one is of another e_n (the figure is for one e_n)."""
    other = [c for c in cases if abs(c.e_n - e_n) > 1e-9]
    if other:
        raise ValueError(f"{other[0].folder}: e_n = {other[0].e_n:g}, the figure is for "
                         f"e_n = {e_n:g} only")
    return list(cases)


def flag(row: pd.Series, name: str) -> bool:
    """A 0/1 column of steady.csv as a bool (absent: False)."""
    value = pd.to_numeric(row.get(name, 0), errors="coerce")
    return bool(value == 1)


def number(row: pd.Series, name: str) -> float | None:
    """A steady.csv value as a float; None for an empty cell (undefined, see its flag)."""
    value = pd.to_numeric(row.get(name), errors="coerce")
    return float(value) if value is not None and math.isfinite(value) else None


def _numeric(frame: pd.DataFrame, path: Path) -> pd.DataFrame:
    """The fit's columns as numbers; an unexpected gap or text is an error naming the cell."""
    out = frame.copy()
    for name in [c for c in (*STEADY_NEEDED, *STEADY_OPTIONAL) if c in out.columns]:
        values = pd.to_numeric(out[name], errors="coerce")
        text = values.isna() & out[name].notna()
        if text.any():
            row = int(np.argmax(text.to_numpy()))
            raise ValueError(f"{path}: row {row + 1}: {name} = {out[name].iloc[row]!r} is not "
                             "a number")
        if not np.isfinite(values.dropna().to_numpy(dtype=float)).all():
            raise ValueError(f"{path}: {name} holds an infinite value")
        out[name] = values
    for name in [f for f in FLAGS if f in out.columns]:
        bad = ~out[name].isin([0, 1])
        if bad.any():
            raise ValueError(f"{path}: {name} must be 0 or 1, got {out[name][bad].iloc[0]!r}")
    return out


def why_left_out(row: pd.Series) -> str | None:
    """Why a steady.csv row has no bulk rheology to fit (flags), or None if it has."""
    if "at_rest" in row and row["at_rest"] == 1:
        return "at rest: the flow stopped (not on the flowing branch of mu(I))"
    if "bulk_defined" in row and row["bulk_defined"] == 0:
        return "bulk undefined: no disk or no defined strip in the bulk band"
    return None


def read_steady_files(paths: Iterable[str | Path]) -> pd.DataFrame:
    """All rows of the steady.csv files, checked, with ``source`` and ``left_out`` columns.

    ``left_out`` is "" for a row a fit can use, else the reason it has no bulk rheology
    (:func:`why_left_out`). A file given twice, or a copy of one, is refused. A value the fit
    needs that is empty or not a number in a row whose flags do not explain it is an error
    naming the file, row and column (a corrupt or truncated file).
    """
    frames, seen = [], {}
    for path in map(Path, paths):
        frame = _numeric(read_csv_checked(path, STEADY_NEEDED), path)
        key = path.read_bytes()
        if key in seen:  # one case counted twice would weigh double in every fit
            same = "is given twice" if seen[key].resolve() == path.resolve() else (
                f"holds the same rows as {seen[key]} (one case given twice?)")
            raise ValueError(f"{path}: {same}")
        seen[key] = path
        frame["source"] = str(path)
        reasons = []
        for k, row in frame.iterrows():
            reason = why_left_out(row)
            no_errors = row.get("errors_determined", 1) == 0  # too few windows: no error
            gaps = [c for c in (*STEADY_NEEDED, *STEADY_OPTIONAL)
                    if c in frame.columns and pd.isna(row[c])
                    and not (no_errors and c in WINDOW_ERROR_COLUMNS)]
            if reason is None and gaps:
                raise ValueError(f"{path}: row {int(k) + 1}: {', '.join(gaps)} empty or NaN "
                                 "(a corrupt or truncated steady.csv?)")
            reasons.append(reason or "")
        frame["left_out"] = reasons
        frames.append(frame)
    if not frames:
        raise ValueError("no steady.csv given")
    return pd.concat(frames, ignore_index=True)
