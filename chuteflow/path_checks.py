"""Output paths checked before any work, without heavy imports (the command lines call this
before they load their solvers): a name the file system cannot hold is refused, named."""

from __future__ import annotations

import os
from pathlib import Path


class OutputFolderError(OSError):
    """An output file or folder cannot be created (names the caller's path)."""


#: what an atomic write adds to an output's name for its temporary sibling (``.NAME.XXXXXXXX.tmp``)
TEMPORARY_NAME_EXTRA = 14


def check_name_lengths(path: str | os.PathLike) -> None:
    """Refuse a path the file system cannot hold: a component longer than the limit of its
    file system (255 bytes on most), the last one less the temporary sibling's extra, or the
    whole path longer than PATH_MAX."""
    path = Path(path)
    existing = next((p for p in (path, *path.parents) if _exists(p)), Path("."))
    try:
        name_max = os.pathconf(existing, "PC_NAME_MAX")
        path_max = os.pathconf(existing, "PC_PATH_MAX")
    except (OSError, ValueError):
        name_max, path_max = 255, 4096
    if len(os.fsencode(os.path.abspath(path))) >= path_max:
        raise OutputFolderError(f"cannot write {_short(path)}: the path is longer than the "
                                f"{path_max} bytes the file system allows")
    parts = path.parts
    for k, part in enumerate(parts):
        limit = name_max - (TEMPORARY_NAME_EXTRA if k == len(parts) - 1 else 0)
        if len(os.fsencode(part)) > limit:
            raise OutputFolderError(
                f"cannot write {_short(path)}: its name '{_short(part, 24)}' is "
                f"{len(os.fsencode(part))} bytes long; the file system allows {name_max}"
                + (f", and {limit} for an output (written through a temporary sibling)"
                   if limit != name_max else ""))


def _short(text: object, keep: int = 60) -> str:
    text = str(text)
    return text if len(text) <= keep else f"{text[:keep]}..."


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except OSError:  # e.g. a name too long to look up
        return False
