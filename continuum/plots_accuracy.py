"""Figure of the continuum accuracy-cost study: error against wall time per scene.

One panel per study scene (the CSVs of ``python -m continuum.accuracy measure``): each method
a marker, each grid a colour, the Pareto front as a grey step line and the default settings
(BDF3, 50 elements, rtol 1e-4) circled.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from chuteflow.figure_io import save_figure
from chuteflow.readers import read_csv_checked

MARKERS = {"bdf3": "o", "bdf5": "^", "ivp": "s", "be0.1": "*"}


def read_tables(paths) -> list:
    frames = []
    for path in paths:
        frame = read_csv_checked(path)
        missing = {"scene", "method", "elements", "rtol", "wall_s", "error_v_avg", "pareto",
                   "default"} - set(frame.columns)
        if missing:
            raise ValueError(f"{path}: not an accuracy table (missing {sorted(missing)})")
        frames.append(frame)
    return frames


def figure_continuum(paths, out: str | os.PathLike) -> Path:
    """Write the PNG (through a temporary file in the same folder, renamed at the end)."""
    import matplotlib  # lazy: matplotlib, only when the figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: matplotlib, only when the figure is drawn

    frames = read_tables(paths)
    fig, axes = plt.subplots(1, len(frames), figsize=(5.2 * len(frames), 4.6), squeeze=False)
    grids = sorted({int(n) for f in frames for n in f["elements"]})
    colours = dict(zip(grids, plt.cm.viridis(np.linspace(0, 0.9, len(grids))), strict=True))
    for ax, frame in zip(axes[0], frames, strict=True):
        for (method, n), rows in frame.groupby(["method", "elements"]):
            rows = rows.sort_values("wall_s")
            ax.plot(rows["wall_s"], rows["error_v_avg"], MARKERS.get(method, "x"),
                    ls="-" if method != "ivp" else "--", color=colours[int(n)], ms=6, lw=0.8,
                    label=f"{method} N={n}")
        front = frame[frame["pareto"] == 1].sort_values("wall_s")
        ax.step(front["wall_s"], front["error_v_avg"], where="post", color="grey", lw=2,
                alpha=0.6, label="Pareto front")
        default = frame[frame["default"] == 1]
        what = ", ".join(sorted({f"{r.method}, N={r.elements}, rtol {r.rtol:g}"
                                 for r in default.itertuples()}))
        ax.plot(default["wall_s"], default["error_v_avg"], "o", ms=16, mfc="none", mec="red",
                mew=2, label=f"default ({what})")
        row = frame.iloc[0]
        ax.set(xscale="log", yscale="log", xlabel="wall time per run (s)",
               ylabel="max relative error of v_avg(t)",
               title=f"{row['scene']}: {row['angle']:g} deg, e_n = {row['e_n']:g}")
        ax.grid(alpha=0.3, which="both")
    axes[0][-1].legend(fontsize=6, ncol=2, loc="upper right")
    fig.tight_layout()

    return save_figure(fig, out)
