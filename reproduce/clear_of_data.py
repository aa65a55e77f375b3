"""Legends and insets moved off the data they would hide, on the finished figure.

A paper figure places its legends and insets where the paper has them; with our data a
legend may sit on a curve's end or an inset on the points it should leave visible. After the
figure is laid out, :func:`clear_overlays` moves each legend or inset that hides data to a
free corner of its axes; if none is free, it adds headroom above the data (the y axis grows
upwards) by the least of a few steps with which a corner is free, trying a two-column legend
at each step. What it counts as
hidden: any marker or scatter point, and any stretch of a drawn line, of the axes under the
box (twins, sharing the area, included: their artists are drawn over the legend); a legend
also keeps off the insets and the notes written in its axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PathCollection
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

#: legend locations tried, the figure's own first; upper ones are the ones headroom frees
UPPER = ("upper right", "upper left", "upper center")
LOCATIONS = (*UPPER, "lower right", "lower left", "center right", "center left",
             "lower center", "center")
#: how far the y range is stretched upwards, in turn, when no corner is free
HEADROOM = (1.15, 1.3, 1.5, 1.75, 2.0)
#: spacing of the points sampled along a drawn line, in pixels
STEP_PX = 2.0
#: the margin an inset keeps from its host's frame, in pixels
MARGIN_PX = 4.0


def _sampled_path(xy: np.ndarray, step: float) -> np.ndarray:
    """Points every ``step`` pixels along the polyline ``xy`` (display units)."""
    a, b = xy[:-1], xy[1:]
    n = np.clip(np.ceil(np.hypot(*(b - a).T) / step), 1, 4000).astype(int)
    segment = np.repeat(np.arange(len(a)), n)
    first = np.repeat(np.cumsum(n) - n, n)
    fraction = ((np.arange(n.sum()) - first) / np.repeat(n, n))[:, None]
    return np.vstack([a[segment] + fraction * (b - a)[segment], xy[-1:]])


def data_points(ax: Axes) -> np.ndarray:
    """Display coordinates of what ``ax`` shows as data: markers, scatter points and points
    along every drawn line, inside the axes' frame."""
    chunks = []
    for line in ax.get_lines():
        if not line.get_visible():
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        xy = xy[np.isfinite(xy).all(axis=1)]
        if line.get_marker() not in ("", " ", "None", None):
            chunks.append(xy)
        if line.get_linestyle() not in ("", " ", "None") and len(xy) > 1:
            chunks.append(_sampled_path(xy, STEP_PX))
    for collection in ax.collections:
        if isinstance(collection, PathCollection) and collection.get_visible():
            offsets = np.asarray(collection.get_offsets(), float)
            if len(offsets):
                xy = collection.get_offset_transform().transform(offsets)
                chunks.append(xy[np.isfinite(xy).all(axis=1)])
    if not chunks:
        return np.empty((0, 2))
    xy = np.vstack(chunks)
    frame = ax.bbox
    keep = ((xy[:, 0] >= frame.x0) & (xy[:, 0] <= frame.x1)
            & (xy[:, 1] >= frame.y0) & (xy[:, 1] <= frame.y1))
    return xy[keep]


def hidden(box: Bbox, xy: np.ndarray) -> int:
    """How many of the data points ``xy`` (display units) lie inside ``box``."""
    return int(np.sum((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1)
                      & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1)))


def _same_area(a: Axes, b: Axes) -> bool:
    return bool(np.allclose(a.bbox.extents, b.bbox.extents, atol=1.0))


@dataclass
class _Host:
    """An axes with its twins: what a legend or inset on it covers."""

    layers: list[Axes]

    def points(self) -> np.ndarray:
        """The data points of every layer, at the current limits."""
        return np.vstack([data_points(ax) for ax in self.layers])

    def stretch_up(self, factor: float, limits: list[tuple[float, float]]) -> None:
        """y ranges ``factor`` times their original ``limits``, grown upwards."""
        for ax, (low, high) in zip(self.layers, limits, strict=True):
            if ax.get_yscale() == "log" and low > 0 and high > 0:
                ax.set_ylim(low, low * (high / low) ** factor)
            else:
                ax.set_ylim(low, low + (high - low) * factor)


def _host_of(ax: Axes, axes: list[Axes]) -> _Host:
    return _Host([other for other in axes if _same_area(other, ax)])


def _free_legend(legend, host: _Host, renderer, obstacles: list[Bbox]) -> bool:
    """Move ``legend`` to the first location where it hides nothing; whether one was found."""
    start = legend._loc  # the figure's own choice is tried first
    codes = [start, *(legend.codes[name] for name in LOCATIONS)]
    points = host.points()
    for code in dict.fromkeys(codes):
        legend.set_loc(code)
        box = legend.get_window_extent(renderer)
        if not hidden(box, points) and not any(box.overlaps(o) for o in obstacles):
            return True
    legend.set_loc(start)
    return False


