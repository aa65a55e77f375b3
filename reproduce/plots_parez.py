"""Paper Fig. 4: our numerical solution of the linear mu(I) start-up (the workflow's continuum
runs of the ``linear`` scene, symbols) against the Parez series with the same parameters,
phi and h: (a) v(y) at several times at 24 deg, one-term (Sec. IV A, dashed) and three-term
(solid) solutions; (b) v_avg(t) at every angle, one-term solution (solid)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from analysis.fit_files import read_fit, read_paper
from analysis.plots_rheology import laws_for
from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure
from continuum.parez import paper_t1, parez_one_term_v_avg, parez_one_term_velocity, parez_velocity
from continuum.run_files import RunFiles, read_run

from .stand_ins import add_note, legend, missing_panel, nearest, stand_in

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: how far past T1 the default report times of panel (a) reach, and its time axis in (b)
T1_SPAN_A, T1_SPAN_B = 4.0, 6.0


def run_physics(run: RunFiles) -> dict:
    """theta, tan_theta_r, b, phi, h of a linear-law run: the law from the parameter source
    its summary names (the paper's table or a fit file), phi and h from its series (both
    constant without dilatancy and dilation, checked)."""
    summary, where = run.summary, run.folder / "summary.json"
    if summary.get("effects", {}).get("rheology") != "linear":
        raise ValueError(f"{where}: rheology is {summary.get('effects', {}).get('rheology')!r}, "
                         "Fig. 4 needs runs of the linear law (scene 'linear')")
    source = str(summary.get("parameters", "paper"))
    rheology = (read_paper() if source == "paper" else read_fit(source)).rheology
    found = laws_for(rheology, float(summary["e_n"]), source, strict=False)
    if "linear" not in found:
        raise ValueError(f"{where}: its parameter source {source} has no linear law for "
                         f"e_n = {summary['e_n']}")
    series = run.timeseries
    h, phi = (series[c].to_numpy(dtype=float) for c in ("h", "phi_bulk"))
    if np.ptp(h) > 1e-9 * h[0] or np.ptp(phi) > 1e-9 * phi[0]:
        raise ValueError(f"{run.folder / 'timeseries.csv'}: h or phi_bulk varies; the Parez "
                         "solution assumes both constant (a run with dilatancy or dilation?)")
    return {"theta_deg": float(summary["angle"]), **found["linear"], "phi": float(phi[0]),
            "h": float(h[0])}


def _args(p: dict) -> tuple:
    return p["theta_deg"], p["tan_theta_r"], p["b"], p["phi"], p["h"]


def default_times(run: RunFiles, p: dict, n_max: int = 7) -> list[float]:
    """The run's profile times within T1_SPAN_A T1 (at most ``n_max``, spread evenly)."""
    if run.profiles is None:
        return []
    t1 = paper_t1(p["theta_deg"], p["b"], p["phi"], p["h"])
    times = [t for t in sorted(set(run.profiles["t"])) if 0 < t <= T1_SPAN_A * t1]
    if len(times) > n_max:
        times = [times[k] for k in np.linspace(0, len(times) - 1, n_max).round().astype(int)]
    return times


