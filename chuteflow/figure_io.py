"""The one figure convention: a plotting function takes tables and returns a Figure; this
saver writes it. Matplotlib runs on the Agg backend, loaded only when a figure is made."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

from .atomic_io import write_bytes_atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: dots per inch of every saved PNG
DPI = 110


def pyplot():
    """matplotlib.pyplot on the Agg backend (imported on first use, not with this module)."""
    import matplotlib  # lazy: matplotlib, only when a figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: matplotlib, only when a figure is drawn

    return plt


def save_figure(fig: Figure, out: str | Path) -> Path:
    """Render ``fig`` as PNG in memory, then write it atomically to ``out``; close it.

    Nothing touches the disk before the PNG is complete, so a failed rendering leaves no
    temporary file (and an earlier ``out`` unchanged).
    """
    out = Path(out)
    try:
        if out.suffix.lower() != ".png":
            raise ValueError(f"--out {out}: figures are PNG, the name must end in .png")
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=DPI)
        return write_bytes_atomic(out, buffer.getvalue())
    finally:
        pyplot().close(fig)
