"""results/paper/steady_bulk.csv and steady_bulk_vs_laws.png: the steady DEM bulk I, mu and
phi at each angle against the paper's fitted laws at that angle.

Per case: the DEM's steady bulk values (steady.csv), the paper's MK friction (Table II, Eq. 8)
and dilatancy (Table III, Eq. 9) at the DEM's I_bulk, and the exact steady state of the
paper's full model at the case's angle (the continuum twin's scene, config/scenes/mk_n1.yaml:
MK + N1 + dilatancy, solved by ``continuum.references.exact_steady``): the I, mu and phi the
paper's laws predict for that tan(theta). Undefined cells are empty with ``defined = 0`` and
the reason in ``note`` (never NaN).

And a check of the DEM's stresses that needs no fitted law: in a steady, uniform flow the
momentum balance (Eq. 11's P with tau = phi rho g sin(theta) (h - y)) fixes the bulk friction at
``tan(theta) (1 - N1 / (2 P))`` whatever the rheology (``momentum_balance_friction``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.case_files import number
from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure
from chuteflow.readers import read_csv_checked
from continuum.laws import LAWS
from continuum.parameters import ParameterError, load_parameters
from continuum.references import exact_steady
from continuum.scene import load_scene

COLUMNS = ("e_n", "theta_deg", "tan_theta", "is_steady", "t_steady", "I_bulk", "I_bulk_err",
           "mu_bulk", "mu_bulk_err", "phi_bulk", "mu_mk_paper_at_I", "mu_dev",
           "phi_paper_at_I", "phi_dev", "I_paper_steady", "mu_paper_steady",
           "phi_paper_steady", "I_over_paper", "N1_over_P_bulk", "mu_momentum_balance",
           "mu_balance_dev", "mu_balance_dev_sigma", "defined", "note")
#: the columns left empty when a case has no bulk rheology or the paper's model no steady state
BLANK = ("I_bulk", "I_bulk_err", "mu_bulk", "mu_bulk_err", "mu_mk_paper_at_I", "mu_dev",
         "phi_paper_at_I", "phi_dev", "I_paper_steady", "mu_paper_steady", "phi_paper_steady",
         "I_over_paper", "N1_over_P_bulk", "mu_momentum_balance", "mu_balance_dev",
         "mu_balance_dev_sigma")


def paper_steady(scene_path: str | Path, theta: float, e_n: float) -> tuple[dict | None, str]:
    """Exact steady state (I, mu, phi) of the paper's model at ``theta`` (None: why not)."""

    scene = load_scene(scene_path, [("angle", theta), ("e_n", e_n), ("parameters", "paper"),
                                    ("effects.slip", "none")])
    state, reason = exact_steady(scene)
    if state is None:
        return None, f"the paper's model has no steady state at {theta:g} deg: {reason}"
    return {"I": state.I, "mu": state.mu, "phi": state.phi}, ""


def momentum_balance_friction(theta_deg: float, n1_over_p: float) -> float:
    """mu = |tau_yx| / P that a steady uniform chute flow must have: tau_yx = tan(theta)
    sigma_yy and P = 2 sigma_yy / (2 - N1/P) (Eq. 11), so mu = tan(theta) (1 - N1 / (2 P))."""
    return math.tan(math.radians(theta_deg)) * (1.0 - 0.5 * n1_over_p)


def balance_row(case: pd.Series) -> dict:
    """mu_bulk against the momentum balance at the case's angle and N1/P, with the deviation
    in units of its 1-sigma (mu_bulk_err and N1_over_P_bulk_err, independent; an empty error
    counts as 0); {} when the case has no finite N1/P."""
    n1 = number(case, "N1_over_P_bulk")
    if n1 is None:
        return {}
    theta = float(case["theta_deg"])
    expected = momentum_balance_friction(theta, n1)
    dev = float(case["mu_bulk"]) / expected - 1.0
    sigma = math.hypot(number(case, "mu_bulk_err") or 0.0,
                       0.5 * math.tan(math.radians(theta))
                       * (number(case, "N1_over_P_bulk_err") or 0.0)) / expected
    out = {"N1_over_P_bulk": n1, "mu_momentum_balance": expected, "mu_balance_dev": dev}
    if sigma > 0:
        out["mu_balance_dev_sigma"] = dev / sigma
    return out


