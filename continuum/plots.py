"""Figures of continuum runs: v_avg(t), I_bulk(t), h(t), final profiles (tables in, Figure out).

:func:`plot_runs` draws runs already read (``run_files.read_run``); the CLI reads and checks
every run folder before matplotlib is loaded, and saves through ``chuteflow.figure_io``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure

from .run_files import RunFiles, read_run

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def read_runs(paths: Sequence[str | Path]) -> list[RunFiles]:
    """Every run folder (or file inside one) read and checked."""
    return [read_run(path) for path in paths]


@figure("continuum", Tables("runs", read_runs, many=True,
                            help="run folders (or files inside them)"),
        help="v_avg(t), I_bulk(t), h(t) and final profiles")
def plot_runs(runs: Sequence[RunFiles]) -> Figure:
    """One figure for several runs (e.g. the angles of one scene); exact steady states dashed."""
    runs = sorted(((r.summary, r.timeseries, r.profiles) for r in runs),
                  key=lambda r: r[0]["angle"])
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    (ax_v, ax_i), (ax_h, ax_p) = axes
    colours = plt.cm.viridis(np.linspace(0, 0.9, max(len(runs), 1)))
    for (summary, ts, prof), colour in zip(runs, colours, strict=True):
        label = f"{summary['angle']:g} deg"
        limit = summary.get("model_limit")
        if isinstance(limit, dict) and isinstance(limit.get("t"), (int, float)):
            label += f" (model limit at t = {limit['t']:.4g})"
        exact = summary.get("exact_steady_state")
        ax_v.plot(ts["t"], ts["v_avg"], "o-", ms=3, color=colour, label=label)
        ax_i.plot(ts["t"], ts["I_bulk"], "o-", ms=3, color=colour)
        ax_h.plot(ts["t"], ts["h"], "o-", ms=3, color=colour)
        if exact:
            for ax, key in ((ax_v, "v_avg"), (ax_i, "I"), (ax_h, "h")):
                ax.axhline(exact[key], color=colour, ls="--", lw=0.8)
        if prof is not None and len(prof):
            last = prof[prof["t"] == prof["t"].max()]
            ax_p.plot(last["v"], last["y"], color=colour)
            if exact:
                y = np.linspace(0.0, exact["h"], 100)
                shape = 1.0 - (1.0 - y / exact["h"]) ** 1.5
                v = exact["v_slip"] + (exact["v_surface"] - exact["v_slip"]) * shape
                ax_p.plot(v, y, "--", color=colour, lw=0.8)
    positive = all((ts["t"] > 0).all() for _, ts, _ in runs)
    for ax, label in ((ax_v, "v_avg / sqrt(g d)"), (ax_i, "bulk I"), (ax_h, "h / d")):
        ax.set(xlabel="t / sqrt(d/g)", ylabel=label)
        if positive:
            ax.set_xscale("log")
    ax_p.set(xlabel="v / sqrt(g d) (last report time)", ylabel="y / d")
    if runs:
        ax_v.legend(fontsize=8)
        s = runs[0][0]
        fig.suptitle(f"continuum {s['scene']}, e_n = {s['e_n']:g} "
                     "(lines: solver, dashed: exact steady state)")
    fig.tight_layout()
    return fig
