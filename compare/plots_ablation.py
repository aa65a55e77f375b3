"""One continuum model against its ablation (paper Figs. 13-15): variable against constant
layer height (mk_n1 vs mk_const_h), with against without N1 (mk_n1 vs mk_no_n1). Solid lines:
the full model, dashed: the ablation; no DEM. The lines are v_avg, as the paper's captions
of Figs. 13 and 15 have it, or v_avg - v_slip, as its text of Fig. 13 has it (the scenes run
without slip, so v_slip = 0 and the two agree).

gids: ``<kind>:<v_avg | v_rel>:theta<T>`` and ``<kind>:<field>:t<T>`` (kind solid | dashed).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from continuum.run_files import RunFiles

from .matching import angles_text, same
from .plot_style import LINESTYLES, T_LABEL, angle_colour, empty_panel, time_style
from .plots_profiles import FIELDS, continuum_at


def run_at(runs: Sequence[RunFiles] | None, theta: float) -> RunFiles | None:
    match = [r for r in runs or [] if same(r.theta, theta)]
    return match[0] if match else None


#: what draw_pairs can draw of a run: the axis label of each quantity
PAIR_LABELS = {"v_avg": "v_avg / sqrt(g d)", "v_rel": "(v_avg - v_slip) / sqrt(g d)"}


def pair_series(run: RunFiles, quantity: str = "v_avg") -> tuple[np.ndarray, np.ndarray]:
    """(t, v_avg) or, for ``v_rel``, (t, v_avg - v_slip) of a run, sorted by t."""
    ts = run.timeseries.sort_values("t")
    v = ts["v_avg"] - ts["v_slip"] if quantity == "v_rel" else ts["v_avg"]
    return ts["t"].to_numpy(float), v.to_numpy(float)


def settle_time(t: np.ndarray, v: np.ndarray, tol: float = 0.02) -> float:
    """The first time after which v stays within ``tol`` of its last value (the last time
    for a series that never settles)."""
    off = np.abs(v - v[-1]) > tol * max(abs(float(v[-1])), 1e-12)
    return float(t[np.nonzero(off)[0][-1] + 1]) if off.any() else float(t[0])


def nice_ceil(x: float) -> float:
    """The smallest of 1, 2, 5 x 10^k at or above x."""
    if x <= 0:
        return 1.0
    k = 10.0 ** np.floor(np.log10(x))
    return float(next(m * k for m in (1, 2, 5, 10) if m * k >= x * (1 - 1e-12)))


def draw_pairs(ax, angles: Sequence[float], lines: dict[str, Sequence[RunFiles] | None],
               t_max: float | None = None, quantity: str = "v_avg") -> list[str]:
    """``quantity`` (PAIR_LABELS) against t at each angle: the solid and the dashed model, up
    to ``t_max`` (default: twice the time the slowest run takes to settle within 2 %); notes
    on the runs missing or ended by the model."""
    if quantity not in PAIR_LABELS:
        raise ValueError(f"draw_pairs: quantity {quantity!r} is not one of {list(PAIR_LABELS)}")
    missing: dict[str, list[float]] = {kind: [] for kind in lines}
    notes: list[str] = []
    settle = []
    drawn = 0
    for theta in angles:
        colour = angle_colour(theta)
        for kind, runs in lines.items():
            run = run_at(runs, theta)
            if run is None:
                missing[kind].append(theta)
                continue
            t, v = pair_series(run, quantity)
            settle.append(settle_time(t, v))
            if run.ended_early:
                notes.append(f"{theta:g} deg, {run.model}: the run ends, {run.ended_early}")
            (art,) = ax.plot(t, v, LINESTYLES[kind], color=colour, lw=1.4, marker=".",
                             ms=3, label=f"{theta:g} deg, {run.model}")
            art.set_gid(f"{kind}:{quantity}:theta{theta:g}")
            drawn += 1
    if not drawn:
        empty_panel(ax, "no continuum run at these angles")
    if t_max is None and settle:
        t_max = nice_ceil(2.0 * max(settle))
    if t_max is not None:
        ax.set_xlim(0.0, t_max)
    ax.set(xlabel=T_LABEL, ylabel=PAIR_LABELS[quantity])
    if drawn:
        ax.legend(fontsize=7, loc="lower right")
    return notes + [f"{kind} lines: no run at {angles_text(m)} deg in this config"
                    for kind, m in missing.items() if m]


def draw_ablation_profiles(axes: Sequence, fields: Sequence[str], times: Sequence[float],
                           lines: dict[str, RunFiles | None]) -> list[str]:
    """Profiles of ``fields`` against y at ``times``, solid and dashed model; notes on what
    is missing."""
    notes = [f"{kind} lines: no run at this angle in this config"
             for kind, run in lines.items() if run is None]
    for ax, name in zip(axes, fields, strict=True):
        field = FIELDS[name]
        for k, t in enumerate(times):
            colour, _ = time_style(k)
            for kind, run in lines.items():
                prof = None if run is None else continuum_at(run, t)
                if prof is None:
                    if run is not None:
                        notes.append(f"{run.model}: no profile at t = {t:g} (run reports "
                                     f"{angles_text(sorted(run.profiles['t'].unique()))})")
                    continue
                (art,) = ax.plot(prof[field.continuum], prof["y"], LINESTYLES[kind],
                                 color=colour, lw=1.4,
                                 label=f"t = {t:g}" if kind == "solid" else None)
                art.set_gid(f"{kind}:{name}:t{t:g}")
        if not any(run is not None for run in lines.values()):
            empty_panel(ax, "no continuum run")
        ax.set(xlabel=field.label, ylabel="y / d")
    return notes
