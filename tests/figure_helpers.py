"""Helpers of the figure tests: the one artist of a gid, its data, a PNG check."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.plots import artists_by_gid

PNG = b"\x89PNG\r\n\x1a\n"


def one(fig, gid):
    found = artists_by_gid(fig, gid)
    assert len(found) == 1, f"{gid}: {len(found)} artists"
    return found[0]


def xy(fig, gid):
    line = one(fig, gid)
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def is_png(path: Path, min_size: int = 20_000) -> bool:
    return path.read_bytes()[:8] == PNG and path.stat().st_size > min_size


def drawn_texts(fig) -> list:
    """(text, its box in display units) of every text drawing ``fig`` draws: a tick label
    beyond the axis' limits exists but is not drawn, and is not among them."""
    from unittest import mock

    from matplotlib.text import Text

    drawn, draw = [], Text.draw

    def record(text, renderer):
        draw(text, renderer)
        if text.get_visible():
            drawn.append((text, text.get_window_extent(renderer)))

    with mock.patch.object(Text, "draw", record):
        fig.canvas.draw()
    return drawn


def overlapping_texts(fig, gap_pt: float = 4.0) -> list[tuple[str, str]]:
    """Pairs of visible, non-empty texts of ``fig`` (titles, labels, tick labels, notes) that
    overlap, or that share a line and come closer than ``gap_pt`` points along it: text run
    into text (two tick labels 4 px apart read as one number, "20.00.0"); a rotated text (a y
    label) counts only where it overlaps."""
    boxes = [(t, box) for t, box in drawn_texts(fig) if t.get_text().strip()]
    gap = gap_pt * fig.dpi / 72.0
    found = []
    for i, (a, box_a) in enumerate(boxes):
        for b, box_b in boxes[i + 1:]:
            dx = min(box_a.x1, box_b.x1) - max(box_a.x0, box_b.x0)
            dy = min(box_a.y1, box_b.y1) - max(box_a.y0, box_b.y0)
            level = a.get_rotation() % 180 == 0 and b.get_rotation() % 180 == 0
            if dy > 0 and (dx > 0 or level and dx > -gap):
                found.append((a.get_text(), b.get_text()))
    return found


def texts_outside(fig, margin_px: float = 1.0) -> list[str]:
    """The drawn, non-empty texts of ``fig`` that run past its edges (a note cut off at the
    right of the saved PNG)."""
    edge = fig.bbox
    return [t.get_text() for t, box in drawn_texts(fig) if t.get_text().strip()
            and (box.x0 < edge.x0 - margin_px or box.x1 > edge.x1 + margin_px
                 or box.y0 < edge.y0 - margin_px or box.y1 > edge.y1 + margin_px)]


def _data_points(ax, renderer, step_px: float = 2.0) -> np.ndarray:
    """Display coordinates of what ``ax`` draws as data: every marker and scatter point, and
    points every ``step_px`` along each drawn line, kept where the axes shows them."""
    from matplotlib.collections import PathCollection

    points = []
    for line in ax.get_lines():
        if not line.get_visible():
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if line.get_marker() not in ("", " ", "None", None):
            points.append(xy)
        if line.get_linestyle() not in ("", " ", "None") and len(xy) > 1:
            for a, b in zip(xy[:-1], xy[1:], strict=True):
                n = max(int(np.ceil(np.hypot(*(b - a)) / step_px)), 1)
                points.append(a + np.linspace(0.0, 1.0, min(n, 4000) + 1)[:, None] * (b - a))
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and coll.get_visible() and len(coll.get_offsets()):
            xy = coll.get_offset_transform().transform(np.asarray(coll.get_offsets(), float))
            points.append(xy[np.all(np.isfinite(xy), axis=1)])
    if not points:
        return np.empty((0, 2))
    xy = np.concatenate(points)
    box = ax.get_window_extent(renderer)
    inside = ((xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1)
              & (xy[:, 1] >= box.y0) & (xy[:, 1] <= box.y1))
    return xy[inside]


def _overlays(fig, renderer):
    """(label, box, host axes) of every legend, and of every inset: an axes drawn within
    another axes' area (a twin shares the area and is not one)."""
    axes = _all_axes(fig)
    boxes = {ax: ax.get_window_extent(renderer) for ax in axes}
    for ax in axes:
        legend = ax.get_legend()
        if legend is not None and legend.get_visible():
            yield f"legend of {ax.get_title(loc='left') or ax.get_title() or 'axes'}", \
                legend.get_window_extent(renderer), ax
    for legend in fig.legends:
        yield "figure legend", legend.get_window_extent(renderer), None
    for inset in axes:
        for host in axes:
            a, b = boxes[inset], boxes[host]
            if (inset is not host and a.width * a.height < 0.8 * b.width * b.height
                    and a.x0 >= b.x0 - 1 and a.x1 <= b.x1 + 1 and a.y0 >= b.y0 - 1
                    and a.y1 <= b.y1 + 1):
                yield f"inset {inset.get_title() or ''} in " \
                      f"{host.get_title(loc='left') or host.get_title() or 'axes'}", a, host


def overlays_over_data(fig, step_px: float = 2.0) -> list[tuple[str, int]]:
    """(what, how many data points it hides) for every legend or inset of ``fig`` that lies
    over data: a marker, a scatter point or a stretch of a line of the axes it sits on, or of
    any axes sharing that area (a twin's right-hand series counts)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    axes = _all_axes(fig)
    found = []
    for what, box, host in _overlays(fig, renderer):
        under = axes if host is None else [
            ax for ax in axes if ax.get_window_extent(renderer).overlaps(box)
            and not _inside(ax.get_window_extent(renderer), box)]
        hidden = 0
        for ax in under:
            xy = _data_points(ax, renderer, step_px)
            hidden += int(np.sum((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1)
                                 & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1)))
        if hidden:
            found.append((what, hidden))
    return found


def _all_axes(fig) -> list:
    """Every visible axes of ``fig``, an inset (``ax.inset_axes``, a child) included."""
    axes = [ax for ax in fig.axes if ax.get_visible()]
    return axes + [child for ax in axes for child in ax.child_axes if child.get_visible()]


def _inside(a, b) -> bool:
    """Whether box ``a`` lies within box ``b`` (an inset lying in the legend's box is its own
    overlay, not data under it)."""
    return a.x0 >= b.x0 - 1 and a.x1 <= b.x1 + 1 and a.y0 >= b.y0 - 1 and a.y1 <= b.y1 + 1


def figure_commands(workdir: Path, out: str = "drawn.png") -> dict[str, list[str]]:
    """The ``python -m reproduce figure`` arguments each paper figure of a finished workflow
    was drawn with, by figure name, read from Snakemake's record of each job's command (so a
    test can draw the very figure in-process); ``--out`` names ``out`` instead, and the log
    redirection is left off."""
    import base64
    import json
    import shlex

    commands = {}
    for record in (workdir / ".snakemake" / "metadata").iterdir():
        try:
            path = base64.b64decode(record.name.replace("@", "/") + "==").decode()
        except ValueError:
            continue
        if "/paper/fig" not in path or not path.endswith(".png"):
            continue
        words = shlex.split(json.loads(record.read_text())["shellcmd"].split(" 2> ")[0])
        assert words[:3] == ["python", "-m", "reproduce"], words
        at = words.index("--out")
        commands[Path(path).stem] = words[3:at] + ["--out", out] + words[at + 2:]
    return dict(sorted(commands.items()))
