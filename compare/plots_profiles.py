"""Profiles against y at the report times (paper Figs. 5, 9, 11a-c): DEM symbols (strip
averages of profiles.csv) against the continuum twin's lines at the same times.

gids: ``dem:<field>:t<T>`` and ``continuum:<field>:t<T>:<solid|dashed>``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from analysis.case_files import AnalysedCase
from analysis.plots_case import profile_rows
from continuum.run_files import RunFiles

from .matching import partners
from .plot_style import LINESTYLES, clip_dilute, empty_panel, time_style


@dataclass(frozen=True)
class ProfileField:
    """One profile panel: the DEM and continuum columns, the axis label, and which DEM strips
    carry the value (all with disks, or those with the rheology defined)."""

    dem: str
    continuum: str
    label: str
    select: str = "n_disks"
    clip: bool = False


FIELDS = {
    "v": ProfileField("vx", "v", "v_x / sqrt(g d)"),
    "gdot": ProfileField("gdot", "gdot", "gdot / sqrt(g/d)"),
    "I": ProfileField("I", "I", "I", "rheology_defined", clip=True),
    "phi": ProfileField("phi", "phi", "phi"),
    "tau": ProfileField("tau_yx", "tau", "tau_yx / (rho_p g d)"),
    "eta": ProfileField("eta", "eta", "eta / (rho_p sqrt(g d^3))", "rheology_defined"),
    "P": ProfileField("P", "P", "P / (rho_p g d)"),
}


def continuum_at(run: RunFiles, t: float):
    """The run's profile at time ``t`` (sorted by y), or None if it reports no such time."""
    rows = run.profiles[np.isclose(run.profiles["t"], t, rtol=0.0, atol=1e-6)]
    return rows.sort_values("y") if len(rows) else None


def report_times(dem: AnalysedCase) -> list[float]:
    return sorted(float(t) for t in dem.profiles["t"].unique())


def nearest_times(times: Sequence[float], wanted: Sequence[float] | None) -> list[float]:
    """For each of the paper's times the nearest report time, sorted, without repeats (all
    report times when the paper's are not given)."""
    if not wanted or not times:
        return sorted(times)
    return sorted({min(times, key=lambda t: (abs(t - w), t)) for w in wanted})


def draw_profiles(axes: Sequence, fields: Sequence[str], dem: AnalysedCase | None,
                  lines: dict[str, list[RunFiles]],
                  times: Sequence[float] | None = None) -> list[str]:
    """One panel per field: DEM symbols at the report ``times`` (default: all), continuum
    lines (``lines``: 'solid' and 'dashed' runs at the DEM case's angle) at the same times.
    Returns notes on what is missing."""
    if dem is None:
        for ax, name in zip(axes, fields, strict=True):
            empty_panel(ax, "no DEM case")
            ax.set(xlabel=FIELDS[name].label, ylabel="y / d")
        return []
    notes: list[str] = []
    times = report_times(dem) if times is None else times
    for ax, name in zip(axes, fields, strict=True):
        field = FIELDS[name]
        shown = []
        for k, t in enumerate(times):
            colour, marker = time_style(k)
            rows = profile_rows(dem.profiles, t, field.select)
            (art,) = ax.plot(rows[field.dem], rows["y_mid"], marker, ls="none", color=colour,
                             mfc="none", ms=4.5, label=f"DEM t = {t:g}")
            art.set_gid(f"dem:{name}:t{t:g}")
            shown.append(rows[field.dem].to_numpy(float))
            for kind, runs in lines.items():
                for run in runs:
                    prof = continuum_at(run, t)
                    if prof is None:
                        notes.append(f"{run.model}: no profile at t = {t:g} ({run.source})")
                        continue
                    (art,) = ax.plot(prof[field.continuum], prof["y"], LINESTYLES[kind],
                                     color=colour, lw=1.3,
                                     label=f"{run.model}" if k == 0 else None)
                    art.set_gid(f"continuum:{name}:t{t:g}:{kind}")
        off = field.clip and clip_dilute(ax, np.concatenate(shown) if shown else [])
        ax.set(xlabel=field.label + (" (dilute top off-scale)" if off else ""), ylabel="y / d")
    return notes


def twin_lines(dem: AnalysedCase | None, solid: Sequence[RunFiles] | None,
               dashed: Sequence[RunFiles] | None) -> tuple[dict, list[str]]:
    """The continuum runs at the DEM case's angle and e_n, and notes for a missing twin."""
    lines: dict[str, list[RunFiles]] = {"solid": [], "dashed": []}
    notes = []
    if dem is None:
        return lines, notes
    for kind, runs in (("solid", solid), ("dashed", dashed)):
        match = partners(dem, runs)
        lines[kind] = match
        if runs is not None and not match:
            notes.append(f"{kind} lines: no continuum run at {dem.theta:g} deg, "
                         f"e_n {dem.e_n:g}")
    return lines, notes
