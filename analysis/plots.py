"""Shared pieces of every figure of ours: matplotlib on the Agg backend and the artists of a
gid.

The plotting functions live in ``plots_rheology`` (Figs. 1, 3a: mu, phi, N1/P against I),
``plots_case`` (one DEM case: profiles, series, spectra), ``compare.plots*`` (DEM against
continuum) and ``reproduce.plots_*`` (the paper's figures), all on these pieces. Each takes
DataFrames/dicts and returns a matplotlib Figure; every plotted artist carries a ``gid``
(e.g. ``"dem:mu"``, ``"fit:mk"``) so tests can check that it shows exactly its input. Only
the CLIs (``python -m <package> figure ...``) read files and write PNGs.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["Figure", "plt", "artists_by_gid"]

def artists_by_gid(fig: Figure, gid: str) -> list:
    """Every line or collection of ``fig`` whose gid is ``gid`` (for tests and checks)."""
    found = []
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.collections, *ax.texts, ax.title]:
            if artist.get_gid() == gid:
                found.append(artist)
    return found
