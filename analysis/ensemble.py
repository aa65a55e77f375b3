"""Realisation ensembles: one case (e_n, angle) run on beds of different seeds, combined into
one steady.csv row (the same columns, so every reader of steady.csv takes it as it is).

* Which realisations: those whose case is steady, if they are a majority (then
  ``is_steady = 1``); otherwise all of them, flagged ``is_steady = 0``.
* Value of a quantity with an error column: the mean ``M`` of the realisations' means
  ``m_i`` (k of them).
* Its 1-sigma: the realisations are independent, so ``var(M) = var(m_i) / k``, and
  ``var(m_i)`` holds both a run's own noise and the bed-to-bed (realisation) spread. It is
  estimated by the larger of the seeds' sample variance ``s^2`` (times the Student factor
  squared, as for windows) and the runs' own mean variance ``mean(e_i^2)`` (which the
  spread of a few seeds can understate by chance): ``err = sqrt(max(t^2 s^2,
  mean(e_i^2)) / k)``. One realisation keeps its own error; without any own error and
  fewer than 3 seeds there is none (``errors_determined = 0``).
* Covariances with I (``*_I_cov``): on the footing of the error of the quantity, the
  realisations' sample covariance of (I, y) times the Student factor squared over ``k``
  where the spread gives the error, else ``mean(cov_i) / k``.
* Other numbers: the mean over the realisations used; slip-fit values over those whose fit
  is determined. Text columns: the first realisation's, the reasons rewritten to say what
  the ensemble holds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.atomic_io import blank_undefined, csv_text, write_files_atomic

from . import uncertainty
from .case import COV_COLUMNS, SLIP_COLUMNS, STEADY_BLANKS
from .case_files import (
    STEADY_COLUMNS,
    WINDOW_ERROR_COLUMNS,
    check_written_columns,
    read_steady_files,
)

#: steady.csv columns that may be empty in every row of a file (their flag says why)
STEADY_BLANK_COLUMNS = frozenset(c for columns in STEADY_BLANKS.values() for c in columns)
#: steady.csv errors a determined ensemble needs (the fits' and the figures')
NEEDED_ERRORS = ("I_bulk_err", "mu_bulk_err", "phi_bulk_err", "N1_over_P_bulk_err")
COVARIANCES = tuple(COV_COLUMNS.values())


def combined_error(means: np.ndarray, errors: np.ndarray) -> float:
    """1-sigma of the mean of ``means`` over independent realisations with their own
    ``errors`` (NaN where a run has none): module docstring."""
    m = np.asarray(means, dtype=float)
    e = np.asarray(errors, dtype=float)
    defined = np.isfinite(m)  # a realisation without the value (bulk undefined) has no say
    m, e = m[defined], e[defined]
    k = m.size
    if k == 0:
        return math.nan
    if k == 1:
        return float(e[0])
    spread_var, own_var = _variances(m, e)
    if k < uncertainty.MIN_WINDOWS:
        return math.sqrt(max(spread_var, own_var) / k) if math.isfinite(own_var) else math.nan
    return math.sqrt(max(spread_var, own_var if math.isfinite(own_var) else 0.0) / k)


def _variances(means: np.ndarray, errors: np.ndarray) -> tuple[float, float]:
    """The seeds' sample variance times the Student factor squared (``means``: two or more),
    and the runs' own mean variance (NaN where no run has an error)."""
    own = errors[np.isfinite(errors)]
    spread = float(np.var(means, ddof=1)) * uncertainty.student_factor(means.size) ** 2
    return spread, float(np.mean(own ** 2)) if own.size else math.nan


def _spread_dominates(means: np.ndarray, errors: np.ndarray) -> bool:
    """Whether :func:`combined_error` takes the seeds' spread (not the runs' own errors)."""
    if means.size < 2:
        return False
    spread_var, own_var = _variances(means, errors)
    return not math.isfinite(own_var) or spread_var >= own_var


