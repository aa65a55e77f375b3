"""Paper Fig. 1: the laws mu(I), phi(I), N1/P(I) with the paper's parameters for both e_n,
the modified rheology (MK, dilatancy, N1/P; Eqs. 8-10) solid, JFP (Eq. 7) dashed, with
the DEM's steady bulk points of the config's cases as symbols."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from analysis.case_files import AnalysedCase, case_reader, flag
from analysis.fit_files import read_paper
from analysis.plots_rheology import PANELS, laws_for
from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure
from continuum.laws import LAWS, law_names

from .stand_ins import add_note, legend

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: e_n -> (line style of the modified rheology, DEM marker); JFP is always dashed
E_N_STYLE = {0.5: ("-", "o"), 0.1: ("-.", "s")}
MODIFIED = ("mk", "dilatancy", "normal_stress_difference")


def _e_n_style(e_n: float) -> tuple[str, str]:
    return E_N_STYLE.get(round(e_n, 6), (":", "^"))


def _dem_points(axes, cases: Sequence[AnalysedCase]) -> list[str]:
    """Steady bulk points per e_n (open: not steady); returns why cases were left out."""
    left_out = []
    for e_n in sorted({c.e_n for c in cases}, reverse=True):
        rows = [c for c in cases if c.e_n == e_n]
        usable = [c for c in rows if not flag(c.steady, "at_rest")
                  and flag(c.steady, "bulk_defined")]
        left_out += [f"e_n {e_n:g} {c.theta:g} deg ("
                     f"{'at rest' if flag(c.steady, 'at_rest') else 'bulk undefined'})"
                     for c in rows if c not in usable]
        marker = _e_n_style(e_n)[1]
        for ax, (_, column, _) in zip(axes, PANELS, strict=True):
            for steady_ok, face in ((True, "k"), (False, "none")):
                pick = [c for c in usable if flag(c.steady, "is_steady") == steady_ok]
                if not pick:
                    continue
                x = [float(c.steady["I_bulk"]) for c in pick]
                y = [float(c.steady[column]) for c in pick]
                label = f"DEM e_n = {e_n:g}" + ("" if steady_ok else " (not steady)")
                (line,) = ax.plot(x, y, marker, ls="none", mfc=face, mec="k", ms=6, label=label)
                line.set_gid(f"dem:{column}:en{e_n:g}" + ("" if steady_ok else ":not_steady"))
    return left_out


def _law_curves(axes, paper: dict, grid: np.ndarray) -> None:
    for e_n in (0.5, 0.1):
        found = laws_for(paper, e_n, "paper table", strict=False)
        style = _e_n_style(e_n)[0]
        for ax, (kind, _, _) in zip(axes, PANELS, strict=True):
            for name in law_names(kind):
                if name not in found or name not in (*MODIFIED, "jfp"):
                    continue
                law = LAWS[name]
                ls = "--" if name == "jfp" else style
                (line,) = ax.plot(grid, law.curve(grid, found[name]), ls, color=law.colour,
                                  lw=1.5, label=f"{law.short} e_n = {e_n:g} (paper)")
                line.set_gid(f"paper:{name}:en{e_n:g}")
    (zero,) = axes[2].plot(grid, np.zeros_like(grid), "--", color=LAWS["jfp"].colour, lw=1.5,
                           label="JFP: N1 = 0")
    zero.set_gid("paper:jfp_n1")
    axes[1].text(0.03, 0.04, "JFP: incompressible (phi constant)", fontsize=8,
                 transform=axes[1].transAxes, color=LAWS["jfp"].colour)


def plot_laws(cases: Sequence[AnalysedCase], paper: dict, n_curve: int = 400) -> Figure:
    """Three panels (mu, phi, N1/P against I), paper's laws for e_n = 0.5 and 0.1 and the
    DEM's steady bulk points. gids: ``paper:<law>:en<e>``, ``paper:jfp_n1``,
    ``dem:<column>:en<e>[:not_steady]``, ``note``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    left_out = _dem_points(axes, cases)
    i_dem = [float(c.steady["I_bulk"]) for c in cases if flag(c.steady, "bulk_defined")]
    grid = np.linspace(1e-4, max([1.6, *(1.1 * i for i in i_dem)]), n_curve)
    _law_curves(axes, paper, grid)
    for ax, (panel, (_, _, ylabel)) in zip(axes, enumerate(PANELS), strict=True):
        ax.set(xlabel="I", ylabel=ylabel.split(" (")[0].split(" = ")[0])
        ax.set_title(f"({'abc'[panel]})", loc="left", fontsize=10)
        legend(ax, fontsize=7)
    fig.suptitle("Fig. 1: the paper's laws (solid: modified rheology MK + dilatancy + N1/P; "
                 "dashed: JFP) and the DEM's steady bulk points", fontsize=10)
    fig.tight_layout()
    notes = [] if cases else ["no DEM case given: laws only"]
    if left_out:
        notes.append("DEM left out: " + ", ".join(left_out))
    add_note(fig, notes)
    return fig


@figure("fig01_rheology_laws",
        Tables("cases", case_reader(steady=("I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk")),
               many=True, flag="--cases", optional=True,
               help="steady.csv of the DEM cases (any e_n)"),
        help="Fig. 1: mu, phi, N1/P laws of the paper (both e_n) with DEM points",
        workflow={"family": "dem", "cases": ["steady"]})
def fig01_rheology_laws(cases: list[AnalysedCase] | None) -> Figure:
    """The figure of the CLI: the paper's table from chuteflow/data/paper_values.yaml."""
    return plot_laws(cases or [], read_paper().rheology)
