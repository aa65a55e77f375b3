"""Paper Figs. 2 and 16: the bed drawn disk by disk, to scale (each disk a circle of its
radius), the frozen base disks (type 2) black and the flowing disks grey, in the chute frame
(x down the slope, y normal to it; gravity drawn as an arrow). Disks that cross the periodic
x boundary are drawn on both sides."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle
from matplotlib.ticker import MaxNLocator

from chuteflow.dem_files import read_bed, read_chute
from chuteflow.dumps import Snapshot, read_last_snapshot
from chuteflow.figure_io import pyplot
from chuteflow.figures import Tables, figure

from .stand_ins import add_note, stand_in

if TYPE_CHECKING:
    from matplotlib.figure import Figure

BASE_COLOUR, FLOW_COLOUR = "k", "0.62"
#: the paper's snapshots are of e_n = 0.5
PAPER_E_N = 0.5


def e_n_stand_in(e_n: float) -> str:
    return "" if abs(e_n - PAPER_E_N) < 1e-9 else f"paper's e_n = {PAPER_E_N:g}: here {e_n:g}"


def periodic_images(snap: Snapshot) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """x, y, radius, type of every disk plus its image across x = xlo or xhi where it
    crosses that boundary (so a disk cut by the periodic boundary is drawn whole)."""
    (xlo, xhi), _ = snap.box
    length = xhi - xlo
    x = xlo + np.mod(snap.x - xlo, length)
    left = x - snap.radius < xlo
    right = x + snap.radius > xhi
    xs = np.concatenate([x, x[left] + length, x[right] - length])
    pick = np.concatenate([np.arange(x.size), np.flatnonzero(left), np.flatnonzero(right)])
    return xs, snap.y[pick], snap.radius[pick], snap.kind[pick]


def draw_bed(ax, snap: Snapshot, theta: float | None = None, gid: str = "bed") -> None:
    """One snapshot on ``ax``: base black, flowing grey, equal aspect, the box's x range.
    gids: ``<gid>:base`` and ``<gid>:flow`` (PatchCollections, one circle per disk)."""

    x, y, r, kind = periodic_images(snap)
    for name, mask, colour in (("base", kind == 2, BASE_COLOUR), ("flow", kind != 2,
                                                                    FLOW_COLOUR)):
        circles = [Circle((a, b), c) for a, b, c in zip(x[mask], y[mask], r[mask],
                                                       strict=True)]
        collection = PatchCollection(circles, facecolor=colour, edgecolor="0.25",
                                     linewidth=0.3)
        collection.set_gid(f"{gid}:{name}")
        ax.add_collection(collection)
    (xlo, xhi), _ = snap.box
    ax.set_xlim(xlo, xhi)
    # no tick at the box's right end (beside the next panel's 0 it read as one number) nor at
    # the bottom of y (beside x's 0 in the corner)
    ax.xaxis.set_major_locator(MaxNLocator(nbins="auto", prune="upper"))
    ax.yaxis.set_major_locator(MaxNLocator(nbins="auto", prune="lower"))
    top = float(np.max(snap.y + snap.radius)) if snap.y.size else 1.0
    ax.set_ylim(float(np.min(snap.y - snap.radius)) - 0.5, top + 1.5)
    ax.set_aspect("equal")
    ax.set(xlabel="x / d")
    if theta is not None:
        s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
        x0, y0, arm = xlo + 0.82 * (xhi - xlo), top - 1.0, 0.12 * (xhi - xlo)
        ax.annotate("", xy=(x0 + arm * s, y0 - arm * c), xytext=(x0, y0),
                    arrowprops={"arrowstyle": "->", "color": "tab:blue"})
        ax.text(x0 + arm * s, y0 - arm * c, " g", color="tab:blue", fontsize=9)


def _title(snap: Snapshot) -> str:
    return f"t = {snap.time:g}: {snap.n_base} base, {snap.kind.size - snap.n_base} flowing"


def plot_snapshot(snap: Snapshot, theta: float, e_n: float, paper_angle: float) -> Figure:
    """Fig. 2: one snapshot of the bed at ``theta`` (the paper's: ``paper_angle``)."""
    plt = pyplot()
    (xlo, xhi), _ = snap.box
    height = float(np.ptp(np.append(snap.y, snap.box[1]))) if snap.y.size else 10.0
    fig, ax = plt.subplots(figsize=(max(5.0, 9.0 * (xhi - xlo) / max(height, 1.0)), 7.5))
    draw_bed(ax, snap, theta)
    ax.set_ylabel("y / d")
    ax.set_title(f"Fig. 2: bed at theta = {theta:g} deg, e_n = {e_n:g}, {_title(snap)}\n"
                 "black: frozen base disks (type 2), grey: flowing disks", fontsize=9)
    fig.tight_layout()
    notes = [stand_in(paper_angle, theta), e_n_stand_in(e_n)]
    if snap.n_base == 0:
        notes.append("the dump holds no base disk (type 2)")
    add_note(fig, notes)
    return fig


def plot_snapshots(snaps: Sequence[Snapshot], theta: float, e_n: float,
                   paper_angle: float, paper_times: Sequence[float]) -> Figure:
    """Fig. 16: the bed at several times side by side (same y scale)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(snaps), figsize=(3.6 * len(snaps) + 1, 7.5), sharey=True,
                             squeeze=False)
    for k, (ax, snap) in enumerate(zip(axes[0], snaps, strict=True)):
        draw_bed(ax, snap, theta if k == 0 else None, gid=f"bed:t{snap.time:g}")
        ax.set_title(_title(snap), fontsize=8)
    axes[0][0].set_ylabel("y / d")
    top = max(float(np.max(s.y + s.radius)) for s in snaps) + 1.5
    axes[0][0].set_ylim(min(float(np.min(s.y - s.radius)) for s in snaps) - 0.5, top)
    fig.suptitle(f"Fig. 16: the bed at theta = {theta:g} deg, e_n = {e_n:g} (black: base, "
                 "grey: flowing)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    times = ", ".join(f"{t:g}" for t in paper_times)
    add_note(fig, [stand_in(paper_angle, theta), e_n_stand_in(e_n),
                   f"paper's times t = {times}; here t = 0 (settled bed) and the ends of "
                   "the config's report windows"])
    return fig


def _case(path: Path) -> dict:
    chute = read_chute(path)
    return {"case": Path(path), "theta": chute.theta, "e_n": chute.e_n,
            "dumps": dict(chute.windows())}


def _snapshot_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--time", type=float, default=None,
                        help="report time of the dump window (default: the last)")
    parser.add_argument("--paper-angle", type=float, default=32.0, dest="paper_angle")


@figure("fig02_bed_snapshot", Tables("case", _case, help="DEM case folder (run.json, dumps/)"),
        options=_snapshot_options, help="Fig. 2: one snapshot of the bed, disks to scale",
        workflow={"family": "dem", "e_n": 0.5, "snapshot": 32, "args": "--paper-angle 32"})
def fig02_bed_snapshot(case: dict, time: float | None, paper_angle: float) -> Figure:
    dumps = case["dumps"]
    if time is not None and time not in dumps:
        raise ValueError(f"{case['case']}: no dump window at t = {time:g} "
                         f"(has {', '.join(f'{t:g}' for t in dumps)})")
    snap = read_last_snapshot(dumps[max(dumps) if time is None else time])
    return plot_snapshot(snap, case["theta"], case["e_n"], paper_angle)


def _snapshots_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--paper-angle", type=float, default=42.0, dest="paper_angle")
    parser.add_argument("--paper-times", type=float, nargs="+", default=[0, 2000, 5000, 10000],
                        dest="paper_times")


@figure("fig16_bed_snapshots", Tables("case", _case, help="DEM case folder (run.json, dumps/)"),
        Tables("bed", Path, flag="--bed", optional=True,
               help="the settled bed's folder (bed.dump: t = 0)"),
        options=_snapshots_options, help="Fig. 16: the bed at several times",
        workflow={"family": "dem", "e_n": 0.5, "snapshot": 42, "bed": True,
                  "args": "--paper-angle 42"})
def fig16_bed_snapshots(case: dict, bed: Path | None, paper_angle: float,
                        paper_times: list[float]) -> Figure:
    snaps = [read_bed(bed).snapshot()] if bed is not None else []
    snaps += [read_last_snapshot(path) for path in case["dumps"].values()]
    return plot_snapshots(snaps, case["theta"], case["e_n"], paper_angle, paper_times)