def combined_covariance(rows: pd.DataFrame, column: str) -> float:
    """Covariance of the ensemble means of I_bulk and ``column``, on the footing of their
    errors: the realisations' sample covariance (Student factor squared) / k where the spread
    gives the error of ``column``, else the mean of their own covariances / k."""
    rows = rows[np.isfinite(rows[column].to_numpy(dtype=float))]
    k = len(rows)
    means = rows[column].to_numpy(dtype=float)
    if _spread_dominates(means, rows[f"{column}_err"].to_numpy(dtype=float)):
        if k < uncertainty.MIN_WINDOWS:
            return math.nan
        return uncertainty.window_covariance(rows["I_bulk"], means, float(k))
    own = rows[f"{column}_I_cov"].dropna()
    return float(own.mean()) / k if len(own) else math.nan


def _used(rows: pd.DataFrame) -> tuple[pd.DataFrame, bool, str]:
    steady = rows[rows["is_steady"] == 1]
    k = len(rows)
    if 2 * len(steady) > k:
        return steady, True, f"ensemble of {len(steady)} steady of {k} realisations"
    return rows, False, (f"not steady: {len(steady)} of {k} realisations steady (the ensemble "
                         "of all of them, their last windows where not steady)")


def combine(rows: pd.DataFrame) -> pd.DataFrame:
    """The ensemble row of one case's realisations (``rows``: their steady.csv rows)."""
    if len(rows) == 0:
        raise ValueError("an ensemble needs at least one realisation")
    for column in ("theta_deg", "e_n"):
        if rows[column].nunique() != 1:
            raise ValueError(f"realisations of one case differ in {column}: "
                             f"{sorted(rows[column].unique())}")
    used, steady, reason = _used(rows)
    k = len(used)
    slip_ok = used[used["slip_fit_ok"] == 1]
    out: dict = {}
    for column in STEADY_COLUMNS:
        if column.endswith("_err") and column[:-4] in rows.columns:
            continue  # with its value, below
        source = slip_ok if column in SLIP_COLUMNS else used
        values = source[column]
        if not pd.api.types.is_numeric_dtype(values):
            out[column] = str(used[column].iloc[0])
        elif column.endswith("_I_cov"):
            out[column] = combined_covariance(used, column[: -len("_I_cov")])
        elif f"{column}_err" in rows.columns:
            out[column] = float(values.mean()) if len(values) else math.nan
            out[f"{column}_err"] = (combined_error(values.to_numpy(), source[f"{column}_err"])
                                    if len(values) else math.nan)
        else:
            out[column] = float(values.mean()) if len(values) else math.nan
    out.update(is_steady=int(steady), at_rest=int((rows["at_rest"] == 1).all()),
               bulk_defined=int((used["bulk_defined"] == 1).any()),
               slip_fit_ok=int(len(slip_ok) > 0), n_windows=int(used["n_windows"].sum()),
               n_windows_sparse=int(used["n_windows_sparse"].sum()),
               steady_reason=f"{reason}: " + "; ".join(rows["steady_reason"].astype(str)))
    missing = [c for c in (*NEEDED_ERRORS, *COVARIANCES) if not math.isfinite(out[c])]
    out["errors_determined"] = int(not missing and out["bulk_defined"] == 1)
    out["errors_reason"] = (f"determined: {k} realisations, spread and own errors combined"
                            if out["errors_determined"] else
                            f"not determined: {', '.join(missing) or 'bulk'} of {k} "
                            "realisation(s)")
    if not out["errors_determined"]:
        for column in WINDOW_ERROR_COLUMNS:
            out[column] = math.nan
    frame = pd.DataFrame([out])[list(STEADY_COLUMNS)]
    frame["n_realisations"] = k
    return frame


def write_ensemble(paths: Sequence[str | Path], out: str | Path) -> Path:
    """Combine the steady.csv files ``paths`` (one case, one per seed) into ``out``."""
    rows = read_steady_files(paths)
    for path, frame in rows.groupby("source", sort=False):
        # a column one file lacks reads as empty in its rows of the concatenation
        missing = [c for c in STEADY_COLUMNS if c not in frame.columns
                   or (frame[c].isna().all() and c not in STEADY_BLANK_COLUMNS)]
        if missing:
            raise ValueError(f"{path}: lacks column(s) {', '.join(missing)} (written by an "
                             "older analysis? rerun it)")
    rows = rows.drop(columns=["source", "left_out"])
    frame = combine(rows)
    check_written_columns("steady", list(frame.columns))
    text = csv_text(blank_undefined(frame, STEADY_BLANKS), out)
    return write_files_atomic({out: text})[0]
