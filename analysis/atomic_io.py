"""Atomic output: a reader never sees a half-written file, and NaN never reaches a CSV.

Shared by every package that writes results (continuum, analysis, the DEM runner).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd


class NonFiniteOutputError(ValueError):
    """Raised instead of writing NaN or inf into a results file."""


def _check_finite(frame: pd.DataFrame, path: Path) -> None:
    numeric = frame.select_dtypes(include=[np.number])
    bad = ~np.isfinite(numeric.to_numpy(dtype=float))
    if bad.any():
        rows, cols = np.nonzero(bad)
        names = sorted({str(numeric.columns[c]) for c in cols})
        raise NonFiniteOutputError(
            f"refusing to write {path}: {bad.sum()} non-finite value(s) in column(s) "
            f"{', '.join(names)} (first at row {int(rows[0])})"
        )


def _umask_mask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _umask_mode() -> int:
    """The mode a plain ``open(path, "w")`` would give (mkstemp alone gives 0600)."""
    return 0o666 & ~_umask_mask()


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` via a temporary file in the same folder and ``os.replace``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, _umask_mode())
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def write_csv_atomic(frame: pd.DataFrame, path: str | os.PathLike, **to_csv: object) -> Path:
    """Write ``frame`` as CSV atomically; raise :class:`NonFiniteOutputError` on NaN/inf."""
    path = Path(path)
    _check_finite(frame, path)
    to_csv.setdefault("index", False)
    return write_text_atomic(path, frame.to_csv(**to_csv))


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary sibling folder; on success it replaces ``path`` as a whole.

    On any exception the temporary folder is removed and ``path`` is left untouched,
    so nothing finished-looking is ever left behind by a failed job.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent))
    tmp.chmod(0o777 & ~_umask_mask())  # as mkdir would make it (mkdtemp alone gives 0700)
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if path.exists():
        old = path.with_name(f".{path.name}.old")
        shutil.rmtree(old, ignore_errors=True)
        os.replace(path, old)
        os.replace(tmp, path)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, path)
