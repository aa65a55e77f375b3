"""One DEM case at a glance: profiles per report time, dense series, amplitude spectra.

Inputs are the analysis tables of one case (analysis/OUTPUTS.md): profiles.csv (v, phi, I, mu
against y at each report time, as in the paper's Figs. 5, 9, 11a-c), timeseries.csv (KE,
com_y, heights), layer.csv (v_avg at the report times), spectrum.csv and steady.csv (the
dominant peak or the 'no dominant peak' verdict of each spectrum, Figs. 16-17).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.figures import Tables, figure
from chuteflow.readers import require_columns

from .case_files import PEAK_COLUMNS, SPECTRUM_COLUMNS, SPECTRUM_QUANTITIES, read_case
from .plots import Figure, plt

#: the columns of each table of the case that the figure draws (analysis/case_files.py)
NEEDED = {
    "profiles": ("t", "y_mid", "n_disks", "vx", "phi", "I", "mu", "rheology_defined"),
    "layer": ("t", "v_avg"),
    "timeseries": ("t", "ke", "com_y"),
    "spectrum": SPECTRUM_COLUMNS,
    "steady": ("theta_deg", "e_n", "is_steady", "t_steady", "spectrum_t_start", *PEAK_COLUMNS),
}
#: profile panels: column, axis label, rows used (all strips with disks, or rheology defined)
PROFILE_PANELS = (
    ("vx", "v_x / sqrt(g d)", "n_disks"),
    ("phi", "phi", "n_disks"),
    ("I", "I", "rheology_defined"),
    ("mu", "mu", "rheology_defined"),
)


def profile_rows(profiles: pd.DataFrame, t: float, select: str) -> pd.DataFrame:
    """Strips of report time ``t`` that carry data: disks present, or mu and I defined."""
    at_t = profiles[profiles["t"] == t]
    keep = at_t[select] > 0 if select == "n_disks" else at_t[select] == 1
    return at_t[keep].sort_values("y_mid")


def _clip_dilute(ax, profiles: pd.DataFrame, column: str, label: str) -> None:
    """Keep the dilute top strips (P -> 0, I -> large) from squashing the layer's profile:
    x axis up to 1.3 x the 90th percentile; the data are all plotted, some off-scale."""
    values = profiles.loc[profiles["rheology_defined"] == 1, column].to_numpy(dtype=float)
    if values.size == 0:
        return
    top = 1.3 * float(np.percentile(values, 90))
    if top > 0 and top < float(values.max()):
        ax.set_xlim(min(0.0, float(values.min())), top)
        ax.set_xlabel(f"{label} (dilute surface strips off-scale)")


def _mark_time(ax, t: float, gid: str, colour: str, label: str) -> None:
    line = ax.axvline(t, color=colour, ls=":", lw=1, label=label)
    line.set_gid(gid)


def verdict_text(steady: Mapping, quantity: str) -> str:
    """'dominant peak f = ..., A = ...' or 'no dominant peak (...)' from steady.csv."""
    verdict = str(steady[f"{quantity}_verdict"])
    f_peak = float(steady[f"{quantity}_f_peak"])
    a_peak = float(steady[f"{quantity}_A_peak"])
    ratio = float(steady[f"{quantity}_peak_power_ratio"])
    if verdict == "dominant peak":
        return f"dominant peak: f = {f_peak:.3g}, A = {a_peak:.3g} (power ratio {ratio:.3g})"
    if int(pd.to_numeric(steady.get("at_rest", 0), errors="coerce") or 0) == 1:
        return f"{verdict}: at rest (largest: f = {f_peak:.3g}, A = {a_peak:.3g})"
    if f_peak == 0 and a_peak == 0 and ratio == 0:
        return f"{verdict}: the series has no variance"
    return f"{verdict} (largest: f = {f_peak:.3g}, power ratio {ratio:.3g}; dominant needs > 1)"


def _value(value: object, undefined: str = "undefined") -> str:
    """A steady.csv number; an empty cell (read as NaN) is a value the analysis left undefined."""
    number = pd.to_numeric(value, errors="coerce")
    return undefined if pd.isna(number) else f"{float(number):.4g}"


def summary_lines(steady: Mapping) -> list[str]:
    """The text panel's bulk values and slip fit; empty cells say 'undefined' / why not."""
    lines = [f"{key} = {_value(steady[key])}"
             for key in ("I_bulk", "phi_bulk", "mu_bulk", "v_avg", "h_max", "Re_hmax")
             if key in steady]
    ok = pd.to_numeric(steady.get("slip_fit_ok", 1), errors="coerce")
    if ok == 1:
        lines += [f"{key} = {_value(steady[key])}" for key in ("v_ss", "t_s") if key in steady]
    else:
        reason = str(steady.get("slip_fit_reason") or "not determined")
        lines.append("slip fit v_ss, t_s:")
        lines += ["  " + reason[k:k + 44] for k in range(0, len(reason), 44)]
    return lines


def _profile_row(axes, profiles: pd.DataFrame) -> None:
    """Row 1: v, phi, I, mu against y at every report time."""
    times = sorted(profiles["t"].unique())
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(times), 1)))
    for ax, (column, label, select) in zip(axes, PROFILE_PANELS, strict=True):
        for t, colour in zip(times, colours, strict=True):
            rows = profile_rows(profiles, t, select)
            (line,) = ax.plot(rows[column], rows["y_mid"], "o-", ms=3, color=colour,
                              label=f"t = {t:g}")
            line.set_gid(f"profile:{column}:t{t:g}")
        ax.set(xlabel=label, ylabel="y / d")
        if select == "rheology_defined":
            _clip_dilute(ax, profiles, column, label)
    axes[0].legend(fontsize=7)


