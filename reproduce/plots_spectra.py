"""Paper Figs. 19-21: the amplitude spectra of the steady flow (spectrum.csv of each case) and
their dominant peaks (steady.csv: ``<q>_f_peak``, ``<q>_A_peak``, ``<q>_verdict``), with the
dominant frequencies the paper states (0.09, 0.04, 0.02 at 30, 36, 42 deg for e_n = 0.5;
``reported.dominant_frequency_e05`` of chuteflow/data/paper_values.yaml) marked. A case the
analysis does not find steady (steady.csv ``is_steady = 0``; its spectrum is that of the last
quarter of the run) is marked in every panel: dashed with open triangles (Fig. 19), pale
symbols (Fig. 21), its panel title (Fig. 20); a footnote says why."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from string import ascii_lowercase
from typing import TYPE_CHECKING

import numpy as np

from analysis.case_files import AnalysedCase, case_reader, only_e_n
from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure
from chuteflow.paper import paper_values

from .plots_oscillations import STEADY_VERDICT, is_steady, not_steady_note, pale, unsteady_reason
from .stand_ins import add_note, legend, nearest, stand_in

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: quantity -> (colour, marker, label), as the paper draws them (Figs. 20, 21)
QUANTITIES = {"com_y": ("k", "o", "y_com"), "h_bulk": ("tab:red", "s", "h_bulk"),
              "ke": ("tab:blue", "^", "KE")}
PEAK_COLUMNS = tuple(f"{q}_{k}" for q in QUANTITIES for k in ("f_peak", "A_peak", "verdict"))
#: what the spectra of a case that is not steady are taken over (analysis/OUTPUTS.md)
NOT_STEADY_WINDOW = "spectrum of the last quarter of the run"
PAPER_E_N = 0.5
#: the paper's Fig. 20 angles and how far a stand-in may be from one
FIG20_ANGLES, STAND_IN_TOLERANCE = (30.0, 36.0, 42.0), 3.0


def paper_frequencies() -> dict[float, float]:
    """theta (deg) -> the dominant frequency the paper's text states (e_n = 0.5)."""
    table = paper_values()["reported"]["dominant_frequency_e05"]
    return {float(key.removeprefix("theta")): float(value) for key, value in table.items()}


def dominant(case: AnalysedCase, quantity: str) -> bool:
    return str(case.steady[f"{quantity}_verdict"]) == "dominant peak"


def _paper_lines(ax, e_n: float, angle: float | None = None) -> None:
    """The paper's frequencies as vertical dotted lines (only that of its ``angle`` if given)."""
    if abs(e_n - PAPER_E_N) > 1e-9:
        return
    for theta, f in paper_frequencies().items():
        if angle is None or abs(theta - angle) < 1e-9:
            line = ax.axvline(f, color="tab:green", ls=":", lw=1.2,
                              label=f"paper: f = {f:g} at {theta:g} deg")
            line.set_gid(f"paper:f:theta{theta:g}")


def _positive(case: AnalysedCase, f_max: float):
    spectrum = case.tables["spectrum"]
    return spectrum[(spectrum["f"] > 0) & (spectrum["f"] <= f_max)]


