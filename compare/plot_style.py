"""How the DEM-against-continuum paper figures look: DEM symbols, continuum lines (solid: the
figure's main model, dashed: the one it is set against), a colour per angle or report time,
and the notes saying what the config lacks."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

import numpy as np

from analysis.plots import Figure, plt

#: report-time styles in the paper's order (Figs. 5, 9: black circles, red squares, ...)
TIME_COLOURS = ("black", "tab:red", "tab:blue", "tab:purple", "tab:green", "tab:orange")
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">")
LINESTYLES = {"solid": "-", "dashed": "--"}
T_LABEL = "t / sqrt(d/g)"
NOTE_FONTSIZE = 8


def angle_colour(theta: float):
    """One tab10 colour per even angle: any five neighbouring even angles differ."""
    return plt.cm.tab10((int(round(theta / 2.0)) - 10) % 10)


def time_style(k: int) -> tuple[str, str]:
    return TIME_COLOURS[k % len(TIME_COLOURS)], MARKERS[k % len(MARKERS)]


def angle_marker(theta: float) -> str:
    return MARKERS[int(round(theta / 2.0)) % len(MARKERS)]


def new_figure(rows: int, cols: int, width: float = 4.3, height: float = 3.8):
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows + 0.6),
                             squeeze=False)
    return fig, axes.ravel()


def finish(fig: Figure, title: str, notes: Sequence[str] = ()) -> Figure:
    """Title on top, the non-empty notes (what is missing, what differs) below the panels."""
    notes = [n for n in dict.fromkeys(notes) if n]
    height = fig.get_figheight()
    bottom = (0.15 + 0.17 * len(notes)) / height if notes else 0.0
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0.0, bottom, 1.0, 1.0 - 0.45 / height))
    if notes:
        text = fig.text(0.01, 0.08 / height, "\n".join(notes), fontsize=NOTE_FONTSIZE,
                        va="bottom", ha="left", color="dimgray")
        text.set_gid("notes")
        fit_width(text, fig)
    return fig


def fit_width(text, fig: Figure) -> None:
    """Wrap each line of ``text`` so that it ends inside the figure (a narrow figure's long
    note ran past its right edge), measured on the drawn text."""
    box = text.get_window_extent(fig.canvas.get_renderer())
    room = fig.bbox.x1 - box.x0 - 0.01 * fig.bbox.width
    if box.width <= room:
        return
    lines = text.get_text().split("\n")
    widest = max(len(line) for line in lines)
    columns = max(20, int(widest * room / box.width) - 2)
    text.set_text("\n".join(textwrap.fill(line, columns, subsequent_indent="  ")
                             for line in lines))


def panel_letters(axes) -> None:
    for k, ax in enumerate(axes):
        ax.set_title(f"({chr(ord('a') + k)})", loc="left", fontsize=10, fontweight="bold")


def legend(ax, **options) -> None:
    """The axes' legend, if anything in it has a label."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, **options)


def empty_panel(ax, message: str, corner: bool = False) -> None:
    """A panel without (some of its) data says why: centred, or in the upper left corner."""
    x, y, ha, va = (0.04, 0.96, "left", "top") if corner else (0.5, 0.5, "center", "center")
    text = ax.text(x, y, textwrap.fill(message, 34), transform=ax.transAxes,
                   ha=ha, va=va, fontsize=8, color="dimgray")
    text.set_gid("empty")


def clip_dilute(ax, values: np.ndarray, axis: str = "x") -> bool:
    """Keep the dilute surface strips (P -> 0: I, eta without bound) from squashing a
    profile: the axis ends at 1.3 x the 90th percentile; True if some values are off-scale."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    if values.size < 4:
        return False
    top = 1.3 * float(np.percentile(values, 90))
    if not (0 < top < float(values.max())):
        return False
    low = min(0.0, float(values.min()))
    (ax.set_xlim if axis == "x" else ax.set_ylim)(low, top)
    return True


def thinned(n: int, most: int = 400) -> slice:
    """Every k-th row so that at most ``most`` of ``n`` dense points are drawn."""
    return slice(None, None, max(1, -(-n // most)))
