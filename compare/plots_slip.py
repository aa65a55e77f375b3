"""Slip velocity against t with its exponential fit and scatter band (paper Figs. 8, 12d-f).

DEM symbols: every snapshot when timeseries.csv has ``v_slip`` (the dense series), else
layer.csv's report times. The fit v_ss (1 - exp(-t / t_s)) and its band
+- slip_scatter * v_ss come from steady.csv; a fit the analysis could not determine
(``slip_fit_ok = 0``) is not drawn and its ``slip_fit_reason`` is printed on the panel.

gids: ``dem:v_slip:theta<T>`` (``dense`` or ``report`` in the label), ``fit:v_slip:theta<T>``,
``band:v_slip:theta<T>``.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.case_files import AnalysedCase

from .plot_style import T_LABEL, empty_panel

FIT_COLOUR = "red"
BAND_COLOUR = "#a0522d"  # the paper's brown band


def exponential_slip(t: np.ndarray, v_ss: float, t_s: float) -> np.ndarray:
    """v_slip(t) = v_ss (1 - exp(-t / t_s)), the paper's fit of the base slip (Sec. IV)."""
    return v_ss * (1.0 - np.exp(-np.asarray(t, float) / t_s))


def slip_fit(steady: dict) -> tuple[float, float, float] | str:
    """(v_ss, t_s, slip_scatter) of a steady.csv row, or why there is none."""
    if steady.get("slip_fit_ok") != 1:
        return str(steady.get("slip_fit_reason") or "slip fit not determined")
    values = tuple(float(steady[k]) for k in ("v_ss", "t_s", "slip_scatter"))
    if not all(math.isfinite(v) for v in values) or values[1] <= 0:
        return f"slip fit flagged ok but v_ss, t_s, slip_scatter = {values}"
    return values


def dem_slip_points(case: AnalysedCase) -> tuple[np.ndarray, np.ndarray, str]:
    """(t, v_slip, 'dense' | 'report'): the dense series where the analysis writes it."""
    dense = case.timeseries
    if dense is not None and "v_slip" in dense.columns:
        rows = dense[["t", "v_slip"]].dropna()
        return rows["t"].to_numpy(float), rows["v_slip"].to_numpy(float), "dense"
    rows = case.layer[["t", "v_slip"]].dropna().sort_values("t")
    return rows["t"].to_numpy(float), rows["v_slip"].to_numpy(float), "report"


def draw_slip(ax, case: AnalysedCase | None, title: str) -> list[str]:
    """The slip panel of one case; returns notes (which DEM points, a missing fit)."""
    ax.set(xlabel=T_LABEL, ylabel="v_slip / sqrt(g d)", title=title)
    if case is None:
        empty_panel(ax, "no DEM case")
        return []
    key = f"theta{case.theta:g}"
    t, v, kind = dem_slip_points(case)
    size = 2.0 if kind == "dense" else 6.0
    (art,) = ax.plot(t, v, "o", ls="none", color="black", ms=size, mfc="none",
                     label=f"DEM ({'every snapshot' if kind == 'dense' else 'report times'})")
    art.set_gid(f"dem:v_slip:{key}")
    notes = [] if kind == "dense" else [
        "DEM slip at the report times only (timeseries.csv has no v_slip column yet)"]
    fit = slip_fit(case.steady)
    if isinstance(fit, str):
        empty_panel(ax, f"no exponential fit: {fit}", corner=True)
        notes.append(f"{case.theta:g} deg, e_n {case.e_n:g}: {fit}")
    else:
        v_ss, t_s, scatter = fit
        t_line = np.linspace(0.0, max(float(t.max()) if t.size else 0.0, 1e-9), 300)
        v_line = exponential_slip(t_line, v_ss, t_s)
        band = ax.fill_between(t_line, v_line - scatter * v_ss, v_line + scatter * v_ss,
                               color=BAND_COLOUR, alpha=0.35, lw=0,
                               label=f"+- {100 * scatter:.0f} % of v_ss")
        band.set_gid(f"band:v_slip:{key}")
        (art,) = ax.plot(t_line, v_line, "-", color=FIT_COLOUR, lw=1.5,
                         label=f"fit: v_ss = {v_ss:.3g}, t_s = {t_s:.3g}")
        art.set_gid(f"fit:v_slip:{key}")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=min(0.0, float(v.min()) if v.size else 0.0))
    ax.legend(fontsize=7, loc="lower right")
    return notes