def plot_spectra(cases: Sequence[AnalysedCase], e_n: float, f_max: float) -> Figure:
    """Fig. 19: A(y_com) against f, one line per angle, log amplitude; dominant peaks marked.
    A case that is not steady: dashed, open triangle, ``(not steady)`` in its label.
    gids: ``spectrum:com_y:theta<a>``, ``peak:com_y:theta<a>``, ``paper:f:theta<a>``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 5.5))
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(cases)))
    for case, colour in zip(cases, colours, strict=True):
        rows = _positive(case, f_max)
        steady = is_steady(case)
        (line,) = ax.plot(rows["f"], rows["A_com_y"], "-" if steady else "--", color=colour,
                          lw=1.0, label=case.label + ("" if steady else " (not steady)"))
        line.set_gid(f"spectrum:com_y:theta{case.theta:g}")
        if dominant(case, "com_y"):
            (peak,) = ax.plot([float(case.steady["com_y_f_peak"])],
                              [float(case.steady["com_y_A_peak"])], "v", color=colour, ms=8,
                              mfc=colour if steady else "none")
            peak.set_gid(f"peak:com_y:theta{case.theta:g}")
    _paper_lines(ax, e_n)
    if cases:
        ax.set_yscale("log")
    ax.set(xlabel="f / sqrt(g/d)", ylabel="amplitude of y_com / d", xlim=(0, f_max))
    legend(ax, fontsize=7, ncol=2)
    ax.set_title(f"Fig. 19: spectra of the centre of mass y_com, e_n = {e_n:g} "
                 "(triangles: dominant peaks)", fontsize=10)
    fig.tight_layout()
    add_note(fig, [not_steady_note(cases, "dashed lines, open triangles", NOT_STEADY_WINDOW)
                   if cases else f"no DEM case of e_n = {e_n:g} in the config"])
    return fig


def _three_spectra(ax, case: AnalysedCase, e_n: float, f_max: float, wanted: float,
                   letter: str) -> None:
    rows = _positive(case, f_max)
    right = ax.twinx()
    for quantity, (colour, _, label) in QUANTITIES.items():
        target = right if quantity == "ke" else ax
        (line,) = target.plot(rows["f"], rows[f"A_{quantity}"], "-", color=colour, lw=1.0,
                              label=label)
        line.set_gid(f"spectrum:{quantity}:theta{case.theta:g}")
    _paper_lines(ax, e_n, wanted)
    ax.set(ylabel="amplitude of y_com, h_bulk / d", xlim=(0, f_max))
    right.set_ylabel("amplitude of KE / m g d", color="tab:blue")
    verdicts = ", ".join(f"{QUANTITIES[q][2]}: {'peak' if dominant(case, q) else 'no peak'}"
                         for q in QUANTITIES)
    paper = "" if abs(case.theta - wanted) < 1e-9 else f", standing for the paper's {wanted:g}"
    status = "" if is_steady(case) else (f"\nnot steady ({unsteady_reason(case)}): "
                                         f"{NOT_STEADY_WINDOW}")
    ax.set_title(f"({letter}) theta = {case.theta:g} deg{paper} ({verdicts}){status}",
                 fontsize=8, loc="left")


def plot_spectra_three(cases: Sequence[AnalysedCase], e_n: float, f_max: float,
                       angles: Sequence[float] = FIG20_ANGLES) -> Figure:
    """Fig. 20: y_com (black), h_bulk (red) and KE (blue, right ordinate) spectra at the
    paper's angles, or the config's nearest within 3 deg not shown already; one panel per
    angle that has a case, lettered as the paper's ((a) 30, (b) 36, (c) 42 deg), the others
    named in the footnote; without any, a statement instead of panels. A case that is not
    steady says so in its panel title. gids: ``spectrum:<q>:theta<a>``, ``missing``,
    ``note``."""
    chosen: list[tuple[str, float, AnalysedCase]] = []
    notes = []
    for letter, wanted in zip(ascii_lowercase, angles, strict=False):
        case = nearest(cases, lambda c: c.theta, wanted, STAND_IN_TOLERANCE,
                       exclude=[c for _, _, c in chosen])
        if case is None:
            notes.append(f"({letter}) paper's {wanted:g} deg: no case of e_n = {e_n:g} within "
                         f"{STAND_IN_TOLERANCE:g} deg in the config, panel left out")
            continue
        found = stand_in(wanted, case.theta)
        notes.append(found and f"({letter}) {found}")
        chosen.append((letter, wanted, case))
    plt = pyplot()
    title = f"Fig. 20: spectra of y_com (black), h_bulk (red), KE (blue, right), e_n = {e_n:g}"
    if not chosen:
        fig = plt.figure(figsize=(8, 3.0))
        fig.text(0.5, 0.55, f"no case of e_n = {e_n:g} within {STAND_IN_TOLERANCE:g} deg of "
                 f"the paper's {', '.join(f'{a:g}' for a in angles)} deg in the config: no "
                 "spectrum drawn", ha="center", va="center", fontsize=9, color="tab:red",
                 wrap=True, gid="missing")
        fig.suptitle(title, fontsize=10)
        add_note(fig, [f"the config's cases of e_n = {e_n:g}: "
                       f"{', '.join(f'{c.theta:g}' for c in cases)} deg" if cases else
                       f"no DEM case of e_n = {e_n:g} in the config"])
        return fig
    fig, axes = plt.subplots(len(chosen), 1, figsize=(8, 3.0 * len(chosen) + 0.6),
                             squeeze=False)
    for ax, (letter, wanted, case) in zip(axes[:, 0], chosen, strict=True):
        _three_spectra(ax, case, e_n, f_max, wanted, letter)
    axes[-1, 0].set_xlabel("f / sqrt(g/d)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    add_note(fig, notes)
    return fig


def _peak_points(ax, cases: Sequence[AnalysedCase], quantity: str, column: str) -> None:
    """One artist per (dominant peak or not, steady or not): open without a dominant peak,
    pale for a case that is not steady."""
    colour, marker, label = QUANTITIES[quantity]
    for is_dominant in (True, False):
        for steady in (True, False):
            pick = [c for c in cases
                    if dominant(c, quantity) == is_dominant and is_steady(c) == steady]
            if not pick:
                continue
            shade = colour if steady else pale(colour)
            why = [w for w, shown in (("no dominant peak", not is_dominant),
                                      ("not steady", not steady)) if shown]
            (line,) = ax.plot([c.theta for c in pick],
                              [float(c.steady[f"{quantity}_{column}"]) for c in pick], marker,
                              ls="none", ms=7, color=shade,
                              mfc=shade if is_dominant else "none",
                              label=label + (f" ({', '.join(why)})" if why else ""))
            line.set_gid(f"{column}:{quantity}" + ("" if is_dominant else ":not_dominant")
                         + ("" if steady else ":not_steady"))


def plot_peaks(cases: Sequence[AnalysedCase], e_n: float) -> Figure:
    """Fig. 21: (a) the peak frequency and (b) its amplitude against theta for y_com,
    h_bulk and KE (KE's amplitude on the right ordinate); open symbols: no dominant peak
    (the largest peak only); pale: a case that is not steady. gids:
    ``f_peak:<q>[:not_dominant][:not_steady]``, ``A_peak:<same>``, ``paper:f_peak``."""
    plt = pyplot()
    fig, (ax_f, ax_a) = plt.subplots(1, 2, figsize=(12, 4.8))
    for quantity in QUANTITIES:
        _peak_points(ax_f, cases, quantity, "f_peak")
    if abs(e_n - PAPER_E_N) < 1e-9:
        paper = paper_frequencies()
        (stars,) = ax_f.plot(list(paper), list(paper.values()), "*", color="tab:green", ms=12,
                             ls="none", label="paper (text)")
        stars.set_gid("paper:f_peak")
    ax_f.set(xlabel="theta / deg", ylabel="dominant frequency f / sqrt(g/d)")
    ax_f.set_title("(a)", loc="left", fontsize=10)
    legend(ax_f, fontsize=7)
    right = ax_a.twinx()
    for quantity in QUANTITIES:
        _peak_points(right if quantity == "ke" else ax_a, cases, quantity, "A_peak")
    ax_a.set(xlabel="theta / deg", ylabel="amplitude A of y_com, h_bulk / d")
    right.set_ylabel("amplitude A of KE / m g d", color="tab:blue")
    ax_a.set_title("(b)", loc="left", fontsize=10)
    handles = ax_a.get_legend_handles_labels()[0] + right.get_legend_handles_labels()[0]
    legend(ax_a, handles=handles, fontsize=7)
    fig.suptitle(f"Fig. 21: dominant frequency and amplitude against theta, e_n = {e_n:g}",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    notes = [] if cases else [f"no DEM case of e_n = {e_n:g} in the config"]
    missing = sorted(set(paper_frequencies()) - {c.theta for c in cases})
    if abs(e_n - PAPER_E_N) < 1e-9 and missing:
        notes.append("paper's angles not in the config: " + ", ".join(f"{a:g}" for a in missing))
    notes.append(not_steady_note(cases, "pale symbols", "peaks of the " + NOT_STEADY_WINDOW))
    add_note(fig, notes)
    return fig


def _options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--e-n", type=float, default=0.5, dest="e_n")


def _f_options(parser: argparse.ArgumentParser) -> None:
    _options(parser)
    parser.add_argument("--f-max", type=float, default=0.3, dest="f_max",
                        help="highest frequency drawn")


_SPECTRUM = case_reader(steady=(*PEAK_COLUMNS, *STEADY_VERDICT),
                        spectrum=("f", "A_com_y", "A_h_bulk", "A_ke"))
_HELP = "steady.csv of the DEM cases of one e_n (spectrum.csv beside each)"


def _f_max(value: float) -> float:
    if not value > 0:
        raise ValueError(f"--f-max must be > 0, got {value}")
    return value


@figure("fig19_spectra", Tables("cases", _SPECTRUM, many=True, flag="--cases", optional=True,
                                help=_HELP),
        options=_f_options, help="Fig. 19: spectra of the centre of mass over angles",
        workflow={"family": "dem", "e_n": 0.5, "cases": ["steady", "spectrum"]})
def fig19_spectra(cases: list[AnalysedCase] | None, e_n: float, f_max: float) -> Figure:
    return plot_spectra(only_e_n(cases or [], e_n), e_n, _f_max(f_max))


@figure("fig20_spectra_angles", Tables("cases", _SPECTRUM, many=True, flag="--cases",
                                       optional=True, help=_HELP),
        options=_f_options, help="Fig. 20: spectra of y_com, h_bulk, KE at 30, 36, 42 deg",
        workflow={"family": "dem", "e_n": 0.5, "cases": ["steady", "spectrum"]})
def fig20_spectra_angles(cases: list[AnalysedCase] | None, e_n: float, f_max: float) -> Figure:
    return plot_spectra_three(only_e_n(cases or [], e_n), e_n, _f_max(f_max))


@figure("fig21_dominant_peaks",
        Tables("cases", case_reader(steady=(*PEAK_COLUMNS, *STEADY_VERDICT)), many=True,
               flag="--cases", optional=True, help="steady.csv of the DEM cases of one e_n"),
        options=_options, help="Fig. 21: dominant frequency and amplitude against angle",
        workflow={"family": "dem", "e_n": 0.5, "cases": ["steady"]})
def fig21_dominant_peaks(cases: list[AnalysedCase] | None, e_n: float) -> Figure:
    return plot_peaks(only_e_n(cases or [], e_n), e_n)