def _in_columns(legend, columns: int):
    """The same legend (entries, size, title) drawn in ``columns`` columns, replacing it."""
    ax, title = legend.axes, legend.get_title().get_text()
    labels = [text.get_text() for text in legend.texts]
    return ax.legend(legend.legend_handles, labels, ncols=columns,
                     fontsize=legend.prop.get_size(), title=title or None,
                     title_fontsize=legend.get_title().get_fontsize(), loc=legend._loc)


def _place_legend(legend, host: _Host, renderer, obstacles: list[Bbox]) -> None:
    """Free corner, else the least headroom with which a corner is free, in one column or
    (four entries or more) two."""
    if _free_legend(legend, host, renderer, obstacles):
        return
    limits = [ax.get_ylim() for ax in host.layers]
    layouts = (1, 2) if len(legend.legend_handles) >= 4 else (1,)
    for factor in HEADROOM:
        host.stretch_up(factor, limits)
        for columns in layouts:
            if legend._ncols != columns:
                legend = _in_columns(legend, columns)
            if _free_legend(legend, host, renderer, obstacles):
                return
    if legend._ncols != 1:
        _in_columns(legend, 1)
    host.stretch_up(1.0, limits)


def _inset_candidates(inset: Axes, frame: Bbox, renderer) -> list[tuple[Bbox, Bbox]]:
    """Positions that keep the inset's labels and title inside ``frame``: the corners and
    edge middles, the current position first; each as (the inset's frame, its labelled box)
    in display units."""
    own, tight = inset.bbox, inset.get_tightbbox(renderer)
    left, right = own.x0 - tight.x0, tight.x1 - own.x1
    below, above = own.y0 - tight.y0, tight.y1 - own.y1
    x_lo, x_hi = frame.x0 + MARGIN_PX + left, frame.x1 - MARGIN_PX - right - own.width
    y_lo, y_hi = frame.y0 + MARGIN_PX + below, frame.y1 - MARGIN_PX - above - own.height
    xs, ys = (x_lo, (x_lo + x_hi) / 2, x_hi), (y_hi, (y_lo + y_hi) / 2, y_lo)
    spots = [(own.x0, own.y0)]
    if x_lo <= x_hi and y_lo <= y_hi:
        spots += [(x, y) for y in ys for x in xs]
    return [(Bbox.from_bounds(x, y, own.width, own.height),
             Bbox.from_extents(tight.x0 + x - own.x0, tight.y0 + y - own.y0,
                               tight.x1 + x - own.x0, tight.y1 + y - own.y0))
            for x, y in spots]


def _move_inset(inset: Axes, spot: Bbox, fig: Figure) -> None:
    inset.set_axes_locator(None)
    inset.set_position(spot.transformed(fig.transFigure.inverted()))


def _place_inset(inset: Axes, host: _Host, renderer, fig: Figure) -> Bbox:
    """Move ``inset`` to a spot where it hides nothing (headroom if need be); its box."""
    candidates = _inset_candidates(inset, host.layers[0].bbox, renderer)
    limits = [ax.get_ylim() for ax in host.layers]
    for factor in (1.0, *HEADROOM):
        host.stretch_up(factor, limits)
        points = host.points()
        for spot, labelled in candidates:
            if not hidden(labelled, points):
                _move_inset(inset, spot, fig)
                return labelled
    host.stretch_up(1.0, limits)
    return inset.get_tightbbox(renderer)


def _notes(host: _Host, renderer) -> list[Bbox]:
    """The boxes of the texts written inside the axes (a panel's note): a legend keeps off."""
    return [text.get_window_extent(renderer) for ax in host.layers for text in ax.texts
            if text.get_visible() and text.get_text().strip()]


def clear_overlays(fig: Figure) -> Figure:
    """Every inset, then every legend, of ``fig`` moved off the data it would hide."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    axes = [ax for ax in fig.axes if ax.get_visible()]
    obstacles: dict[int, list[Bbox]] = {}
    for ax in axes:
        for inset in ax.child_axes:
            if inset.get_visible():
                box = _place_inset(inset, _host_of(ax, axes), renderer, fig)
                obstacles.setdefault(id(ax), []).append(box)
    for ax in axes:
        for inset in [ax, *ax.child_axes]:
            legend = inset.get_legend()
            if legend is None or not legend.get_visible():
                continue
            host = _host_of(ax, axes) if inset is ax else _Host([inset])
            others = obstacles.get(id(ax), []) if inset is ax else []
            others = others + _notes(host, renderer)
            _place_legend(legend, host, renderer, others)
    return fig
