"""Realisations of one e_n against their ensemble: each bed's steady values (own 1-sigma) and
the ensemble's value with its combined 1-sigma as a band, per angle (analysis/ensemble.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.figures import Tables, figure

from .case_files import read_steady_files
from .plots import Figure, plt

#: one panel per quantity: the steady.csv column and its axis label
PANELS = (("I_bulk", "I (bulk)"), ("mu_bulk", "mu (bulk)"), ("phi_bulk", "phi (bulk)"),
          ("v_avg", "v_avg / sqrt(g d)"))


def realisation_label(source: str) -> str:
    """``seed<k>`` for a file under ``<size>/seed<k>/``, else ``dem.seed`` (the first bed)."""
    case = Path(source).parent
    return case.parent.name if case.parent.name.startswith("seed") else "dem.seed"


def plot_ensemble(realisations: pd.DataFrame, ensemble: pd.DataFrame) -> Figure:
    """Four panels against the angle. gids: ``seed:<label>:<column>`` (a realisation's
    points), ``ensemble:<column>`` (the band), ``ensemble-mean:<column>``."""
    if len(ensemble) == 0:
        raise ValueError("no ensemble rows to draw")
    labels = realisations["source"].map(realisation_label)
    order = sorted(labels.unique(), key=lambda s: (s != "dem.seed", s))
    fig, axes = plt.subplots(1, len(PANELS), figsize=(15, 4))
    ens = ensemble.sort_values("theta_deg")
    theta = ens["theta_deg"].to_numpy(dtype=float)
    width = 0.15 * (float(np.min(np.diff(theta))) if theta.size > 1 else 4.0)
    for ax, (column, ylabel) in zip(axes, PANELS, strict=True):
        mean = ens[column].to_numpy(dtype=float)
        err = ens.get(f"{column}_err", pd.Series(np.nan, index=ens.index)).to_numpy(float)
        band = ax.fill_between(theta, mean - np.nan_to_num(err), mean + np.nan_to_num(err),
                               color="C0", alpha=0.25, label="ensemble 1-sigma")
        band.set_gid(f"ensemble:{column}")
        (line,) = ax.plot(theta, mean, "-", color="C0", lw=1.2, label="ensemble mean")
        line.set_gid(f"ensemble-mean:{column}")
        for k, label in enumerate(order):
            rows = realisations[labels == label].sort_values("theta_deg")
            offset = (k - 0.5 * (len(order) - 1)) * width
            yerr = rows.get(f"{column}_err")
            container = ax.errorbar(rows["theta_deg"] + offset, rows[column],
                                    yerr=None if yerr is None else yerr.to_numpy(float),
                                    fmt="os^dv"[k % 5], ms=4, capsize=2, ls="none",
                                    color=f"C{k + 1}", label=label)
            container.lines[0].set_gid(f"seed:{label}:{column}")
        ax.set(xlabel="theta (deg)", ylabel=ylabel)
    axes[0].legend(fontsize=7, loc="best")
    steady = int((ens["is_steady"] == 1).sum())
    fig.suptitle(f"{len(order)} realisations (beds of different seeds) and their ensemble, "
                 f"e_n = {float(ens['e_n'].iloc[0]):g}: {steady} of {len(ens)} angles steady; "
                 "band: mean +- combined 1-sigma (seed spread and each run's own error)",
                 fontsize=10)
    fig.tight_layout()
    return fig


@figure("ensemble",
        Tables("ensemble", read_steady_files, many=True,
               help="the ensembles' steady.csv files, one per angle"),
        Tables("realisations", read_steady_files, many=True, flag="--realisations",
               help="every realisation's steady.csv of those angles"),
        help="realisations against their ensemble (one e_n): steady values per angle")
def ensemble_figure(ensemble: pd.DataFrame, realisations: pd.DataFrame) -> Figure:
    """The ensemble figure of the CLI."""
    return plot_ensemble(realisations, ensemble)
