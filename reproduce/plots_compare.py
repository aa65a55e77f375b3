"""The paper's figures that set the DEM against the continuum: Figs. 5-15.

Every figure takes ``--dem`` analysis folders (symbols), ``--solid`` continuum runs (the
figure's main model) and ``--dashed`` runs (the model it is set against), all optional: the
workflow (workflow/rules/paper_compare.smk) passes the config's cases at or nearest to the
paper's angles, and a figure draws what it is given and says on itself what the paper shows
that the config lacks (``--angles``: the paper's angles). The panels are drawn by
``compare.plots_profiles`` (against y), ``compare.plots_series`` (against t),
``compare.plots_slip`` (Fig. 8) and ``compare.plots_ablation`` (continuum against continuum,
Figs. 13-15): the DEM-against-continuum drawing of the workflow's comparison figure too.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from analysis.case_files import AnalysedCase, read_case
from chuteflow.figures import Tables, figure
from compare.matching import angles_text, missing_note, stand_in
from compare.plot_style import finish, legend, new_figure, panel_letters, thinned
from compare.plots_ablation import draw_ablation_profiles, draw_pairs, run_at
from compare.plots_profiles import draw_profiles, nearest_times, report_times, twin_lines
from compare.plots_series import draw_series, model_names, split_at
from compare.plots_slip import draw_slip
from continuum.run_files import RunFiles, read_run

#: what the figures read of each DEM case: the slip fit (Fig. 8) of steady.csv, layer.csv,
#: the dense timeseries.csv and profiles.csv (analysis/OUTPUTS.md)
DEM_TABLES = {
    "steady": ("slip_fit_ok", "slip_fit_reason", "v_ss", "t_s", "slip_scatter"),
    "layer": ("t", "v_avg", "I_bulk", "phi_bulk", "h_bulk", "h_max", "v_slip"),
    "timeseries": ("t",),
    "profiles": ("t", "y_mid", "n_disks", "vx", "gdot", "I", "phi", "tau_yx", "P", "eta",
                 "rheology_defined"),
}


def read_dem(paths: list[Path] | None) -> list[AnalysedCase]:
    """The DEM cases of a figure, every table it draws checked (analysis.case_files)."""
    tables = {name: columns for name, columns in DEM_TABLES.items() if name != "steady"}
    return [read_case(path, DEM_TABLES["steady"], **tables) for path in paths or ()]


def read_runs(paths: list[Path] | None) -> list[RunFiles]:
    """The continuum runs of a figure, their profiles.csv too (continuum.run_files)."""
    runs = [read_run(path) for path in paths or ()]
    for run in runs:
        run.require_profiles()
    return runs


INPUTS = (
    Tables("dem", read_dem, many=True, flag="--dem", optional=True,
           help="DEM analysis folders (or files in them): steady, layer, timeseries, profiles"),
    Tables("solid", read_runs, many=True, flag="--solid",
           optional=True, help="continuum runs drawn as solid lines (the figure's model)"),
    Tables("dashed", read_runs, many=True, flag="--dashed",
           optional=True, help="continuum runs drawn as dashed lines (the model compared)"),
)
SERIES = ("v_avg", "I_bulk", "phi_bulk", "v_slip")
PROFILE_NOTE = "symbols: DEM strip averages (profiles.csv: 1 d strips, 60 snapshots ending at t)"


def dem_notes(dem: Sequence[AnalysedCase] | None, quantities: Sequence[str]) -> list[str]:
    """What the DEM symbols of the series panels are: large, the report windows of
    layer.csv; dots, the dense timeseries.csv of the quantities it has (as draw_series draws
    it: at most 400 dots a case); the quantities it lacks have the report windows only."""
    cases = list(dem or ())
    if not cases:
        return []
    dense = [q for q in quantities if any(q in c.timeseries.columns for c in cases)]
    if not dense:
        return ["symbols: DEM report windows (layer.csv; timeseries.csv has none of "
                f"{', '.join(quantities)})"]
    counts = [len(c.timeseries[["t", q]].dropna()) for c in cases for q in dense
              if q in c.timeseries.columns]
    steps = sorted({thinned(n).step for n in counts})
    every = ("every snapshot" if steps == [1] else
             f"one in {'-'.join(map(str, sorted({steps[0], steps[-1]})))} snapshots")
    dt = float(np.median(np.diff(cases[0].timeseries["t"].to_numpy(float))))
    details = ["the dense phi_bulk takes its bulk band from h_bulk(t), centre-binned strips"
               if "phi_bulk" in dense else ""]
    only_windows = [q for q in quantities if q not in dense]
    if only_windows:
        details.append(f"{', '.join(only_windows)}: report windows only (timeseries.csv has "
                       "no such column)")
    return [f"symbols: DEM (large: report windows of layer.csv; dots: {every} of the dense "
            f"timeseries.csv, {dt:.3g} apart, of {', '.join(dense)})",
            "; ".join(d for d in details if d)]


def _angles(default: Sequence[float], name: str = "--angles", what: str = "the paper's angles"):
    def add(parser: argparse.ArgumentParser) -> None:
        parser.add_argument(name, type=float, nargs="+", default=list(default),
                            help=f"{what} (deg; default {angles_text(default)})")
    return add


def _profile_options(angle: float, paper_times: Sequence[float]):
    def add(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--angle", type=float, default=angle,
                            help=f"the paper's angle (deg; default {angle:g})")
        parser.add_argument("--paper-times", type=float, nargs="+", default=list(paper_times),
                            help="the paper's report times: the nearest report windows "
                                 "are drawn")
    return add


def _profiles_figure(fig_no: str, fields: Sequence[str], dem, solid, dashed, angle: float,
                     paper_times: Sequence[float], shape: tuple[int, int]):
    case, note = stand_in(dem, angle)
    fig, axes = new_figure(*shape)
    lines, notes = twin_lines(case, solid, dashed)
    times = nearest_times(report_times(case), paper_times) if case is not None else []
    notes = [note, *notes, *draw_profiles(axes, fields, case, lines, times)]
    if case is not None and (len(times) != len(paper_times) or any(
            abs(a - b) > 1e-6 for a, b in zip(times, sorted(paper_times), strict=True))):
        notes.append(f"times: the DEM report windows t = {angles_text(times)}, nearest to "
                     f"the paper's t = {angles_text(paper_times)}")
    legend(axes[0])
    panel_letters(axes)
    where = "" if case is None else f" at {case.theta:g} deg, e_n {case.e_n:g}"
    return finish(fig, f"Fig. {fig_no}: profiles{where}; DEM (symbols) against the "
                  f"continuum twin ({model_names(lines)})", [*notes, PROFILE_NOTE])


@figure("fig05_profiles_24deg", *INPUTS, options=_profile_options(24, (100, 200, 500)),
        help="Fig. 5: v, gdot, I, phi, tau, eta against y at 24 deg (JFP)",
        workflow={"family": "compare", "e_n": 0.5, "dem": {"nearest": [24]}, "solid": "twin:jfp"})
def fig05(dem=None, solid=None, dashed=None, angle=24.0, paper_times=(100, 200, 500)):
    """Paper Fig. 5: profiles at 24 deg, DEM against the JFP twin."""
    return _profiles_figure("5", ("v", "gdot", "I", "phi", "tau", "eta"), dem, solid, dashed,
                            angle, paper_times, (2, 3))


@figure("fig09_profiles_28deg", *INPUTS,
        options=_profile_options(28, (100, 200, 400, 2000)),
        help="Fig. 9: v, gdot, I, phi, tau, eta against y at 28 deg (MK + N1, JFP)",
        workflow={"family": "compare", "e_n": 0.5, "dem": {"nearest": [28]},
                  "solid": "twin:compare", "dashed": "twin:jfp"})
def fig09(dem=None, solid=None, dashed=None, angle=28.0, paper_times=(100, 200, 400, 2000)):
    """Paper Fig. 9: profiles at 28 deg, DEM against the MK + N1 (solid) and JFP twins."""
    return _profiles_figure("9", ("v", "gdot", "I", "phi", "tau", "eta"), dem, solid, dashed,
                            angle, paper_times, (2, 3))


def _series_figure(fig_no: str, dem, solid, dashed, angles: Sequence[float], e_n: str,
                   quantities: Sequence[str] = SERIES):
    fig, axes = new_figure(1, len(quantities))
    lines = {"solid": solid, "dashed": dashed}
    notes = [missing_note(f"e_n {e_n}", dem, angles)]
    for ax, q in zip(axes, quantities, strict=True):
        notes += draw_series(ax, q, dem, lines, with_lines=q != "v_slip", legend=ax is axes[0])
    panel_letters(axes)
    return finish(fig, f"Fig. {fig_no}: e_n {e_n}, DEM (symbols) against the continuum twins "
                  f"({model_names(lines)})",
                  [*notes, *dem_notes(dem, quantities),
                   "v_slip: DEM only, as in the paper" if "v_slip" in quantities else ""])


@figure("fig06_series_jfp_low", *INPUTS, options=_angles((16, 18, 20, 22, 24, 26, 28)),
        help="Fig. 6: v_avg, I_bulk, phi_bulk, v_slip against t, low angles (JFP)",
        workflow={"family": "compare", "e_n": 0.5, "dem": {"range": [16, 28]}, "solid": "twin:jfp"})
def fig06(dem=None, solid=None, dashed=None, angles=(16, 18, 20, 22, 24, 26, 28)):
    """Paper Fig. 6: e_n 0.5 at low to moderate angles, DEM against the JFP twins."""
    return _series_figure("6", dem, solid, dashed, angles, "0.5")


@figure("fig07_series_jfp_high", *INPUTS, options=_angles((30, 32, 34, 36)),
        help="Fig. 7: v_avg, I_bulk, phi_bulk, v_slip against t, 30-36 deg (JFP)",
        workflow={"family": "compare", "e_n": 0.5, "dem": {"range": [30, 36]}, "solid": "twin:jfp"})
def fig07(dem=None, solid=None, dashed=None, angles=(30, 32, 34, 36)):
    """Paper Fig. 7: e_n 0.5 at 30-36 deg, DEM against the JFP twins."""
    return _series_figure("7", dem, solid, dashed, angles, "0.5")


@figure("fig10_series_mk", *INPUTS, options=_angles((20, 24, 28)),
        help="Fig. 10: v_avg, I_bulk, phi_bulk against t (MK + N1 solid, JFP dashed)",
        workflow={"family": "compare", "e_n": 0.5, "dem": {"nearest": [20, 24, 28]},
                  "solid": "twin:compare", "dashed": "twin:jfp"})
def fig10(dem=None, solid=None, dashed=None, angles=(20, 24, 28)):
    """Paper Fig. 10: e_n 0.5 at three moderate angles, MK + N1 (solid) and JFP twins."""
    return _series_figure("10", dem, solid, dashed, angles, "0.5", SERIES[:3])


@figure("fig08_slip", *INPUTS, options=_angles((32, 36)),
        help="Fig. 8: v_slip against t with its exponential fit and scatter band",
        workflow={"family": "compare", "e_n": 0.5, "dem": {"nearest": [32, 36]}})
def fig08(dem=None, solid=None, dashed=None, angles=(32, 36)):
    """Paper Fig. 8: slip at 32 and 36 deg, e_n 0.5 (continuum runs are not used)."""
    fig, axes = new_figure(1, len(angles), width=5.2)
    notes = []
    for ax, angle in zip(axes, angles, strict=True):
        case, note = stand_in(dem, angle)
        title = f"{case.theta:g} deg, e_n {case.e_n:g}" if case else f"{angle:g} deg"
        notes += [note, *draw_slip(ax, case, title)]
    panel_letters(axes)
    return finish(fig, "Fig. 8: slip velocity, DEM (symbols), exponential fit (red) and "
                  "scatter band (brown, +- slip_scatter v_ss of steady.csv)", notes)


@figure("fig11_mk_36deg", *INPUTS, options=_angles((32, 34, 36, 38, 40)),
        help="Fig. 11: profiles at 36 deg and v_avg, I_bulk, phi_bulk against t, 32-40 deg",
        workflow={"family": "compare", "e_n": 0.5, "dem": {"nearest": [36], "range": [32, 40]},
                  "solid": "twin:compare", "dashed": "twin:jfp"})
def fig11(dem=None, solid=None, dashed=None, angles=(32, 34, 36, 38, 40)):
    """Paper Fig. 11: (a-c) v, I, phi against y at 36 deg; (d-f) series at 32-40 deg;
    MK + N1 (solid) and JFP (dashed) twins."""
    fig, axes = new_figure(2, 3)
    case, note = stand_in(dem, 36.0)
    lines, notes = twin_lines(case, solid, dashed)
    notes = [note, *notes, *draw_profiles(axes[:3], ("v", "I", "phi"), case, lines)]
    legend(axes[0])
    series_lines = {"solid": solid, "dashed": dashed}
    notes.append(missing_note("(d-f)", dem, angles))
    for ax, q in zip(axes[3:], SERIES[:3], strict=True):
        notes += draw_series(ax, q, dem, series_lines, legend=ax is axes[3])
    panel_letters(axes)
    return finish(fig, "Fig. 11: e_n 0.5, DEM (symbols) against the continuum twins "
                  f"({model_names(series_lines)})",
                  [*notes, PROFILE_NOTE, *dem_notes(dem, SERIES[:3])])


def _fig12_options(parser: argparse.ArgumentParser) -> None:
    _angles((20, 22, 24, 26, 28, 30, 34, 38, 42))(parser)
    parser.add_argument("--slip-angles", type=float, nargs=3, default=[34.0, 38.0, 42.0],
                        help="the paper's angles of the slip panels (d-f; default 34 38 42)")
    parser.add_argument("--inset-below", type=float, default=30.0,
                        help="angles up to this one go to the insets (deg; default 30)")


@figure("fig12_series_en01", *INPUTS, options=_fig12_options,
        help="Fig. 12: e_n 0.1 series (insets: low angles) and slip fits at 34, 38, 42 deg",
        workflow={"family": "compare", "e_n": 0.1,
                  "dem": {"nearest": [34, 38, 42], "range": [20, 42]}, "solid": "twin:compare"})
def fig12(dem=None, solid=None, dashed=None, angles=(20, 22, 24, 26, 28, 30, 34, 38, 42),
          slip_angles=(34, 38, 42), inset_below=30.0):
    """Paper Fig. 12: e_n 0.1, (a-c) v_avg, I_bulk, phi_bulk against t (main: high angles,
    insets: up to 30 deg), MK + N1 twins; (d-f) the slip with its fit and band."""
    fig, axes = new_figure(2, 3)
    lines = {"solid": solid, "dashed": dashed}
    high, low = split_at(dem, inset_below)
    notes = [missing_note("e_n 0.1", dem, angles)]
    for ax, q in zip(axes[:3], SERIES[:3], strict=True):
        notes += draw_series(ax, q, high, lines)
        if ax is axes[0] and high:
            ax.legend(fontsize=7, title="DEM", title_fontsize=7, loc="lower right")
        if low:
            inset = ax.inset_axes((0.14, 0.56, 0.36, 0.36) if q != "phi_bulk"
                                  else (0.6, 0.58, 0.37, 0.36))
            notes += draw_series(inset, q, low, lines, legend=False)
            if ax is axes[0]:
                inset.legend(fontsize=5, loc="lower right")
            inset.set(xlabel="", ylabel="", title=f"<= {inset_below:g} deg")
            inset.tick_params(labelsize=6)
            inset.title.set_fontsize(7)
    for ax, angle in zip(axes[3:], slip_angles, strict=True):
        case, note = stand_in(dem, angle)
        title = f"slip at {case.theta:g} deg" if case else f"slip at {angle:g} deg"
        notes += [note, *draw_slip(ax, case, title)]
    panel_letters(axes)
    return finish(fig, f"Fig. 12: e_n 0.1, DEM (symbols) against the continuum twins "
                  f"({model_names(lines)}); slip fits (d-f)",
                  [*notes, *dem_notes(dem, SERIES[:3])])


def v_avg_note(lines: dict[str, Sequence[RunFiles] | None]) -> str:
    """What the v_avg of Figs. 13 and 15 is, and how it relates to the paper's text's
    v_avg - v_slip."""
    runs = [run for group in lines.values() for run in group or ()]
    if not runs:
        return ""
    no_slip = not any(run.timeseries["v_slip"].to_numpy(float).any() for run in runs)
    return ("v_avg: the runs' depth average (1/h) int_0^h v dy (timeseries.csv), slip included"
            + ("; no run has slip (v_slip = 0), so it is the text's v_avg - v_slip too"
               if no_slip else "; the text's v_avg - v_slip is lower by the runs' v_slip"))


def report_times_notes(lines: dict[str, Sequence[RunFiles] | None]) -> list[str]:
    """What the lines of Figs. 13 and 15 join: a run's timeseries.csv, its densest output,
    holds one row per report time (continuum/OUTPUTS.md)."""
    counts = sorted({len(run.timeseries) for group in lines.values() for run in group or ()})
    if not counts:
        return []
    rows = f"{counts[0]}" if len(counts) == 1 else f"{counts[0]}-{counts[-1]}"
    return [f"lines join the runs' report times (dots): the {rows} rows of each run's "
            "timeseries.csv", "(a continuum run writes one row per report time and no denser "
            "series)"]


def _fig13_options(parser: argparse.ArgumentParser) -> None:
    _angles((20, 24, 28), "--angles-a", "the paper's angles of panel (a)")(parser)
    _angles((32, 36), "--angles-b", "the paper's angles of panel (b)")(parser)
    parser.add_argument("--t-max", type=float, default=None, help="end of the time axis")


@figure("fig13_constant_h", *INPUTS, options=_fig13_options,
        help="Fig. 13: v_avg against t, variable (solid) and constant h (dashed)",
        workflow={"family": "compare", "e_n": 0.5, "runs": [20, 24, 28, 32, 36],
                  "solid": "run:mk_n1", "dashed": "run:mk_const_h"})
def fig13(dem=None, solid=None, dashed=None, angles_a=(20, 24, 28), angles_b=(32, 36),
          t_max=None):
    """Paper Fig. 13: MK + N1 with variable (solid) against constant (dashed) layer height,
    e_n 0.5; the DEM is not used."""
    fig, axes = new_figure(1, 2, width=5.5)
    lines = {"solid": solid, "dashed": dashed}
    notes = (draw_pairs(axes[0], angles_a, lines, t_max)
             + draw_pairs(axes[1], angles_b, lines, t_max))
    panel_letters(axes)
    return finish(fig, "Fig. 13: e_n 0.5, variable (solid) against constant (dashed) layer "
                  "height", [*notes, v_avg_note(lines), *report_times_notes(lines)])


def _fig14_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--angle", type=float, default=36.0, help="angle (deg; default 36)")
    parser.add_argument("--times", type=float, nargs="+", default=[100, 500, 1000, 2000, 5000],
                        help="profile times (default 100 500 1000 2000 5000)")


@figure("fig14_constant_h_profiles", *INPUTS, options=_fig14_options,
        help="Fig. 14: v, I, phi, P against y at 36 deg, variable (solid) and constant h",
        workflow={"family": "compare", "e_n": 0.5, "runs": [36], "solid": "run:mk_n1",
                  "dashed": "run:mk_const_h"})
def fig14(dem=None, solid=None, dashed=None, angle=36.0, times=(100, 500, 1000, 2000, 5000)):
    """Paper Fig. 14: profiles of the variable (solid) and constant (dashed) layer height
    models at 36 deg, e_n 0.5; the DEM is not used."""
    fig, axes = new_figure(2, 2, width=5.0)
    lines = {"solid": run_at(solid, angle), "dashed": run_at(dashed, angle)}
    notes = draw_ablation_profiles(axes, ("v", "I", "phi", "P"), times, lines)
    legend(axes[0])
    panel_letters(axes)
    return finish(fig, f"Fig. 14: {angle:g} deg, e_n 0.5, variable (solid) against constant "
                  "(dashed) layer height", notes)


@figure("fig15_n1", *INPUTS, options=_angles((20, 24, 28, 30, 32)),
        help="Fig. 15: v_avg - v_slip against t with (solid) and without N1 (dashed)",
        workflow={"family": "compare", "e_n": 0.5, "runs": [20, 24, 28, 30, 32],
                  "solid": "run:mk_n1", "dashed": "run:mk_no_n1"})
def fig15(dem=None, solid=None, dashed=None, angles=(20, 24, 28, 30, 32)):
    """Paper Fig. 15: MK with (solid) against without (dashed) the N1 law, e_n 0.5."""
    fig, axes = new_figure(1, 1, width=6.5, height=4.5)
    lines = {"solid": solid, "dashed": dashed}
    notes = draw_pairs(axes[0], angles, lines)
    return finish(fig, "Fig. 15: e_n 0.5, MK with (solid) against without (dashed) N1",
                  [*notes, v_avg_note(lines), *report_times_notes(lines)])
