"""Atomic output: a reader never sees a half-written file, and NaN never reaches a CSV.

Shared by every package that writes results (continuum, analysis, the DEM runner).

* :func:`write_text_atomic` / :func:`write_bytes_atomic`: one file via a temporary sibling and
  ``os.replace``.
* :func:`write_csv_atomic`: one table; NaN/inf refused (:class:`NonFiniteOutputError`).
* :func:`write_files_atomic`: several files, all or nothing: every text is built (and every
  table checked) before the first temporary file is written, and the files are renamed into
  place only when all temporaries are on disk.
* :func:`blank_undefined`: the one way a CSV holds an undefined value, an *empty cell*, and
  only where a 0/1 flag column of the same row says the value is undefined.
* :func:`atomic_directory`: a folder built in a hidden ``.<name>.*.partial`` sibling and
  moved into place; a sibling left by a killed run (kill -9) is removed by the next run.

An output folder that cannot be written is an :class:`OutputFolderError` naming the path the
caller gave, never a hidden temporary name.
"""

from __future__ import annotations

import contextlib
import fcntl
import glob
import math
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from .path_checks import OutputFolderError, check_name_lengths


class NonFiniteOutputError(ValueError):
    """Raised instead of writing NaN or inf into a results file."""


def _check_finite(frame: pd.DataFrame, path: Path) -> None:
    numeric = frame.select_dtypes(include=[np.number])
    bad = ~np.isfinite(numeric.to_numpy(dtype=float))
    names = {str(numeric.columns[c]) for c in np.nonzero(bad)[1]}
    rows = list(np.nonzero(bad)[0])
    for name in frame.columns:  # text columns: a missing value or a stray non-finite float
        if name in numeric.columns:
            continue
        column = frame[name]
        stray = column.isna() | column.map(lambda v: isinstance(v, float) and not math.isfinite(v))
        if stray.any():
            names.add(str(name))
            rows.append(int(np.argmax(stray.to_numpy())))
    if names:
        raise NonFiniteOutputError(
            f"refusing to write {path}: non-finite or missing value(s) in column(s) "
            f"{', '.join(sorted(names))} (first at row {int(min(rows))})"
        )


def blank_undefined(frame: pd.DataFrame, blanks: Mapping[str, Iterable[str]]) -> pd.DataFrame:
    """``frame`` with NaN turned into empty cells where a 0/1 flag column says "undefined".

    ``blanks`` maps a flag column to the columns it governs: in rows where the flag is 0 a
    NaN in those columns becomes ``""`` (an empty CSV cell). A NaN anywhere else stays and is
    refused by the writers, so an empty cell always has its flag next to it.
    """
    out = frame.copy()
    for flag, columns in blanks.items():
        if flag not in out.columns:
            continue
        undefined = out[flag].to_numpy() == 0
        for name in columns:
            if name not in out.columns:
                continue
            gap = out[name].isna().to_numpy() & undefined
            if gap.any():
                out[name] = out[name].astype(object).where(~gap, "")
    return out


def _umask_mask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _umask_mode() -> int:
    """The mode a plain ``open(path, "w")`` would give (mkstemp alone gives 0600)."""
    return 0o666 & ~_umask_mask()


def check_output_target(path: str | os.PathLike) -> None:
    """Refuse, before any work, an output path below a file (its nearest existing ancestor
    must be a folder) or with a name too long (:func:`check_name_lengths`). Permissions are
    found out by the write itself, which names ``path``."""
    path = Path(path)
    check_name_lengths(path)
    for folder in (path.parent, *path.parent.parents):
        if folder.exists():
            if not folder.is_dir():
                raise OutputFolderError(f"cannot write {path}: {folder} is a file, not a folder")
            return


