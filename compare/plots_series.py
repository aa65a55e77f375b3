"""Layer averages against t (paper Figs. 6, 7, 10, 11d-f, 12a-c): DEM symbols against the
continuum twins' lines, one colour per angle.

DEM: large symbols at the report times (layer.csv); small dots where timeseries.csv has the
quantity densely (phi_bulk, and v_slip, v_avg, I_bulk once the analysis writes them).
Continuum: the twin's timeseries.csv (slip included, as in the paper).

gids: ``dem:<q>:theta<T>``, ``dem_dense:<q>:theta<T>``, ``continuum:<q>:theta<T>:<kind>``.
"""

from __future__ import annotations

from collections.abc import Sequence

from analysis.case_files import AnalysedCase
from continuum.run_files import RunFiles

from .matching import partners, sorted_cases
from .plot_style import LINESTYLES, T_LABEL, angle_colour, angle_marker, empty_panel, thinned

QUANTITIES = {
    "v_avg": "v_avg / sqrt(g d)",
    "I_bulk": "I_bulk",
    "phi_bulk": "phi_bulk",
    "v_slip": "v_slip / sqrt(g d)",
}


def draw_dense(ax, case: AnalysedCase, quantity: str, colour) -> None:
    """The case's dense series of ``quantity`` (timeseries.csv), if it has one, as small dots
    (at most 400, :func:`thinned`) to go under its report-window symbols; gid
    ``dem_dense:<quantity>:theta<T>``."""
    if quantity not in case.timeseries.columns:
        return
    rows = case.timeseries[["t", quantity]].dropna()
    rows = rows.iloc[thinned(len(rows))]
    (art,) = ax.plot(rows["t"], rows[quantity], ".", color=colour, ms=1.5, alpha=0.35)
    art.set_gid(f"dem_dense:{quantity}:theta{case.theta:g}")


def draw_series(ax, quantity: str, dem: Sequence[AnalysedCase] | None,
                lines: dict[str, Sequence[RunFiles] | None], *,
                with_lines: bool = True, legend: bool = False) -> list[str]:
    """One panel of ``quantity`` against t for every DEM case given and the continuum runs
    at its angle; returns notes on missing partners."""
    notes: list[str] = []
    cases = sorted_cases(dem)
    if not cases:
        empty_panel(ax, "no DEM case")
    for case in cases:
        colour, marker = angle_colour(case.theta), angle_marker(case.theta)
        key = f"theta{case.theta:g}"
        draw_dense(ax, case, quantity, colour)
        layer = case.layer[["t", quantity]].dropna().sort_values("t")
        (art,) = ax.plot(layer["t"], layer[quantity], marker, ls="none", color=colour, ms=6,
                         mec="black", mew=0.6, label=f"{case.theta:g} deg")
        art.set_gid(f"dem:{quantity}:{key}")
        if not with_lines:
            continue
        for kind, runs in lines.items():
            if runs is None:
                continue
            match = partners(case, runs)
            if not match:
                notes.append(f"{kind} lines: no continuum run at {case.theta:g} deg, "
                             f"e_n {case.e_n:g}")
            for run in match:
                ts = run.timeseries.sort_values("t")
                (art,) = ax.plot(ts["t"], ts[quantity], LINESTYLES[kind], color=colour,
                                 lw=1.3)
                art.set_gid(f"continuum:{quantity}:{key}:{kind}")
    ax.set(xlabel=T_LABEL, ylabel=QUANTITIES[quantity])
    ax.set_xlim(left=0.0)
    if legend and cases:
        ax.legend(fontsize=7, title="DEM", title_fontsize=7)
    return notes


def model_names(lines: dict[str, Sequence[RunFiles] | None]) -> str:
    """'lines: MK + N1 (solid), JFP (dashed)' from the runs given."""
    parts = []
    for kind, runs in lines.items():
        models = sorted({r.model for r in runs or []})
        if models:
            parts.append(f"{' / '.join(models)} ({kind})")
    return "lines: " + ", ".join(parts) if parts else "no continuum run given"


def split_at(cases: Sequence[AnalysedCase] | None, theta: float) -> tuple[list, list]:
    """Cases with theta >= ``theta`` (main panel) and with theta <= ``theta`` (inset)."""
    cases = sorted_cases(cases)
    return ([c for c in cases if c.theta >= theta - 1e-9],
            [c for c in cases if c.theta <= theta + 1e-9])