def _series_row(axes, layer: pd.DataFrame, timeseries: pd.DataFrame, steady: Mapping) -> None:
    """Row 2: KE, com_y, velocities and heights against t, with the steady and spectrum
    windows marked."""
    ax_ke, ax_com, ax_v, ax_h = axes
    t_series = timeseries["t"]
    for ax, column, label in ((ax_ke, "ke", "KE per disk / m g d"),
                              (ax_com, "com_y", "centre of mass y / d")):
        (line,) = ax.plot(t_series, timeseries[column], "-", lw=0.8, color="k")
        line.set_gid(f"series:{column}")
        ax.set(xlabel="t / sqrt(d/g)", ylabel=label)
    if "vcom_x" in timeseries.columns:
        (line,) = ax_v.plot(t_series, timeseries["vcom_x"], "-", lw=0.8, color="0.6",
                            label="v_com,x (mass-weighted, dense)")
        line.set_gid("series:vcom_x")
    (line,) = ax_v.plot(layer["t"], layer["v_avg"], "o", color="tab:red",
                        label="v_avg = (1/h_max) int v_x dy")
    line.set_gid("layer:v_avg")
    ax_v.set(xlabel="t / sqrt(d/g)", ylabel="velocity / sqrt(g d)")
    ax_v.legend(fontsize=7)
    for column, colour in (("h_max", "tab:blue"), ("h_bulk", "tab:orange")):
        if column in timeseries.columns:
            (line,) = ax_h.plot(t_series, timeseries[column], "-", lw=0.8, color=colour,
                                label=column)
            line.set_gid(f"series:{column}")
    ax_h.set(xlabel="t / sqrt(d/g)", ylabel="height / d")
    ax_h.legend(fontsize=7)
    for ax in axes:
        if int(steady["is_steady"]) == 1:
            _mark_time(ax, float(steady["t_steady"]), "mark:t_steady", "tab:green",
                       "steady from")
        _mark_time(ax, float(steady["spectrum_t_start"]), "mark:spectrum_t_start", "tab:purple",
                   "spectrum window")


def _spectrum_row(axes, spectrum: pd.DataFrame, steady: Mapping) -> None:
    """Row 3: the spectra of com_y, h_bulk and KE with the peak or the verdict; a summary."""
    positive = spectrum[spectrum["f"] > 0]
    for ax, quantity in zip(axes[:3], SPECTRUM_QUANTITIES, strict=True):
        (line,) = ax.plot(positive["f"], positive[f"A_{quantity}"], "-", lw=0.9, color="k")
        line.set_gid(f"spectrum:{quantity}")
        if str(steady[f"{quantity}_verdict"]) == "dominant peak":
            (peak,) = ax.plot([float(steady[f"{quantity}_f_peak"])],
                              [float(steady[f"{quantity}_A_peak"])], "v", color="tab:red",
                              ms=8)
            peak.set_gid(f"peak:{quantity}")
        title = ax.set_title(f"spectrum of {quantity}\n{verdict_text(steady, quantity)}",
                             fontsize=8)
        title.set_gid(f"verdict:{quantity}")
        ax.set(xlabel="f / sqrt(g/d)", ylabel=f"amplitude of {quantity}",
               xscale="log" if len(positive) > 1 else "linear")
    ax_info = axes[3]
    ax_info.axis("off")
    lines = [f"theta = {float(steady['theta_deg']):g} deg, e_n = {float(steady['e_n']):g}",
             f"steady: {'yes' if int(steady['is_steady']) == 1 else 'no'}"
             f" (t_steady = {float(steady['t_steady']):g})"]
    if "steady_reason" in steady:
        lines.append(str(steady["steady_reason"]))
    lines += summary_lines(steady)
    ax_info.text(0.0, 1.0, "\n".join(lines), va="top", fontsize=8, family="monospace")


def read_case_tables(analysis_dir: Path) -> dict:
    """The five tables of one analysed case as :func:`plot_case`'s keyword arguments."""
    tables = {name: columns for name, columns in NEEDED.items() if name != "steady"}
    case = read_case(analysis_dir, NEEDED["steady"], **tables)
    return {**case.tables, "steady": case.steady}


@figure("case", Tables("analysis_dir", read_case_tables, spread=True,
                       help="output folder of `analysis case`"),
        help="one DEM case: profiles, series, spectra")
def plot_case(
    profiles: pd.DataFrame, layer: pd.DataFrame, timeseries: pd.DataFrame,
    spectrum: pd.DataFrame, steady: Mapping,
) -> Figure:
    """3 x 4 panels: profiles (v, phi, I, mu vs y), series (KE, com_y, v_avg, heights vs t),
    spectra of com_y, h_bulk, KE with the peak or the verdict, and a text summary.

    gids: ``profile:<col>:t<T>``, ``series:<col>``, ``layer:v_avg``, ``spectrum:<q>``,
    ``peak:<q>`` (only for a dominant peak), ``verdict:<q>``, ``mark:t_steady``,
    ``mark:spectrum_t_start``.
    """
    for name, table in (("profiles", profiles), ("layer", layer), ("timeseries", timeseries),
                        ("spectrum", spectrum)):
        require_columns(table, NEEDED[name], name)
    missing = [c for c in NEEDED["steady"] if c not in steady]
    if missing:
        raise ValueError(f"steady: missing column(s) {', '.join(missing)}")
    fig, axes = plt.subplots(3, 4, figsize=(16, 11))
    _profile_row(axes[0], profiles)
    _series_row(axes[1], layer, timeseries, steady)
    _spectrum_row(axes[2], spectrum, steady)
    fig.suptitle(f"DEM case theta = {float(steady['theta_deg']):g} deg, "
                 f"e_n = {float(steady['e_n']):g}", fontsize=11)
    fig.tight_layout()
    return fig