def _paper_law(law: str, e_n: float) -> dict[str, float] | None:
    try:
        return load_parameters("paper").law(law, e_n)
    except ParameterError:
        return None


def case_row(case: pd.Series, scene_path: str | Path) -> dict:
    """One case against the paper's laws and its model's steady state at the case's angle."""
    e_n, theta = float(case["e_n"]), float(case["theta_deg"])
    out = {k: "" for k in COLUMNS}
    out.update(e_n=e_n, theta_deg=theta, tan_theta=math.tan(math.radians(theta)),
               is_steady=int(case.get("is_steady", 0)), t_steady=float(case.get("t_steady", 0)),
               phi_bulk=float(case["phi_bulk"]))
    notes = []
    bulk = case.get("bulk_defined", 1) == 1 and case.get("at_rest", 0) == 0
    if bulk:
        inertial = float(case["I_bulk"])
        out.update(I_bulk=inertial, mu_bulk=float(case["mu_bulk"]))
        for column in ("I_bulk_err", "mu_bulk_err"):  # empty: too few windows for an error
            error = number(case, column)
            out[column] = "" if error is None else error
        if "" in (out["I_bulk_err"], out["mu_bulk_err"]):
            notes.append(f"errors not determined ({case.get('errors_reason', 'no error')})")
        out.update(balance_row(case))
        mk, dil = _paper_law("mk", e_n), _paper_law("dilatancy", e_n)
        if mk is not None:
            mu = float(LAWS["mk"].curve(np.array([inertial]), mk)[0])
            out.update(mu_mk_paper_at_I=mu, mu_dev=out["mu_bulk"] / mu - 1.0)
        if dil is not None:
            phi = float(LAWS["dilatancy"].curve(np.array([inertial]), dil)[0])
            out.update(phi_paper_at_I=phi, phi_dev=out["phi_bulk"] / phi - 1.0)
        if mk is None or dil is None:
            notes.append(f"the paper has no MK/dilatancy table for e_n {e_n:g}")
    else:
        notes.append("no bulk rheology (at rest or bulk undefined)")
    state, why = paper_steady(scene_path, theta, e_n) if _paper_law("mk", e_n) else (None, "")
    if state is not None:
        out.update(I_paper_steady=state["I"], mu_paper_steady=state["mu"],
                   phi_paper_steady=state["phi"])
        if bulk:
            out["I_over_paper"] = out["I_bulk"] / state["I"]
    elif why:
        notes.append(why)
    out["defined"] = int(not notes)
    out["note"] = "; ".join(notes)
    return out


def steady_bulk_table(steady: pd.DataFrame, scene_path: str | Path) -> pd.DataFrame:
    """One row per case (by e_n, angle)."""
    rows = [case_row(case, scene_path)
            for _, case in steady.sort_values(["e_n", "theta_deg"]).iterrows()]
    return pd.DataFrame(rows, columns=list(COLUMNS))


def read_steady_bulk(path: Path) -> pd.DataFrame:
    """steady_bulk.csv, checked for its columns (empty cells read as NaN)."""
    return read_csv_checked(path, COLUMNS)


MARKERS = {0.5: "o", 0.1: "s"}
COLOURS = {0.5: "tab:blue", 0.1: "tab:red"}


