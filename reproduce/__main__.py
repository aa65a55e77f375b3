"""Command line of the reproduce package (called by workflow/rules/paper_*.smk).

    python -m reproduce figure NAME --out results/paper/figNN_name.png INPUTS...

Every error is one line ``error: <message>`` on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from chuteflow.cli import command_parser, run_command
from chuteflow.figures import add_figure_commands, draw_figure

#: the modules that register the package's figures (imported only for `figure`)
FIGURE_MODULES = ("reproduce.figures_dem", "reproduce.figures_compare")


def _say(message: str) -> None:
    print(f"[reproduce] {message}", file=sys.stderr)


def _figure(args: argparse.Namespace) -> int:
    from chuteflow.figure_io import save_figure

    _say(f"wrote {save_figure(draw_figure(args), args.out)}")
    return 0


def build_parser(figures: bool = True) -> argparse.ArgumentParser:
    """The CLI; ``figures``: offer the registered figures (imports matplotlib)."""
    parser, sub = command_parser("python -m reproduce", __doc__)
    figure = sub.add_parser("figure", help="PNG figures of the paper, named by their number")
    kinds = figure.add_subparsers(dest="figure", required=True)
    if figures:
        for module in FIGURE_MODULES:
            importlib.import_module(module)
    add_figure_commands(kinds, "reproduce")
    figure.set_defaults(func=_figure)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; bad input is ``error: <message>`` on stderr and exit code 2."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(argv[:1] == ["figure"]).parse_args(argv)
    return run_command(args, args.func, getattr(args, "out", None))


if __name__ == "__main__":
    sys.exit(main())
