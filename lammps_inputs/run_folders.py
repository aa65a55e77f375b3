"""The output folder of a DEM run (both engines): checked before the run (it must be new,
empty or an earlier output of the same kind), written atomically, and the LAMMPS log of a
failed run kept beside it as ``<out>.failed.log``."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from chuteflow.atomic_io import (
    OutputBusyError,
    atomic_directory,
    output_lock,
    write_text_atomic,
)
from chuteflow.dem_files import DemFolderError, read_run_info
from chuteflow.path_checks import OutputFolderError, check_name_lengths

from .lmp import LammpsRunError
from .params import DeckInputError, check_path


def write_json(path: Path, info: Mapping[str, object]) -> None:
    write_text_atomic(path, json.dumps(info, indent=2, sort_keys=True) + "\n")


def failed_log_path(out: Path) -> Path:
    """Where a failed run of ``out`` keeps its LAMMPS log."""
    return out.with_name(f"{out.name}.failed.log")


def keep_failed_log(tmp: Path, out: Path) -> Path | None:
    """Copy the failed run's log beside ``out`` (atomically); drop an older failure's log."""
    log, kept = tmp / "log.lammps", failed_log_path(out)
    if not log.is_file():
        kept.unlink(missing_ok=True)
        return None
    copy = kept.with_name(f".{kept.name}.tmp")
    shutil.copyfile(log, copy)
    os.replace(copy, kept)
    return kept


def check_out(out: str | Path, kind: str) -> Path:
    """The output folder of a ``kind`` run as an absolute path, refused unless it can be
    written and replacing it loses nothing: it must be new, an empty folder, or an earlier
    ``kind`` output (its run.json says so)."""
    given = out
    try:
        check_name_lengths(out)
    except OutputFolderError as err:
        raise DeckInputError(f"out = {err}") from None
    out = Path(os.path.abspath(check_path(Path(out), "out")))
    real, here = out.resolve(), Path.cwd().resolve()
    if out == out.parent or real == here or real in here.parents:
        raise DeckInputError(f"out = {given}: would replace the current folder or one above it")
    if out.exists():
        if not out.is_dir():
            raise DeckInputError(f"out = {given} exists and is not a folder")
        if any(out.iterdir()) and output_kind(out) != kind:
            raise DeckInputError(
                f"out = {given} exists and is not a {kind} output folder (no run.json of kind "
                f"{kind!r}): refusing to replace it; remove it or choose another --out")
    ancestor = out.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise DeckInputError(f"out = {given}: {ancestor} is a file, not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise DeckInputError(f"cannot write the output folder {given}: no permission to write "
                             f"in {ancestor}")
    return out


def output_kind(folder: Path) -> object:
    try:
        return read_run_info(folder).get("kind")
    except DemFolderError:
        return None


def run_into(out: Path, run: Callable[[Path], dict]) -> dict:
    """Call ``run(tmp)`` inside an atomic directory for ``out`` (from :func:`check_out`), ``out``
    held for this run alone (a second run writing it now is refused); keep the log if it
    fails, remove an earlier failure's log if it succeeds."""
    with contextlib.ExitStack() as stack:
        try:
            stack.enter_context(output_lock(out))
            tmp = stack.enter_context(atomic_directory(out))
        except OutputBusyError as err:
            raise DeckInputError(str(err)) from None
        except OSError as err:
            raise DeckInputError(f"cannot write the output folder {out}: "
                                 f"{err.strerror or err}") from None
        try:
            info = run(tmp)
        except LammpsRunError as err:
            kept = keep_failed_log(tmp, out)
            note = f"\n(full log kept in {kept})" if kept else ""
            raise LammpsRunError(f"{err}{note}") from None
    failed_log_path(out).unlink(missing_ok=True)
    return info


def settled_line(lines: Sequence[str]) -> dict[str, float]:
    for line in reversed(lines):
        if line.startswith("SETTLED "):
            words = line.split()[1:]
            try:
                return {words[i]: float(words[i + 1]) for i in range(0, len(words) - 1, 2)}
            except ValueError:
                raise LammpsRunError(f"settle: unreadable line {line!r}") from None
    return {}
