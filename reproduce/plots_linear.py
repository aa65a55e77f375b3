"""Paper Fig. 3: (a) the DEM's steady mu(I) up to 28 deg with the linear fit
mu = tan(theta_r) + b I; (b-d) v_avg, I_bulk, phi_bulk against t, DEM symbols against the
one-term solution of Parez et al. (the paper's Sec. IV A) with the fit's parameters and the
DEM's steady h_s (h_bulk) and phi_s (phi_bulk), as the paper does. DEM symbols: the report
windows (layer.csv), and small dots of the dense series (timeseries.csv, at most 400 a case)
where it has the quantity (phi_bulk)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from analysis.case_files import AnalysedCase, case_reader, flag, number, only_e_n
from analysis.fit_files import FitFile, read_fit, read_paper
from analysis.plots_rheology import laws_for
from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure
from compare.plots_series import draw_dense
from continuum.laws import LAWS
from continuum.parez import paper_t1, parez_one_term_v_avg

from .stand_ins import add_note, legend

if TYPE_CHECKING:
    from matplotlib.figure import Figure

LINEAR = LAWS["linear"]
#: the paper's Fig. 3 (e_n = 0.5, theta <= 28 deg)
MAX_THETA = LINEAR.fit_max_theta
SERIES = (("v_avg", "v_avg / sqrt(g d)"), ("I_bulk", "I_bulk"), ("phi_bulk", "phi_bulk"))
#: what the dense DEM dots are, by quantity (timeseries.csv has no v_avg or I_bulk)
DENSE_LABELS = {"phi_bulk": "dense series (timeseries.csv,\nat most 400 dots; bulk band\n"
                            "from h_bulk(t))"}


def one_term_inertial_number(t: np.ndarray, theta_deg: float, tan_theta_r: float, b: float,
                             phi: float, h: float) -> np.ndarray:
    """I(t) of the one-term solution (Sec. IV A) with the hydrostatic pressure
    P = phi cos(theta) (h - y): uniform in y,
    I = (tan(theta) - tan(theta_r)) / b (1 - exp(-t / T1)), T1 the paper's."""
    t1 = paper_t1(theta_deg, b, phi, h)
    delta = math.tan(math.radians(theta_deg)) - tan_theta_r
    return delta / b * (1.0 - np.exp(-np.asarray(t, dtype=float) / t1))


def linear_parameters(fit: FitFile | None, e_n: float) -> tuple[dict, str, str]:
    """(tan_theta_r, b), where they come from, and why not the fit's (if not): the paper
    has its linear law for e_n = 0.5 only."""
    if fit is not None:
        found = laws_for(fit.rheology, e_n, fit.name, strict=True)
        if "linear" in found:
            return found["linear"], fit.name, ""
        why = f"{fit.name} has no linear law ({fit.skipped('linear') or 'not fitted'})"
    else:
        why = "no fit file given"
    paper = read_paper().rheology
    return laws_for(paper, 0.5, "paper", strict=False)["linear"], "paper (Fig. 3a)", why


def _mu_panel(ax, cases: Sequence[AnalysedCase], params: dict, source: str) -> list[AnalysedCase]:
    used = [c for c in cases if c.theta <= MAX_THETA + 1e-9 and not flag(c.steady, "at_rest")
            and flag(c.steady, "bulk_defined")]
    x = np.array([float(c.steady["I_bulk"]) for c in used])
    y = np.array([float(c.steady["mu_bulk"]) for c in used])
    (points,) = ax.plot(x, y, "o", color="k", ms=7, ls="none",
                        label=f"DEM, theta <= {MAX_THETA:g} deg")
    points.set_gid("dem:mu_bulk")
    grid = np.linspace(0.0, 1.2 * max([0.1, *x]), 100)
    (line,) = ax.plot(grid, LINEAR.curve(grid, params), "-", color=LINEAR.colour,
                      label=f"mu = {params['b']:.3g} I + {params['tan_theta_r']:.3g} ({source})")
    line.set_gid("law:linear")
    if not source.startswith("paper"):
        paper = laws_for(read_paper().rheology, 0.5, "paper", strict=False)["linear"]
        (line,) = ax.plot(grid, LINEAR.curve(grid, paper), "--", color="0.5",
                          label=f"paper: mu = {paper['b']:g} I + {paper['tan_theta_r']:g}")
        line.set_gid("paper:linear")
    ax.set(xlabel="I", ylabel="mu")
    legend(ax, fontsize=7)
    return used


