"""What parsing the workflow costs once and then keeps: the code closures and hashes of the
rules (workflow/lib/provenance.py) and the continuum scenes' check, stored in the working
directory's ``.snakemake/`` under the content hash of everything they were made from.

Every Snakemake invocation parses the Snakefile, and with it follows the imports of our
packages (a few hundred modules) and loads every continuum scene: seconds on each no-op run.
A stored value is used only when the files it was made from have the same bytes (their
SHA-256, read anew each time: a few milliseconds), so an edit always recomputes it; an
unreadable or foreign store is ignored and rewritten.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

#: Bump when what is stored changes meaning: older stores are then ignored.
FORMAT = 1


def content_key(*parts: object, folders: Iterable[Path] = (), files: Iterable[Path] = ()) -> str:
    """SHA-256 of ``parts`` (as JSON) and of every file's path and bytes under ``folders``
    (``__pycache__`` left out) and in ``files`` (a missing file counts as missing)."""
    digest = hashlib.sha256(json.dumps([FORMAT, *parts], sort_keys=True, default=str).encode())
    paths = [p for folder in folders for p in sorted(Path(folder).rglob("*"))
             if p.is_file() and "__pycache__" not in p.parts]
    for path in [*paths, *(Path(f) for f in files)]:
        digest.update(f"{path}\0".encode())
        digest.update(path.read_bytes() if path.is_file() else b"\0missing\0")
    return digest.hexdigest()


class ParseMemo:
    """Values stored by name, each with the key it was made under."""

    def __init__(self, path: Path):
        self.path = Path(path)
        try:
            stored = json.loads(self.path.read_text())
        except (OSError, ValueError):
            stored = {}
        valid = isinstance(stored, dict) and stored.get("format") == FORMAT
        self.entries: dict = stored.get("entries", {}) if valid else {}
        if not isinstance(self.entries, dict):
            self.entries = {}

    def get(self, name: str, key: str, make: Callable[[], object]) -> object:
        """The value stored under ``name`` if it was made under ``key``, else ``make()``,
        stored (a value that is not JSON is returned but not stored)."""
        entry = self.entries.get(name)
        if isinstance(entry, dict) and entry.get("key") == key and "value" in entry:
            return entry["value"]
        value = make()
        try:
            json.dumps(value)
        except TypeError:
            return value
        self.entries[name] = {"key": key, "value": value}
        self._write()
        return value

    def _write(self) -> None:
        """Atomically (a temporary file renamed over the store); a store that cannot be
        written (read-only folder, full disk) only costs the next run its time."""
        tmp = None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=f".{self.path.name}.")
            with os.fdopen(fd, "w") as handle:
                json.dump({"format": FORMAT, "entries": self.entries}, handle)
            os.replace(tmp, self.path)
        except OSError:
            if tmp:
                Path(tmp).unlink(missing_ok=True)
