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