def _series_panels(axes, cases: Sequence[AnalysedCase], params: dict) -> list[str]:
    """DEM symbols and the one-term lines of every case; returns the cases without a line."""
    plt = pyplot()
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(cases)))
    no_line = []
    t_end = max([1.0, *(float(c.tables["layer"]["t"].max()) for c in cases)])
    for case, colour in zip(cases, colours, strict=True):
        layer = case.tables["layer"]
        for ax, (column, _) in zip(axes, SERIES, strict=True):
            draw_dense(ax, case, column, colour)
            rows = layer[np.isfinite(layer[column].to_numpy(dtype=float))]
            (dem,) = ax.plot(rows["t"], rows[column], "o", color=colour, ls="none", ms=6,
                             mec="black", mew=0.5, label=f"DEM {case.label}")
            dem.set_gid(f"dem:{column}:theta{case.theta:g}")
        h_s, phi_s = number(case.steady, "h_bulk"), number(case.steady, "phi_bulk")
        if h_s is None or phi_s is None or not phi_s > 0:
            no_line.append(f"{case.label} (no steady h_bulk, phi_bulk)")
            continue
        if math.tan(math.radians(case.theta)) <= params["tan_theta_r"]:
            no_line.append(f"{case.label} (tan theta <= tan theta_r: no flow in the theory)")
            continue
        t = np.linspace(0.0, t_end, 300)
        args = (case.theta, params["tan_theta_r"], params["b"], phi_s, h_s)
        lines = (parez_one_term_v_avg(t, *args), one_term_inertial_number(t, *args),
                 np.full_like(t, phi_s))
        for ax, (column, _), values in zip(axes, SERIES, lines, strict=True):
            (line,) = ax.plot(t, values, "-", color=colour, lw=1.3)
            line.set_gid(f"parez:{column}:theta{case.theta:g}")
    for ax, (column, label) in zip(axes, SERIES, strict=True):
        ax.set(xlabel="t / sqrt(d/g)", ylabel=label)
        if column in DENSE_LABELS and any(column in c.tables["timeseries"] for c in cases):
            _dense_legend(ax, DENSE_LABELS[column])
    legend(axes[0], fontsize=7)
    return no_line


def _dense_legend(ax, dense_label: str) -> None:
    """A legend saying which DEM symbols are which: report windows and the dense series."""
    from matplotlib.lines import Line2D  # lazy: matplotlib, only when a figure is drawn

    handles = [Line2D([], [], marker="o", ls="none", color="0.5", mec="black", mew=0.5, ms=6,
                      label="report windows (layer.csv)"),
               Line2D([], [], marker=".", ls="none", color="0.3", ms=3, label=dense_label)]
    legend(ax, handles=handles, title="DEM", fontsize=7, title_fontsize=7, loc="upper right")


def plot_linear(cases: Sequence[AnalysedCase], params: dict, source: str, why_not_fit: str,
                e_n: float = 0.5) -> Figure:
    """2 x 2 panels (a) mu(I) with the linear law, (b-d) v_avg, I_bulk, phi_bulk vs t.
    gids: ``dem:mu_bulk``, ``law:linear``, ``dem:<col>:theta<a>``, ``parez:<col>:theta<a>``."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    flat = axes.ravel()
    used = _mu_panel(flat[0], cases, params, source)
    no_line = _series_panels(flat[1:], used, params)
    for k, ax in enumerate(flat):
        ax.set_title(f"({'abcd'[k]})", loc="left", fontsize=10)
    fig.suptitle(f"Fig. 3: linear mu(I) and the Parez one-term solution (lines) against the "
                 f"DEM (symbols), e_n = {e_n:g}, theta <= {MAX_THETA:g} deg", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    notes = [why_not_fit and f"{why_not_fit}: the paper's law drawn"]
    if not used:
        notes.append(f"no flowing DEM case of e_n = {e_n:g} with theta <= {MAX_THETA:g} deg "
                     "in the config")
    if no_line:
        notes.append("no theory line: " + ", ".join(no_line))
    add_note(fig, notes)
    return fig


def _options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--e-n", type=float, default=0.5, dest="e_n")


@figure("fig03_linear_rheology",
        Tables("cases", case_reader(steady=("I_bulk", "mu_bulk", "phi_bulk", "h_bulk"),
                                    layer=("t", "v_avg", "I_bulk", "phi_bulk"),
                                    timeseries=("t",)),
               many=True, flag="--cases", optional=True,
               help="steady.csv of the DEM cases of one e_n (layer.csv and timeseries.csv "
                    "beside each)"),
        Tables("fit", read_fit, flag="--fit", optional=True,
               help="the workflow's fit file of that e_n (its linear law)"),
        options=_options, help="Fig. 3: linear mu(I) fit, Parez one-term solution vs DEM",
        workflow={"family": "dem", "e_n": 0.5, "cases": ["steady", "layer", "timeseries"],
                  "fit": True})
def fig03_linear_rheology(cases: list[AnalysedCase] | None, fit: FitFile | None,
                          e_n: float) -> Figure:
    cases = only_e_n(cases or [], e_n)
    if fit is not None:
        fit.require_e_n(e_n, "the figure (--e-n)")
    params, source, why = linear_parameters(fit, e_n)
    return plot_linear(cases, params, source, why, e_n)
