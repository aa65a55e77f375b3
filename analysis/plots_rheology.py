"""Steady bulk rheology of one e_n: mu(I), phi(I), N1/P(I), DEM points against laws (Figs. 1, 3a).

DEM points are the steady.csv rows of every angle (with their standard errors as error bars
when the ``*_err`` columns exist); curves are the fitted laws of a fit file and the paper's
laws (``chuteflow/data/paper_values.yaml``), both in the ``rheology:`` schema, evaluated with
the continuum's own functions (Eqs. 8-10; the N1/P law with the paper's literal switch at
I* as in Eq. 13, which is how the DEM data are binned).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.cli import parse_e_n
from chuteflow.figures import Tables, figure
from chuteflow.readers import require_columns
from continuum.laws import LAWS, law_names
from continuum.parameters import ParameterError, ParameterTable

from .case_files import read_steady_files
from .fit_files import FitFile, read_fit, read_paper
from .plots import Figure, plt

STEADY_COLUMNS = ("theta_deg", "I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk")
#: curve style per source: fit solid, paper dashed (colours: the law registry's)
STYLE = {"fit": "-", "paper": "--"}
#: one panel per kind of law: the steady.csv column and the axis label
PANELS = (("mu", "mu_bulk", "mu = |tau_yx| / P"), ("phi", "phi_bulk", "phi (bulk)"),
          ("n1", "N1_over_P_bulk", "N1 / P (bulk)"))


def laws_for(rheology: dict, e_n: float, source: str, strict: bool) -> dict[str, dict]:
    """Parameters of every law in ``rheology`` that has a row for ``e_n``.

    ``strict`` (a fit file): a law present only for other e_n values is an e_n mismatch
    and an error. Otherwise (the paper table) such a law is just absent.
    """
    table = ParameterTable(source=source, rheology=rheology)
    out: dict[str, dict] = {}
    for law in LAWS:
        if law not in rheology:
            continue
        try:
            out[law] = table.law(law, e_n)
        except ParameterError as exc:
            if not strict:
                continue
            known = table.e_n_values(law)
            if known:
                raise ValueError(f"{source}: rheology.{law} is for e_n = {', '.join(known)}, "
                                 f"not e_n = {e_n:g} (a fit of another e_n?)") from None
            raise ValueError(f"{source}: {exc}") from None
    return out


def _points(ax, frame: pd.DataFrame, column: str, gid: str, filled: bool) -> None:
    if len(frame) == 0:
        return
    err = f"{column}_err"
    yerr = frame[err].to_numpy(dtype=float) if err in frame.columns else None
    face = "k" if filled else "none"
    label = "DEM (steady)" if filled else "DEM (not steady: last window)"
    container = ax.errorbar(frame["I_bulk"], frame[column], yerr=yerr, fmt="o", ms=5,
                            mfc=face, mec="k", ecolor="0.4", capsize=2, ls="none", label=label)
    container.lines[0].set_gid(gid)


def _grid(law, frame: pd.DataFrame, inertial: np.ndarray, n_curve: int) -> np.ndarray:
    """The I range a law is drawn over: a law fitted up to some angle only (the linear law,
    theta <= 28 deg, Fig. 3a) over the I of those angles."""
    if law.fit_max_theta is None:
        return inertial
    low = frame[frame["theta_deg"] <= law.fit_max_theta]["I_bulk"]
    return np.linspace(0.0, 1.15 * float(low.max()), n_curve) if len(low) else inertial


def _law_line(ax, law, params: dict, source: str, grid: np.ndarray) -> None:
    (line,) = ax.plot(grid, law.curve(grid, params), STYLE[source], color=law.colour, lw=1.4,
                      label=f"{law.name} ({source})")
    line.set_gid(f"{source}:{law.name}")


def plot_rheology(
    steady: pd.DataFrame, e_n: float, fit: dict | None = None, paper: dict | None = None,
    fit_name: str = "fit", n_curve: int = 300, note: str = "",
) -> Figure:
    """Three panels (mu, phi, N1/P against I): DEM points, fitted laws (solid), paper's (dashed).

    ``steady``: one row per angle (steady.csv columns; ``*_err`` optional, ``is_steady``
    optional: not-steady rows are drawn open; no row at all draws the laws only, e.g. when
    every case was at rest). ``fit``/``paper``: ``rheology:`` mappings; ``note`` is added
    under the title (the cases left out).
    gids: ``dem:<col>`` (steady rows), ``dem:<col>:not_steady``, ``fit:<law>``,
    ``paper:<law>``.
    """
    require_columns(steady, STEADY_COLUMNS, "steady data")
    if not 0.0 < e_n <= 1.0:
        raise ValueError(f"e_n must be in (0, 1], got {e_n}")
    if "e_n" in steady.columns:
        other = steady[(steady["e_n"] - e_n).abs() > 1e-9]
        if len(other):
            raise ValueError(f"steady data contain e_n = {sorted(set(other['e_n']))}, "
                             f"the figure is for e_n = {e_n:g} only")
    sources = {}
    if fit is not None:
        sources["fit"] = laws_for(fit, e_n, fit_name, strict=True)
    if paper is not None:
        sources["paper"] = laws_for(paper, e_n, "paper table", strict=False)
    frame = steady.sort_values("I_bulk")
    if "is_steady" in frame.columns:
        good = frame[frame["is_steady"] == 1]
        bad = frame[frame["is_steady"] != 1]
    else:
        good, bad = frame, frame.iloc[0:0]
    i_max = float(frame["I_bulk"].max()) if len(frame) else 1.0  # no DEM point: laws only
    inertial = np.linspace(0.0, 1.15 * max(i_max, 1e-3), n_curve)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4))
    for ax, (kind, column, ylabel) in zip(axes, PANELS, strict=True):
        _points(ax, good, column, f"dem:{column}", True)
        _points(ax, bad, column, f"dem:{column}:not_steady", False)
        for source, found in sources.items():
            for name in law_names(kind):
                if name in found:
                    _law_line(ax, LAWS[name], found[name], source,
                              _grid(LAWS[name], frame, inertial, n_curve))
        ax.set(xlabel="I (bulk)", ylabel=ylabel)
        ax.legend(fontsize=7)
    for _, row in frame.iterrows():
        axes[0].annotate(f"{row['theta_deg']:g}", (row["I_bulk"], row["mu_bulk"]),
                         textcoords="offset points", xytext=(4, -9), fontsize=6)
    n_good = len(good)
    ranges = "".join(f" ({law.name} law: theta <= {law.fit_max_theta:g} deg only)"
                     for law in LAWS.values() if law.fit_max_theta is not None)
    fig.suptitle(f"steady bulk rheology, e_n = {e_n:g}: {len(frame)} angles "
                 f"({n_good} steady); solid: {fit_name}, dashed: paper{ranges}"
                 + (f"\n{note}" if note else ""), fontsize=10)
    fig.tight_layout()
    return fig


def _rheology_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--e-n", required=True, dest="e_n")
    parser.add_argument("--no-paper", action="store_true", dest="no_paper",
                        help="leave out the paper's laws")


@figure("rheology",
        Tables("steady", read_steady_files, many=True, help="steady.csv files, one per angle"),
        Tables("fit", read_fit, flag="--fit", optional=True,
               help="fit_en<e>.yaml of `analysis fit`"),
        options=_rheology_options,
        help="mu, phi, N1/P vs I: DEM points against fitted and paper laws (one e_n)")
def rheology_figure(steady: pd.DataFrame, fit: FitFile | None, e_n: str,
                    no_paper: bool) -> Figure:
    """The rheology figure of the CLI: the steady rows that have bulk values (the others
    named on stderr and under the title), the fit file checked for its e_n."""
    value = parse_e_n(e_n)
    left_out = [f"{Path(src).parent.name}: {why}" for src, why in
                zip(steady["source"], steady["left_out"], strict=True) if why]
    for line in left_out:
        print(f"[analysis] figure rheology: not plotted: {line}", file=sys.stderr)
    steady = steady[steady["left_out"] == ""]
    if fit is not None:
        fit.require_e_n(value, "the figure (--e-n)")
    paper = None if no_paper else read_paper().rheology
    note = f"not plotted: {'; '.join(left_out)}" if left_out else ""
    return plot_rheology(steady, value, fit.rheology if fit is not None else None, paper,
                         fit_name=fit.name if fit is not None else "no fit", note=note[:300])
