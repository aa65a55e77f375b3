"""Read a YAML file that must hold a mapping; every failure is one sentence naming the file."""

from __future__ import annotations

from pathlib import Path

import yaml

from chuteflow.yaml_text import strict_load, yaml_problem


def read_mapping(path: str | Path, what: str, error: type[Exception]) -> dict:
    """The top-level mapping of the YAML file ``path`` (empty file: {}).

    ``what`` says what the file is ("scene file", "parameters") and ``error`` is the exception
    raised, with the reason, for a file that is missing, unreadable, not text, not YAML or not a
    mapping.
    """
    path = Path(path)
    if not path.is_file():
        state = "is a folder, not a file" if path.is_dir() else "not found"
        raise error(f"{what} '{path}' {state}")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise error(f"{what} '{path}' is not UTF-8 text (byte {err.start}): not a YAML file"
                    ) from None
    except OSError as err:
        raise error(f"{what} '{path}' cannot be read: {err.strerror}") from None
    if "\x00" in text:
        raise error(f"{what} '{path}' holds NUL bytes: a binary file, not YAML")
    try:
        data = strict_load(text)
    except yaml.YAMLError as err:
        raise error(f"{what} '{path}' is not valid YAML{yaml_problem(err)}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise error(f"{what} '{path}': the top level must be a mapping (key: value), "
                    f"got a {type(data).__name__}")
    return data