def _make_parent(path: Path) -> None:
    check_output_target(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputFolderError(f"cannot create the output folder {path.parent}: "
                                f"{exc.strerror or exc}") from None
    if not path.parent.is_dir():
        raise OutputFolderError(f"cannot write {path}: {path.parent} is not a folder")


def _temporary_copy(path: Path, data: bytes) -> str:
    """Write ``data`` to a new hidden temporary sibling of ``path``; return its name."""
    _make_parent(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputFolderError(f"cannot write {path}: {exc.strerror or exc} (in the folder "
                                f"{path.parent})") from None
    try:
        os.fchmod(fd, _umask_mode())
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OutputFolderError(f"cannot write {path}: {exc.strerror or exc}") from None
        raise
    return tmp


def write_files_atomic(contents: Mapping[str | os.PathLike, bytes | str],
                       remove: Iterable[str | os.PathLike] = ()) -> list[Path]:
    """Write every file of ``contents`` (path -> text or bytes), all or nothing.

    All temporaries are written first; only then are they renamed into place (and the
    ``remove`` paths, stale outputs of an earlier run, deleted). Any failure before the
    renames leaves every target untouched and no temporary behind.
    """
    for target in map(Path, contents):
        if target.is_dir():
            raise OutputFolderError(f"cannot write {target}: it is a folder")
    done: list[tuple[str, Path]] = []
    try:
        for target, data in contents.items():
            raw = data.encode() if isinstance(data, str) else bytes(data)
            done.append((_temporary_copy(Path(target), raw), Path(target)))
        for tmp, target in done:
            os.replace(tmp, target)
    except BaseException:
        for tmp, _ in done:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise
    for stale in remove:
        Path(stale).unlink(missing_ok=True)
    return [target for _, target in done]


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` via a temporary file in the same folder and ``os.replace``."""
    return write_files_atomic({path: text})[0]


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same folder and ``os.replace``."""
    return write_files_atomic({path: data})[0]


def csv_text(frame: pd.DataFrame, path: str | os.PathLike, **to_csv: object) -> str:
    """CSV text of ``frame``; :class:`NonFiniteOutputError` naming ``path`` on NaN/inf."""
    _check_finite(frame, Path(path))
    to_csv.setdefault("index", False)
    return frame.to_csv(**to_csv)


def write_csv_atomic(frame: pd.DataFrame, path: str | os.PathLike, **to_csv: object) -> Path:
    """Write ``frame`` as CSV atomically; raise :class:`NonFiniteOutputError` on NaN/inf."""
    return write_text_atomic(path, csv_text(frame, path, **to_csv))


class OutputBusyError(OSError):
    """Another run is writing the same output now."""


@contextlib.contextmanager
def output_lock(path: str | os.PathLike) -> Iterator[None]:
    """Hold ``path`` (an output file or folder) for this run alone, from its checks to its last
    write: a second run writing the same output at the same time is refused at its start
    (OutputBusyError naming it), instead of both finishing and the later one replacing the
    earlier one's result. The lock is an exclusive ``flock`` on the hidden sibling
    ``.<name>.writing``, removed when the run ends; one left by a killed run is free again
    (the kernel drops a dead process's locks) and removed by the next run."""
    path = Path(path)
    _make_parent(path)
    lock = path.with_name(f".{path.name}.writing")
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise OutputFolderError(f"cannot write {path}: {exc.strerror or exc} (in the folder "
                                    f"{path.parent})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise OutputBusyError(f"{path}: another run is writing it now (it holds {lock}); "
                                  "wait for it to end or choose another output") from None
        try:
            if os.fstat(fd).st_ino == os.stat(lock).st_ino:
                break  # the lock file is still the one in the folder
        except FileNotFoundError:
            pass  # removed by a run that just ended: take the new one
        os.close(fd)
    try:
        yield
    finally:
        lock.unlink(missing_ok=True)
        os.close(fd)


def _lock_of(folder: Path) -> Path:
    return folder.with_name(folder.name + ".lock")


def remove_stale_partials(path: str | os.PathLike) -> list[Path]:
    """Remove the ``.<name>.*.partial`` siblings of ``path`` that no live run holds.

    A run holds an exclusive ``flock`` on ``<partial>.lock`` (created before the folder) for
    as long as it builds the folder, so a lock that can be taken belongs to a dead run (kill
    -9, power cut) and its folder is garbage; a folder without a lock file predates the locks.
    Returns the folders removed.
    """
    path = Path(path)
    removed = []
    pattern = f".{glob.escape(path.name)}.{'?' * 8}.partial"  # tempfile's 8 random characters
    for folder in sorted(path.parent.glob(pattern)):
        lock = _lock_of(folder)
        try:
            fd = os.open(lock, os.O_RDWR)
        except FileNotFoundError:
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(folder)
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)  # a run in progress
            continue
        try:
            shutil.rmtree(folder, ignore_errors=True)
            lock.unlink(missing_ok=True)
            removed.append(folder)
        finally:
            os.close(fd)
    for lock in path.parent.glob(pattern + ".lock"):  # a run killed before its mkdir
        if lock.with_suffix("").exists():
            continue
        fd = os.open(lock, os.O_RDWR)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            lock.unlink(missing_ok=True)
        except BlockingIOError:
            pass
        finally:
            os.close(fd)
    return removed


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary sibling folder; on success it replaces ``path`` as a whole.

    On any exception the temporary folder is removed and ``path`` is left untouched,
    so nothing finished-looking is ever left behind by a failed job. A hidden
    ``.<name>.*.partial`` sibling left by a killed earlier run is removed first.
    """
    path = Path(path)
    _make_parent(path)
    remove_stale_partials(path)
    try:
        fd, lock_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial.lock",
                                         dir=path.parent)
    except OSError as exc:
        raise OutputFolderError(f"cannot create {path}: {exc.strerror or exc} (in the folder "
                                f"{path.parent})") from None
    lock = Path(lock_name)
    tmp = lock.with_suffix("")  # .<name>.XXXX.partial
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        tmp.mkdir(mode=0o777)  # as a plain mkdir would make it (umask applies)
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
    finally:
        lock.unlink(missing_ok=True)
        os.close(fd)
