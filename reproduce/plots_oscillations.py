"""Paper Figs. 17 and 18: the steady flow's oscillations. Fig. 17: h_bulk(t) and y_com(t)
over a span of 200 time units from the start of the steady window, one line per angle.
Fig. 18: (a) Re from h_max (black circles) and h_bulk (red triangles) against I_bulk with a
log-scale inset; (b) v_slip / sqrt(g h_min) and, on the right ordinate, Delta h_bulk against
I_bulk (h_min: the settled bed's height). Every number is the analysis' own (steady.csv,
timeseries.csv); nothing is recomputed here but the one ratio v_slip / sqrt(h_min). A case
the analysis does not find steady (steady.csv ``is_steady = 0``) is drawn pale in Fig. 18,
with a footnote that says why."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from analysis.case_files import AnalysedCase, case_reader, flag, number, only_e_n
from chuteflow.dem_files import read_bed
from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure

from .stand_ins import add_note, legend
from .summary_table import flow_verdict

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

FIG17_PANELS = (("h_bulk", "h_bulk / d"), ("com_y", "y_com / d"))
#: the steady.csv columns that say whether (and why not) a case is steady
STEADY_VERDICT = ("is_steady", "at_rest", "steady_reason")
#: the share of white mixed into the colour of a case that is not steady (Figs. 18, 21)
PALE = 0.6


def is_steady(case: AnalysedCase) -> bool:
    """The analysis' verdict (summary.csv's ``flow``): steady.csv ``is_steady = 1``, and a
    flow at rest is not steady."""
    return flow_verdict(case.steady) == "steady"


def pale(colour: str | tuple[float, ...]) -> tuple[float, ...]:
    """``colour`` mixed with white: the symbols of a case that is not steady."""
    from matplotlib.colors import to_rgb  # lazy: matplotlib, only when drawn

    return tuple(PALE + (1.0 - PALE) * c for c in to_rgb(colour))


def unsteady_reason(case: AnalysedCase) -> str:
    """Why a case is not steady, short: the heads of steady.csv's ``steady_reason`` clauses
    (e.g. ``still drifts, too short`` or ``at rest``)."""
    heads: list[str] = []
    for clause in str(case.steady.get("steady_reason", "")).split(";"):
        head = clause.split(":")[0].split(" (")[0].strip()
        if head and head not in heads:
            heads.append(head)
    return ", ".join(heads) or "is_steady = 0"


def not_steady_note(cases: Sequence[AnalysedCase], marks: str, values: str) -> str:
    """'' if every case is steady, else the footnote that says which are not and why:
    ``<marks>: not steady (<values>): 20, 24 deg (still drifts, too short)``."""
    groups: dict[str, list[str]] = {}
    for case in cases:
        if not is_steady(case):
            groups.setdefault(unsteady_reason(case), []).append(f"{case.theta:g}")
    if not groups:
        return ""
    listed = "; ".join(f"{', '.join(angles)} deg ({why})" for why, angles in groups.items())
    return f"{marks}: not steady (steady.csv is_steady = 0; {values}): {listed}"


def by_steady(ax: Axes, cases: Sequence[AnalysedCase], x: Sequence[float],
              y: Sequence[float], gid: str, label: str, colour: str, **style) -> Line2D:
    """The points of the steady cases in ``colour`` (gid ``gid``; drawn empty when there is
    no case at all: the legend's symbol), and those of the others pale, labelled
    ``(not steady)``, gid ``<gid>:not_steady``. Returns the steady cases' artist, or the
    others' when every case is not steady."""
    steady = [is_steady(c) for c in cases]
    drawn: dict[bool, Line2D] = {}
    for wanted in [kind for kind in (True, False) if kind in steady] or [True]:
        pick = [k for k, ok in enumerate(steady) if ok == wanted]
        (drawn[wanted],) = ax.plot(
            [x[k] for k in pick], [y[k] for k in pick], ls="none",
            color=colour if wanted else pale(colour),
            label=label if wanted or label.startswith("_") else f"{label} (not steady)",
            **style)
        drawn[wanted].set_gid(gid if wanted else f"{gid}:not_steady")
    return drawn[True] if True in drawn else drawn[False]


def steady_start(case: AnalysedCase) -> float:
    """t_0 of Fig. 17: the start of the steady window (not steady: the spectra's window)."""
    key = "t_steady" if flag(case.steady, "is_steady") else "spectrum_t_start"
    value = number(case.steady, key)
    if value is None:
        raise ValueError(f"{case.folder / 'steady.csv'}: {key} is empty")
    return value


def plot_oscillations(cases: Sequence[AnalysedCase], span: float, e_n: float) -> Figure:
    """Fig. 17, two panels against t - t_0. gids: ``<column>:theta<a>``, ``note``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(cases)))
    short, unsteady = [], []
    for case, colour in zip(cases, colours, strict=True):
        t0 = steady_start(case)
        series = case.tables["timeseries"]
        rows = series[(series["t"] >= t0) & (series["t"] <= t0 + span)]
        if len(rows) == 0:
            short.append(f"{case.label}: 0")
            continue
        if float(rows["t"].max()) - t0 < span - 1e-6:
            short.append(f"{case.label}: {float(rows['t'].max()) - t0:.0f}")
        if not flag(case.steady, "is_steady"):
            unsteady.append(case.label)
        for ax, (column, _) in zip(axes, FIG17_PANELS, strict=True):
            (line,) = ax.plot(rows["t"] - t0, rows[column], "-", color=colour, lw=0.9,
                              label=f"{case.label} (t_0 = {t0:g})")
            line.set_gid(f"{column}:theta{case.theta:g}")
    for k, (ax, (_, label)) in enumerate(zip(axes, FIG17_PANELS, strict=True)):
        ax.set(xlabel="t - t_0 / sqrt(d/g)", ylabel=label)
        ax.set_title(f"({'ab'[k]})", loc="left", fontsize=10)
    legend(axes[0], fontsize=7)
    fig.suptitle(f"Fig. 17: steady oscillations of h_bulk and y_com, e_n = {e_n:g} "
                 f"(t_0: start of the steady window)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    notes = [] if cases else [f"no DEM case of e_n = {e_n:g} in the config"]
    if short:
        notes.append(f"shorter than the paper's {span:g} time units (run too short): "
                     + ", ".join(short))
    if unsteady:
        notes.append("not steady, last quarter of the run used: " + ", ".join(unsteady))
    add_note(fig, notes)
    return fig


def _fig17_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--e-n", type=float, default=0.5, dest="e_n")
    parser.add_argument("--span", type=float, default=200.0, help="time span drawn (paper: 200)")


@figure("fig17_oscillations",
        Tables("cases", case_reader(steady=("is_steady", "t_steady", "spectrum_t_start"),
                                    timeseries=("t", "h_bulk", "com_y")),
               many=True, flag="--cases", optional=True,
               help="steady.csv of the DEM cases of one e_n (timeseries.csv beside each)"),
        options=_fig17_options, help="Fig. 17: steady h_bulk(t) and y_com(t) oscillations",
        workflow={"family": "dem", "e_n": 0.5, "cases": ["steady", "timeseries"]})
def fig17_oscillations(cases: list[AnalysedCase] | None, e_n: float, span: float) -> Figure:
    if not (math.isfinite(span) and span > 0):
        raise ValueError(f"--span must be a positive number, got {span}")
    return plot_oscillations(only_e_n(cases or [], e_n), span, e_n)


def _bulk_cases(cases: Sequence[AnalysedCase]) -> tuple[list[AnalysedCase], list[str]]:
    usable = [c for c in cases if flag(c.steady, "bulk_defined") and not flag(c.steady, "at_rest")]
    return usable, [c.label for c in cases if c not in usable]


def _reynolds_panel(ax, cases: Sequence[AnalysedCase]) -> None:
    inset = ax.inset_axes((0.1, 0.5, 0.38, 0.42))
    x = [float(c.steady["I_bulk"]) for c in cases]
    for column, marker, colour, label in (("Re_hmax", "o", "k", "h = h_max"),
                                          ("Re_hbulk", "^", "tab:red", "h = h_bulk")):
        y = [float(c.steady[column]) for c in cases]
        by_steady(ax, cases, x, y, f"dem:{column}", label, colour, marker=marker, ms=7)
        by_steady(inset, cases, x, y, f"inset:{column}", "_nolegend_", colour, marker=marker,
                  ms=4)
    positive = [float(c.steady[k]) for c in cases for k in ("Re_hmax", "Re_hbulk")
                if float(c.steady[k]) > 0]
    if positive:
        inset.set_yscale("log")
    inset.set_title("log scale", fontsize=7)
    inset.tick_params(labelsize=6)
    ax.set(xlabel="I_bulk", ylabel="Re = rho_avg v_avg h / eta_avg")
    ax.set_title("(a)", loc="left", fontsize=10)
    legend(ax, fontsize=8, loc="lower right")


def _slip_panel(ax, cases: Sequence[AnalysedCase], h_min: float) -> None:
    x = [float(c.steady["I_bulk"]) for c in cases]
    slip = [float(c.steady["v_slip"]) / math.sqrt(h_min) for c in cases]
    line = by_steady(ax, cases, x, slip, "dem:v_slip_scaled", "v_slip / sqrt(g h_min)", "k",
                     marker="o", ms=7)
    ax.set(xlabel="I_bulk", ylabel="v_slip / sqrt(g h_min)")
    right = ax.twinx()
    dh = by_steady(right, cases, x, [float(c.steady["delta_h_bulk"]) for c in cases],
                   "dem:delta_h_bulk", "Delta h_bulk / d", "tab:red", marker="s", mfc="none",
                   ms=7)
    right.set_ylabel("Delta h_bulk / d", color="tab:red")
    ax.set_title(f"(b) h_min = {h_min:.4g} d (settled bed)", loc="left", fontsize=9)
    legend(ax, handles=[line, dh], fontsize=8, loc="upper left")


def plot_reynolds(cases: Sequence[AnalysedCase], h_min: float | None, e_n: float) -> Figure:
    """Fig. 18, two panels. gids: ``dem:Re_hmax``, ``dem:Re_hbulk``, ``inset:<same>``,
    ``dem:v_slip_scaled``, ``dem:delta_h_bulk``, ``note``; a case that is not steady: pale,
    ``<gid>:not_steady``."""
    plt = pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(12, 4.8))
    usable, left_out = _bulk_cases(cases)
    _reynolds_panel(ax_a, usable)
    notes = [] if cases else [f"no DEM case of e_n = {e_n:g} in the config"]
    if h_min is None:
        notes.append("no settled bed given: v_slip / sqrt(g h_min) not drawn")
        ax_b.set_title("(b)", loc="left", fontsize=10)
    else:
        _slip_panel(ax_b, usable, h_min)
    fig.suptitle(f"Fig. 18: Reynolds number, scaled slip and bulk-height oscillation range "
                 f"against I at steady state, e_n = {e_n:g}", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    if left_out:
        notes.append("left out (no bulk values: at rest or bulk undefined): "
                     + ", ".join(left_out))
    notes.append(not_steady_note(usable, "pale symbols", "end-of-run values: the last report "
                                 "window, Delta h_bulk the last quarter of the run"))
    add_note(fig, notes)
    return fig


def _fig18_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--e-n", type=float, default=0.5, dest="e_n")


@figure("fig18_reynolds",
        Tables("cases", case_reader(steady=("I_bulk", "Re_hmax", "Re_hbulk", "v_slip",
                                            "delta_h_bulk", "bulk_defined", *STEADY_VERDICT)),
               many=True, flag="--cases", optional=True,
               help="steady.csv of the DEM cases of one e_n"),
        Tables("bed", Path, flag="--bed", optional=True,
               help="the settled bed's folder (run.json: settled.h_max = h_min)"),
        options=_fig18_options, help="Fig. 18: Re, v_slip / sqrt(g h_min), Delta h_bulk vs I",
        workflow={"family": "dem", "e_n": 0.5, "cases": ["steady"], "bed": True})
def fig18_reynolds(cases: list[AnalysedCase] | None, bed: Path | None, e_n: float) -> Figure:
    h_min = read_bed(bed).settled_height if bed is not None else None
    return plot_reynolds(only_e_n(cases or [], e_n), h_min, e_n)