def _profiles_panel(ax, run: RunFiles, times: Sequence[float]) -> list[str]:
    p = run_physics(run)
    plt = pyplot()
    colours = plt.cm.plasma(np.linspace(0.0, 0.85, len(times)))
    y = np.linspace(0.0, p["h"], 200)
    missing = []
    for t, colour in zip(times, colours, strict=True):
        rows = run.profiles[np.isclose(run.profiles["t"], t)] if run.profiles is not None else []
        if len(rows) == 0:
            missing.append(f"{t:g}")
            continue
        step = max(1, len(rows) // 25)
        (num,) = ax.plot(rows["v"].to_numpy()[::step], rows["y"].to_numpy()[::step], "o",
                         color=colour, ms=4, ls="none", label=f"t = {t:g}")
        num.set_gid(f"numerical:v:t{t:g}")
        (one,) = ax.plot(parez_one_term_velocity(y, t, *_args(p)), y, "--", color=colour, lw=1)
        one.set_gid(f"parez1:v:t{t:g}")
        (three,) = ax.plot(parez_velocity(y, t, *_args(p), n_terms=3), y, "-", color=colour,
                           lw=1)
        three.set_gid(f"parez3:v:t{t:g}")
    ax.set(xlabel="v / sqrt(g d)", ylabel="y / d")
    ax.set_title(f"(a) theta = {p['theta_deg']:g} deg: symbols numerical, dashed one-term, "
                 "solid three-term", loc="left", fontsize=8)
    legend(ax, fontsize=7)
    return missing


def _v_avg_panel(ax, runs: Sequence[RunFiles]) -> None:
    physics = [run_physics(r) for r in runs]
    t_max = T1_SPAN_B * max(paper_t1(p["theta_deg"], p["b"], p["phi"], p["h"]) for p in physics)
    plt = pyplot()
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(runs)))
    t = np.linspace(0.0, t_max, 300)
    for run, p, colour in zip(runs, physics, colours, strict=True):
        rows = run.timeseries[run.timeseries["t"] <= t_max]
        (num,) = ax.plot(rows["t"], rows["v_avg"], "o", color=colour, ms=5, ls="none",
                         label=f"{p['theta_deg']:g} deg")
        num.set_gid(f"numerical:v_avg:theta{p['theta_deg']:g}")
        (one,) = ax.plot(t, parez_one_term_v_avg(t, *_args(p)), "-", color=colour, lw=1.2)
        one.set_gid(f"parez1:v_avg:theta{p['theta_deg']:g}")
    ax.set(xlabel="t / sqrt(d/g)", ylabel="v_avg / sqrt(g d)", xlim=(0, t_max))
    ax.set_title("(b) symbols numerical, solid one-term", loc="left", fontsize=8)
    legend(ax, fontsize=7)


def plot_parez(runs: Sequence[RunFiles], theta: float, times: Sequence[float] | None) -> Figure:
    """Fig. 4 from the linear-law runs (any angles). gids: ``numerical:v:t<T>``,
    ``parez1:v:t<T>``, ``parez3:v:t<T>``, ``numerical:v_avg:theta<a>``,
    ``parez1:v_avg:theta<a>``, ``missing``, ``note``."""
    plt = pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(12, 5))
    runs = sorted(runs, key=lambda r: float(r.summary["angle"]))
    notes = []
    pick = nearest(runs, lambda r: float(r.summary["angle"]), theta)
    if pick is None:
        missing_panel(ax_a, "no continuum run of the linear scene in the config")
        missing_panel(ax_b, "no continuum run of the linear scene in the config")
        notes.append("the config has no continuum run of scene 'linear'")
    else:
        notes.append(stand_in(theta, float(pick.summary["angle"])))
        chosen = list(times) if times else default_times(pick, run_physics(pick))
        missing = _profiles_panel(ax_a, pick, chosen)
        if pick.profiles is None:
            notes.append(f"{pick.folder}: no profiles.csv (outputs.profiles: false)")
        elif missing:
            notes.append(f"no numerical profile at t = {', '.join(missing)}")
        _v_avg_panel(ax_b, runs)
        p = run_physics(pick)
        notes.append(f"linear law tan theta_r = {p['tan_theta_r']:g}, b = {p['b']:g}; "
                     f"phi = {p['phi']:g}, h = {p['h']:g} d (paper: h ~ 50 d)")
    fig.suptitle("Fig. 4: the Parez analytic solutions (lines) against our numerical "
                 "solution of the linear law (symbols)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    add_note(fig, notes)
    return fig


def _read_runs(paths: Sequence[Path] | None) -> list[RunFiles]:
    return [read_run(path) for path in paths or ()]


def _options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--theta", type=float, default=24.0, help="angle of panel (a)")
    parser.add_argument("--times", type=float, nargs="+", default=None,
                        help="times of panel (a) (default: the run's, up to 4 T1)")


@figure("fig04_parez_numerical",
        Tables("runs", _read_runs, many=True, flag="--runs", optional=True,
               help="continuum run folders of the linear scene (summary.json or the folder)"),
        options=_options, help="Fig. 4: Parez one- and three-term solutions vs our numerics",
        workflow={"family": "dem", "e_n": 0.5, "continuum": "linear", "args": "--theta 24"})
def fig04_parez_numerical(runs: list[RunFiles] | None, theta: float,
                          times: list[float] | None) -> Figure:
    return plot_parez(runs or [], theta, times)
