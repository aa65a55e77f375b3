"""DEM against continuum predictions for the same (e_n, theta): v_avg, I_bulk, phi_bulk, h vs t.

As in the paper's Figs. 10-12 (and 11d-f): DEM symbols at the report times (layer.csv of the
analysis), continuum lines (timeseries.csv of ``python -m continuum run``; one line style per
scene, so e.g. MK+N1 solid and JFP dashed). Cases are matched on e_n and theta (steady.csv
of the DEM analysis, summary.json of the continuum run); a DEM case without a continuum
partner is an error naming its theta.

Uncertainty bands (``--band``, band.csv of ``python -m compare band``, matched on e_n, theta
and scene) are shaded around their continuum line: dark 16-84 %, light 2.5-97.5 % of the
sampled runs; the legend says what was sampled (band.json's label). Without band files the
figure says that no band was given.

For h the DEM gives two heights: h_bulk (filled; mass-equivalent height at the bulk solids
fraction, the counterpart of the continuum's mass-balance h(t) = h_min phi_max / phi_avg when
h_min is the DEM's mass-equivalent height, see compare.scene) and h_max (open; free surface
of the topmost disk).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from matplotlib.patches import Patch

from analysis.case_files import AnalysedCase, read_case
from analysis.plots import Figure, plt
from chuteflow.figures import Tables, figure
from chuteflow.readers import require_columns
from continuum.run_files import RunFiles, read_run

from .band_files import Band, read_band

DEM_COLUMNS = ("t", "v_avg", "I_bulk", "phi_bulk", "h_bulk", "h_max")
CONTINUUM_COLUMNS = ("t", "v_avg", "I_bulk", "phi_bulk", "h")
LINESTYLES = ("-", "--", "-.", ":")
#: (quantile columns, alpha, legend text) of the shaded bands, the wide one first
BAND_SHADES = ((("q025", "q975"), 0.12, "2.5-97.5 %"), (("q16", "q84"), 0.3, "16-84 %"))
#: panel column -> band.csv quantity
BAND_COLUMNS = {"v_avg": "v_avg", "I_bulk": "I_bulk", "phi_bulk": "phi_bulk", "h": "h",
                "v_slip": "v_slip"}
MATCH_TOL = 1e-6  # degrees and e_n
NOTES = (
    "symbols: DEM (analysis layer.csv, 60-snapshot windows)",
    "lines: continuum (timeseries.csv), one style per scene",
    "v_avg = (1/h) int_0^h v_x dy, slip included in both",
    "h: DEM h_bulk = disk area / (L phi_bulk) (filled),",
    "   DEM h_max = top of the highest disk (open),",
    "   continuum h = h_min phi_max / phi_avg",
    "v_slip: DEM = velocity of the first strip (y < 1 d),",
    "   continuum = v(0, t) of BC2 (the scene's slip)",
)


def match_bands(pairs: list[tuple[AnalysedCase, list[RunFiles]]], bands: list[Band]
                ) -> tuple[dict[int, Band], list[Band]]:
    """The band of each continuum run (by id) with the same e_n, theta and scene, and the
    bands left without a run."""
    runs = [run for _, rs in pairs for run in rs]
    matched, unmatched = {}, []
    for band in bands:
        partner = next((run for run in runs if run.scene == band.scene
                        and math.isclose(run.theta, band.theta, abs_tol=MATCH_TOL)
                        and math.isclose(run.e_n, band.e_n, abs_tol=MATCH_TOL)), None)
        if partner is None or id(partner) in matched:
            unmatched.append(band)
        else:
            matched[id(partner)] = band
    return matched, unmatched


def _draw_band(ax, band: Band, column: str, colour, gid: str) -> None:
    table = band.table.sort_values("t")
    quantity = BAND_COLUMNS[column]
    for (low, high), alpha, _ in BAND_SHADES:
        patch = ax.fill_between(table["t"], table[f"{quantity}_{low}"],
                                table[f"{quantity}_{high}"], color=colour, alpha=alpha, lw=0)
        patch.set_gid(f"band:{low}-{high}:{gid}")


def _band_notes(bands: dict[int, Band]) -> list[str]:
    if not bands:
        return ["no uncertainty band given (compare.band_samples: 0 or no --band)"]
    lines = ["shaded: continuum band, quantiles over sampled runs,",
             "   dark 16-84 %, light 2.5-97.5 %; sampled:"]
    for band in sorted(bands.values(), key=lambda b: (b.e_n, b.theta, b.scene)):
        lines.append(f"   {band.theta:g} deg, e_n {band.e_n:g} ({band.runs} runs): {band.label}")
    return lines


def match_cases(
    dem: list[AnalysedCase], runs: list[RunFiles]
) -> tuple[list[tuple[AnalysedCase, list[RunFiles]]], list[RunFiles]]:
    """Pair every DEM case with the continuum runs of the same (e_n, theta).

    Returns the pairs (sorted by e_n, theta) and the continuum runs left without a DEM case.
    A DEM case without any continuum run is an error naming its theta and e_n.
    """
    if not dem:
        raise ValueError("compare: no DEM case given (--dem ANALYSIS_DIR ...)")
    if not runs:
        raise ValueError("compare: no continuum run given (--continuum RUN_DIR ...)")
    pairs, used = [], set()
    for case in sorted(dem, key=lambda c: (c.e_n, c.theta)):
        partners = [k for k, run in enumerate(runs)
                    if math.isclose(run.theta, case.theta, abs_tol=MATCH_TOL)
                    and math.isclose(run.e_n, case.e_n, abs_tol=MATCH_TOL)]
        if not partners:
            have = ", ".join(f"theta = {r.theta:g} (e_n {r.e_n:g})" for r in runs)
            raise ValueError(
                f"DEM case theta = {case.theta:g} deg, e_n = {case.e_n:g} ({case.source}) has "
                f"no continuum run with the same angle and e_n; continuum runs given: {have}"
            )
        used.update(partners)
        pairs.append((case, [runs[k] for k in partners]))
    unmatched = [run for k, run in enumerate(runs) if k not in used]
    return pairs, unmatched


def _key(theta: float, e_n: float) -> str:
    return f"theta{theta:g}:en{e_n:g}"


def plot_compare(pairs: list[tuple[AnalysedCase, list[RunFiles]]],
                 bands: dict[int, Band] | None = None) -> Figure:
    """Panels v_avg, I_bulk, phi_bulk, h (and v_slip) against t; DEM symbols, continuum lines.

    ``bands``: the band of a continuum run (keyed by ``id(run)``, :func:`match_bands`),
    shaded around its line with gids ``band:q16-q84:<col>:theta<T>:en<E>:<scene>`` (and
    ``band:q025-q975:...``) for col in v_avg, I_bulk, phi_bulk, h, v_slip.

    gids: ``dem:<col>:theta<T>:en<E>`` for col in v_avg, I_bulk, phi_bulk, h_bulk, h_max and
    ``continuum:<col>:theta<T>:en<E>:<scene>`` for col in v_avg, I_bulk, phi_bulk, h; a fifth
    panel shows v_slip (gids ``dem:v_slip:...``, ``continuum:v_slip:...``) where the tables
    have that column.
    """
    if not pairs:
        raise ValueError("compare: nothing to plot")
    bands = bands or {}
    for case, runs in pairs:
        require_columns(case.layer, DEM_COLUMNS, f"DEM layer of {case.source}")
        for run in runs:
            require_columns(run.timeseries, CONTINUUM_COLUMNS, f"continuum {run.source}")
    scenes = sorted({run.scene for _, runs in pairs for run in runs})
    style = {scene: LINESTYLES[k % len(LINESTYLES)] for k, scene in enumerate(scenes)}
    fig, axes = plt.subplots(2, 3, figsize=(16, 8.5))
    ax_v, ax_i, ax_phi, ax_h, ax_slip, ax_note = axes.ravel()
    ax_note.axis("off")
    colours = plt.cm.plasma(np.linspace(0.0, 0.85, len(pairs)))
    for (case, runs), colour in zip(pairs, colours, strict=True):
        key = _key(case.theta, case.e_n)
        label = f"{case.theta:g} deg, e_n {case.e_n:g}"
        dem = case.layer.sort_values("t")
        for ax, column in ((ax_v, "v_avg"), (ax_i, "I_bulk"), (ax_phi, "phi_bulk"),
                           (ax_h, "h_bulk")):
            (line,) = ax.plot(dem["t"], dem[column], "o", color=colour, ms=5,
                              label=f"DEM {label}" if ax is ax_v else None)
            line.set_gid(f"dem:{column}:{key}")
        (line,) = ax_h.plot(dem["t"], dem["h_max"], "o", mfc="none", mec=colour, ms=5)
        line.set_gid(f"dem:h_max:{key}")
        if "v_slip" in dem.columns:
            (line,) = ax_slip.plot(dem["t"], dem["v_slip"], "o", color=colour, ms=5)
            line.set_gid(f"dem:v_slip:{key}")
        for run in runs:
            ts = run.timeseries.sort_values("t")
            band = bands.get(id(run))
            if band is not None:
                for ax, column in ((ax_v, "v_avg"), (ax_i, "I_bulk"), (ax_phi, "phi_bulk"),
                                   (ax_h, "h"), (ax_slip, "v_slip")):
                    _draw_band(ax, band, column, colour, f"{column}:{key}:{run.scene}")
            for ax, column in ((ax_v, "v_avg"), (ax_i, "I_bulk"), (ax_phi, "phi_bulk"),
                               (ax_h, "h")):
                (line,) = ax.plot(ts["t"], ts[column], style[run.scene], color=colour, lw=1.3,
                                  label=f"continuum {run.scene}" if ax is ax_i else None)
                line.set_gid(f"continuum:{column}:{key}:{run.scene}")
            if "v_slip" in ts.columns:
                (line,) = ax_slip.plot(ts["t"], ts["v_slip"], style[run.scene], color=colour,
                                       lw=1.3)
                line.set_gid(f"continuum:v_slip:{key}:{run.scene}")
    ax_v.set(xlabel="t / sqrt(d/g)", ylabel="v_avg / sqrt(g d)")
    ax_i.set(xlabel="t / sqrt(d/g)", ylabel="I (bulk)")
    ax_phi.set(xlabel="t / sqrt(d/g)", ylabel="phi (bulk)")
    ax_h.set(xlabel="t / sqrt(d/g)", ylabel="h / d (filled: DEM h_bulk, open: DEM h_max)")
    ax_slip.set(xlabel="t / sqrt(d/g)", ylabel="v_slip / sqrt(g d)")
    ax_note.text(0.0, 1.0, "\n".join([*NOTES, *_band_notes(bands)]), va="top", fontsize=7.5,
                 wrap=True)
    ax_v.legend(fontsize=7)
    handles, labels = ax_i.get_legend_handles_labels()
    seen = {}
    for handle, text in zip(handles, labels, strict=True):
        seen.setdefault(text, handle)
    if bands:
        for _, alpha, text in BAND_SHADES:
            seen[f"band: {text} of sampled runs"] = Patch(color="grey", alpha=alpha * 2)
    ax_i.legend(seen.values(), seen.keys(), fontsize=7)
    fig.suptitle("DEM (symbols) against continuum (lines; style per scene"
                 + ("; shaded: uncertainty band)" if bands else "; no uncertainty band)"),
                 fontsize=11)
    fig.tight_layout()
    return fig


def _read_dem_cases(paths: list[Path]) -> list[AnalysedCase]:
    return [read_case(p, layer=DEM_COLUMNS) for p in paths]


def _read_continuum_runs(paths: list[Path]) -> list[RunFiles]:
    return [read_run(p) for p in paths]


def _read_bands(paths: list[Path]) -> list[Band]:
    return [read_band(p) for p in paths]


@figure("compare",
        Tables("dem", _read_dem_cases, many=True, flag="--dem",
               help="analysis folders (or files in them)"),
        Tables("continuum", _read_continuum_runs, many=True, flag="--continuum",
               help="continuum run folders (or files in them)"),
        Tables("band", _read_bands, many=True, flag="--band", optional=True,
               help="band.csv files of `compare band` (band.json beside each)"),
        help="DEM against continuum v_avg, I, phi, h vs t")
def compare_figure(dem: list[AnalysedCase], continuum: list[RunFiles],
                   band: list[Band] | None = None) -> Figure:
    """The comparison figure of matched cases; a continuum run without a DEM case, or a band
    without a continuum run, is left out with a warning on stderr."""
    pairs, unmatched = match_cases(dem, continuum)
    for run in unmatched:
        print(f"[compare] WARNING continuum run {run.source} (theta = {run.theta:g}, "
              f"e_n = {run.e_n:g}) has no DEM case; left out", file=sys.stderr)
    bands, lonely = match_bands(pairs, band or [])
    for item in lonely:
        print(f"[compare] WARNING band {item.source} (theta = {item.theta:g}, e_n = "
              f"{item.e_n:g}, scene {item.scene}) has no continuum run; left out",
              file=sys.stderr)
    n_runs = sum(len(runs) for _, runs in pairs)
    print(f"[compare] uncertainty bands drawn: {len(bands)} of {n_runs} continuum runs",
          file=sys.stderr)
    return plot_compare(pairs, bands)
