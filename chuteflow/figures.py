"""The figure registry: a figure is one plotting function registered where it is defined.

``@figure("case", Tables("analysis_dir", read_case))`` records the figure's name, the
input files it takes on the command line and how each is read into tables; the package's
CLI then offers ``python -m <package> figure NAME --out X.png INPUTS...`` for every figure
registered under its package, reads the inputs, calls the function with the tables (and the
figure's own options) and saves the Figure it returns through :mod:`chuteflow.figure_io`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(frozen=True)
class Tables:
    """One input of a figure: a file (or, with ``many``, files) named on the command line
    (positional, or after ``flag``), read by ``read`` (given a Path, or the list of Paths)
    into the keyword argument ``dest`` of the plotting function; ``spread``: ``read``
    returns a mapping of several keyword arguments."""

    dest: str
    read: Callable[[Any], Any]
    many: bool = False
    flag: str | None = None
    optional: bool = False
    spread: bool = False
    help: str = ""


@dataclass(frozen=True)
class FigureEntry:
    """A registered figure: its name, package (whose CLI offers it), inputs, options and
    the plotting function (tables and options in, Figure out)."""

    name: str
    package: str
    draw: Callable[..., Figure]
    inputs: tuple[Tables, ...]
    options: Callable[[argparse.ArgumentParser], None] | None
    help: str
    workflow: dict | None = None


#: every registered figure by name (names are unique over all packages)
FIGURES: dict[str, FigureEntry] = {}


def figure(name: str, *inputs: Tables, help: str = "",
           options: Callable[[argparse.ArgumentParser], None] | None = None,
           package: str | None = None, workflow: dict | None = None,
           ) -> Callable[[Callable[..., Figure]], Callable[..., Figure]]:
    """Decorator registering a plotting function as figure ``name`` of its package (the top
    package of its module, unless ``package`` is given); ``options`` adds the figure's own
    command-line options (their values are passed as keyword arguments). ``workflow``: what
    the workflow feeds a paper figure (a literal mapping, read by workflow/lib/paper_figures.py
    from the source, without importing it)."""

    def register(draw: Callable[..., Figure]) -> Callable[..., Figure]:
        if name in FIGURES:
            raise ValueError(f"figure '{name}' is registered twice "
                             f"({FIGURES[name].draw.__module__} and {draw.__module__})")
        FIGURES[name] = FigureEntry(
            name=name, package=package or draw.__module__.split(".")[0], draw=draw,
            inputs=inputs, options=options, help=help or (draw.__doc__ or "").split("\n")[0],
            workflow=workflow)
        return draw

    return register


def package_figures(package: str) -> list[FigureEntry]:
    """The figures a package's CLI offers, in the order they were registered."""
    return [entry for entry in FIGURES.values() if entry.package == package]


def add_figure_commands(kinds: argparse._SubParsersAction, package: str) -> None:
    """One sub-command per figure of ``package``: its inputs, its options and ``--out``."""
    for entry in package_figures(package):
        parser = kinds.add_parser(entry.name, help=entry.help)
        for table in entry.inputs:
            names = [table.flag] if table.flag else []
            extra = {"nargs": "+"} if table.many else {}
            if table.flag:
                extra["required"] = not table.optional
                extra["dest"] = table.dest
            parser.add_argument(*(names or [table.dest]), type=Path, help=table.help, **extra)
        before = {action.dest for action in parser._actions}
        if entry.options is not None:
            entry.options(parser)
        option_dests = tuple(a.dest for a in parser._actions if a.dest not in before)
        parser.add_argument("--out", type=Path, required=True, help="PNG file")
        parser.set_defaults(figure_entry=entry, figure_options=option_dests)


def read_figure_inputs(args: argparse.Namespace) -> dict[str, Any]:
    """The tables of the figure ``args`` names, every input file read and checked."""
    entry: FigureEntry = args.figure_entry
    tables: dict[str, Any] = {}
    for table in entry.inputs:
        value = getattr(args, table.dest)
        if value is None:
            tables[table.dest] = None
        elif table.spread:
            tables.update(table.read(value))
        else:
            tables[table.dest] = table.read(value)
    return tables


def draw_figure(args: argparse.Namespace, tables: dict[str, Any] | None = None) -> Figure:
    """Draw the figure ``args`` names from its tables (read here unless given) and its
    options."""
    entry: FigureEntry = args.figure_entry
    kwargs = read_figure_inputs(args) if tables is None else dict(tables)
    kwargs.update({dest: getattr(args, dest) for dest in args.figure_options})
    return entry.draw(**kwargs)


def with_default_figure(argv: Sequence[str], package: str, default: str) -> list[str]:
    """``figure INPUTS...`` as ``figure <default> INPUTS...`` unless the first word names a
    figure of ``package`` (registered by then): a package whose command line named no figure
    before the registry keeps it (``python -m continuum figure RUN...``)."""
    argv = [str(word) for word in argv]
    names = {entry.name for entry in package_figures(package)} | {"-h", "--help"}
    if argv[:1] == ["figure"] and (len(argv) == 1 or argv[1] not in names):
        argv.insert(1, default)
    return argv