def _draw_balance(ax, rows: pd.DataFrame, colour: str, marker: str) -> None:
    """mu_bulk over the momentum balance's friction, with its 1-sigma (open: not steady)."""
    rows = rows[rows["mu_balance_dev"].notna()]
    ratio = 1.0 + rows["mu_balance_dev"]
    sigma = (rows["mu_balance_dev"] / rows["mu_balance_dev_sigma"]).abs().fillna(0.0)
    for mask, fill in ((rows["is_steady"] == 1, colour), (rows["is_steady"] != 1, "none")):
        if mask.any():
            ax.errorbar(rows.loc[mask, "theta_deg"], ratio[mask], yerr=sigma[mask], fmt=marker,
                        mfc=fill, mec=colour, ecolor=colour)


@figure("steady_bulk_vs_laws", Tables("table", read_steady_bulk, help="steady_bulk.csv"))
def draw_steady_bulk(table: pd.DataFrame):
    """Steady DEM bulk mu, phi (symbols) against the paper's MK and dilatancy laws (lines),
    the DEM's I_bulk against the I of the paper's steady state at each angle, and mu_bulk over
    the momentum balance's tan(theta) (1 - N1 / (2 P))."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(17.5, 4.2))
    flowing = table[table["I_bulk"].notna()]
    if flowing.empty:
        for ax in axes:
            ax.text(0.5, 0.5, "no case with steady bulk rheology in this config",
                    ha="center", va="center", transform=ax.transAxes)
    for e_n in sorted(table["e_n"].unique(), reverse=True):
        rows = flowing[np.isclose(flowing["e_n"], e_n)]
        colour, marker = COLOURS.get(e_n, "k"), MARKERS.get(e_n, "^")
        i_max = max(1.6, float(rows["I_bulk"].max()) * 1.1) if not rows.empty else 1.6
        grid = np.linspace(1e-3, i_max, 300)
        for ax, law, column in ((axes[0], "mk", "mu_bulk"), (axes[1], "dilatancy", "phi_bulk")):
            params = _paper_law(law, float(e_n))
            if params is not None:
                ax.plot(grid, LAWS[law].curve(grid, params), "-", color=colour,
                        label=f"paper {LAWS[law].short}, e_n = {e_n:g}")
            steady = rows["is_steady"] == 1
            for mask, fill, what in ((steady, colour, "steady"), (~steady, "none", "not steady")):
                if mask.any():
                    err = rows.loc[mask, f"{column}_err"] if column == "mu_bulk" else None
                    ax.errorbar(rows.loc[mask, "I_bulk"], rows.loc[mask, column], yerr=err,
                                fmt=marker, mfc=fill, mec=colour, ecolor=colour,
                                label=f"DEM e_n = {e_n:g} ({what})")
        paper = table[np.isclose(table["e_n"], e_n) & table["I_paper_steady"].notna()]
        axes[2].plot(paper["theta_deg"], paper["I_paper_steady"], "-x", color=colour,
                     label=f"paper's model steady I, e_n = {e_n:g}")
        steady = rows["is_steady"] == 1
        for mask, fill, what in ((steady, colour, "steady"), (~steady, "none", "not steady")):
            if mask.any():
                axes[2].plot(rows.loc[mask, "theta_deg"], rows.loc[mask, "I_bulk"], marker,
                             mfc=fill, mec=colour, ls="none",
                             label=f"DEM I_bulk, e_n = {e_n:g} ({what})")
        _draw_balance(axes[3], rows, colour, marker)
    axes[0].set(xlabel="I", ylabel="mu = |tau_yx| / P (bulk)", title="(a) friction")
    axes[1].set(xlabel="I", ylabel="phi (bulk)", title="(b) solids fraction")
    axes[2].set(xlabel="theta (deg)", ylabel="I (bulk)", yscale="log",
                title="(c) steady I at each angle")
    axes[3].axhline(1.0, color="k", lw=0.8)
    axes[3].set(xlabel="theta (deg)", ylabel="mu_bulk / [tan(theta) (1 - N1 / 2P)]",
                title="(d) momentum balance")
    for ax in axes[:3]:
        ax.legend(fontsize=7)
    fig.suptitle("Steady DEM bulk values (symbols; open: not steady) against the paper's laws "
                 "(lines)", fontsize=10)
    fig.tight_layout()
    return fig
