"""The error convention of the analysis and compare command lines: bad input is one line
``error: <message>`` on stderr and exit status 2, checked before any work."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

from .atomic_io import check_output_target, output_lock

#: the errors bad input raises (ours derive from ValueError or OSError); anything else is
#: a bug and keeps its traceback
EXPECTED_ERRORS = (ValueError, OSError, yaml.YAMLError)


def command_parser(prog: str, description: str | None
                   ) -> tuple[argparse.ArgumentParser, argparse._SubParsersAction]:
    """A CLI with one sub-command per task: the parser and its sub-command set."""
    parser = argparse.ArgumentParser(prog=prog, description=description,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    return parser, parser.add_subparsers(dest="command", required=True)


def error_message(exc: BaseException) -> str:
    """One line for the user; an OSError names its file (``[Errno 13] ...: 'x'``)."""
    if isinstance(exc, OSError) and exc.strerror and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror}"
    return str(exc) or type(exc).__name__


def run_command(args: argparse.Namespace, command: Callable[[argparse.Namespace], int],
                target: str | Path | None, lock: str | Path | None = None) -> int:
    """``command(args)`` once ``target`` (the output it will write) is known writable, holding
    ``lock`` (default: ``target``; an output folder when ``target`` is a file inside it) for
    this run alone (:func:`chuteflow.atomic_io.output_lock`)."""
    try:
        if target is None:
            return command(args)
        check_output_target(target)
        with output_lock(lock or target):
            return command(args)
    except EXPECTED_ERRORS as exc:
        print(f"error: {error_message(exc)}", file=sys.stderr)
        return 2


def parse_e_n(text: str) -> float:
    """--e-n as a restitution coefficient in (0, 1]."""
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--e-n must be a number in (0, 1], got {text!r}") from None
    if not 0.0 < value <= 1.0:
        raise ValueError(f"--e-n must be in (0, 1], got {text}")
    return value
