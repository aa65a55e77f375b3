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


def overlapping_texts(fig, gap_pt: float = 4.0) -> list[tuple[str, str]]:
    """Pairs of visible, non-empty texts of ``fig`` (titles, labels, tick labels, notes) that
    overlap, or that share a line and come closer than ``gap_pt`` points along it: text run
    into text (two tick labels 4 px apart read as one number, "20.00.0")."""
    from matplotlib.text import Text

    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()
             and t.get_figure() is fig]
    boxes = [(t, t.get_window_extent(renderer)) for t in texts]
    gap = gap_pt * fig.dpi / 72.0
    found = []
    for i, (a, box_a) in enumerate(boxes):
        for b, box_b in boxes[i + 1:]:
            dx = min(box_a.x1, box_b.x1) - max(box_a.x0, box_b.x0)
            dy = min(box_a.y1, box_b.y1) - max(box_a.y0, box_b.y0)
            if dy > 0 and dx > -gap:
                found.append((a.get_text(), b.get_text()))
    return found
