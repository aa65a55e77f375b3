"""Which of the config's cases stand for the paper's: the nearest angle, and the note a figure
carries when the config lacks what the paper shows (a figure never fails for that reason)."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING, TypeVar

if TYPE_CHECKING:
    from matplotlib.figure import Figure

T = TypeVar("T")


def nearest(items: Sequence[T], angle_of, wanted: float, tolerance: float | None = None,
            exclude: Sequence[T] = ()) -> T | None:
    """The item whose angle is nearest ``wanted`` (ties: the steeper), not in ``exclude``
    and within ``tolerance`` degrees if given; None if there is none."""
    best = None
    for item in items:
        if any(item is other for other in exclude):
            continue
        gap = abs(angle_of(item) - wanted)
        if tolerance is not None and gap > tolerance + 1e-9:
            continue
        key = (gap, -angle_of(item))
        if best is None or key < best[0]:
            best = (key, item)
    return None if best is None else best[1]


def stand_in(wanted: float, found: float | None) -> str:
    """'' if the paper's angle is there, else what stands in for it."""
    if found is None:
        return f"paper's {wanted:g} deg: no case in the config"
    if abs(found - wanted) > 1e-9:
        return f"paper's {wanted:g} deg: config's nearest {found:g} deg"
    return ""


def add_note(fig: Figure, lines: Sequence[str]) -> None:
    """The figure's notes (missing cases, stand-ins) under the panels, with gid ``note``."""
    text = "; ".join(line for line in lines if line)
    if not text:
        return
    wrapped = "\n".join(textwrap.wrap(text, int(15 * fig.get_figwidth())))
    n_lines = wrapped.count("\n") + 1
    height = n_lines * 8 * 1.4 / (72 * fig.get_figheight())  # 8 pt lines, in figure fractions
    fig.subplots_adjust(bottom=min(fig.subplotpars.bottom + height + 0.01, 0.45))
    note = fig.text(0.01, 0.005, wrapped, fontsize=8, va="bottom", ha="left",
                    color="tab:red", gid="note")
    _clear_of_note(fig, note)


def _clear_of_note(fig: Figure, note) -> None:
    """Raise the panels until their labels clear the note by 4 pt: measured on the drawn
    figure, since a panel of fixed aspect (a bed snapshot) moves by less than its slot."""
    margin = 4.0 * fig.dpi / 72.0
    for _ in range(4):
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        lowest = min((ax.get_tightbbox(renderer).y0 for ax in fig.axes if ax.get_visible()),
                     default=None)
        if lowest is None:
            return
        short = note.get_window_extent(renderer).y1 + margin - lowest
        if short <= 0 or fig.subplotpars.bottom >= 0.45:
            return
        fig.subplots_adjust(bottom=min(fig.subplotpars.bottom + 1.5 * short / fig.bbox.height,
                                       0.45))


def missing_panel(ax, text: str) -> None:
    """A panel left empty because its case is not in the config: it says so."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9,
            color="tab:red", wrap=True, gid="missing")
    ax.set_xticks([])
    ax.set_yticks([])


def legend(ax, **options) -> None:
    """The legend of ``ax``, if it has a labelled artist (an empty figure has none)."""
    if options.get("handles") or ax.get_legend_handles_labels()[0]:
        ax.legend(**options)
