"""Shared pieces of the analysis figures: Agg backend, the saver of chuteflow.figure_io and
the readers (re-exported).

The plotting functions live in ``figures_rheology`` (Figs. 1, 3a: mu, phi, N1/P against I),
``figures_case`` (one DEM case: profiles, series, spectra); ``compare.figure`` (DEM against
continuum, Figs. 10-12) uses the same pieces. Each takes DataFrames/dicts and returns a
matplotlib Figure; every plotted artist carries a ``gid`` (e.g. ``"dem:mu"``, ``"fit:mk"``)
so tests can check that it shows exactly its input. Only the CLI (``python -m analysis figure
...``) reads files and writes PNGs.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from chuteflow.figure_io import save_figure  # noqa: E402
from chuteflow.readers import read_csv_checked, read_json_checked, require_columns  # noqa: E402

__all__ = ["Figure", "plt", "read_csv_checked", "read_json_checked", "require_columns",
           "save_figure", "artists_by_gid"]

def artists_by_gid(fig: Figure, gid: str) -> list:
    """Every line or collection of ``fig`` whose gid is ``gid`` (for tests and checks)."""
    found = []
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.collections, *ax.texts, ax.title]:
            if artist.get_gid() == gid:
                found.append(artist)
    return found
