"""Shared pieces of the analysis figures: Agg backend, checked CSV reading, atomic PNG saving.

The plotting functions live in ``figures_rheology`` (Figs. 1, 3a: mu, phi, N1/P against I),
``figures_case`` (one DEM case: profiles, series, spectra) and ``figures_compare`` (DEM
against continuum, Figs. 10-12). Each takes DataFrames/dicts and returns a matplotlib Figure;
every plotted artist carries a ``gid`` (e.g. ``"dem:mu"``, ``"fit:mk"``) so tests can check
that it shows exactly its input. Only the CLI (``python -m analysis figure ...``) reads files
and writes PNGs.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["Figure", "plt", "read_csv_checked", "read_json_checked", "require_columns",
           "save_figure", "artists_by_gid"]

#: dots per inch of every saved PNG
DPI = 110


def require_columns(frame: pd.DataFrame, columns: Iterable[str], what: str) -> None:
    """Raise ValueError naming ``what`` and every missing column."""
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"{what}: missing column(s) {', '.join(missing)} "
                         f"(has: {', '.join(map(str, frame.columns))})")


def read_csv_checked(path: str | Path, columns: Iterable[str] = ()) -> pd.DataFrame:
    """Read a CSV; clear errors for a missing file, no rows, or missing columns."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: file not found")
    try:
        frame = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        raise ValueError(f"{path}: empty file") from None
    if len(frame) == 0:
        raise ValueError(f"{path}: no data rows")
    require_columns(frame, columns, str(path))
    return frame


def read_json_checked(path: str | Path) -> dict:
    """Read a JSON mapping; clear errors for a missing or invalid file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: file not found")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: top level must be a JSON object")
    return data


def save_figure(fig: Figure, out: str | Path) -> Path:
    """Save ``fig`` as PNG via a temp file in the same folder and ``os.replace``; close it."""
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise ValueError(f"--out {out}: figures are PNG, the name must end in .png")
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp.png", dir=out.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, format="png", dpi=DPI)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a PNG is for everyone to read
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        plt.close(fig)
    return out


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def artists_by_gid(fig: Figure, gid: str) -> list:
    """Every line or collection of ``fig`` whose gid is ``gid`` (for tests and checks)."""
    found = []
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.collections, *ax.texts, ax.title]:
            if artist.get_gid() == gid:
                found.append(artist)
    return found
