"""Command line of the reproduce package (called by workflow/rules/paper_*.smk).

    python -m reproduce figure NAME --out results/paper/figNN_name.png INPUTS...
    python -m reproduce table --fit FIT.yaml... --steady STEADY.csv... --scene SCENE.yaml
        --out comparison.csv [--steady-bulk-out steady_bulk.csv]
    python -m reproduce table-html comparison.csv --out comparison.html

Every error is one line ``error: <message>`` on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

from chuteflow.cli import command_parser, run_command
from chuteflow.figures import add_figure_commands, draw_figure

#: the modules that register the package's figures (imported only for `figure`)
FIGURE_MODULES = ("reproduce.figures_dem", "reproduce.figures_compare",
                  "reproduce.steady_bulk")


def _say(message: str) -> None:
    print(f"[reproduce] {message}", file=sys.stderr)


def _figure(args: argparse.Namespace) -> int:
    from chuteflow.figure_io import save_figure

    _say(f"wrote {save_figure(draw_figure(args), args.out)}")
    return 0


def _table(args: argparse.Namespace) -> int:
    from analysis.readers import read_steady_files
    from chuteflow.atomic_io import csv_text, write_files_atomic

    from .comparison import comparison_table, read_fit_file
    from .steady_bulk import steady_bulk_table

    fits = [read_fit_file(path) for path in args.fit]
    steady = read_steady_files(args.steady)
    if not Path(args.scene).is_file():
        raise ValueError(f"--scene {args.scene}: no such file")
    table = comparison_table(fits, steady)
    files = {args.out: csv_text(table, args.out, index=False)}
    if args.steady_bulk_out:
        bulk = steady_bulk_table(steady, args.scene)
        files[args.steady_bulk_out] = csv_text(bulk, args.steady_bulk_out, index=False)
    for path in write_files_atomic(files):
        _say(f"wrote {path}")
    return 0


def _table_html(args: argparse.Namespace) -> int:
    from analysis.readers import read_csv_checked
    from chuteflow.atomic_io import write_text_atomic

    from .comparison import COLUMNS, table_html

    frame = read_csv_checked(args.table, COLUMNS)
    frame = frame.astype(object).where(frame.notna(), "")
    _say(f"wrote {write_text_atomic(args.out, table_html(frame, str(args.table)))}")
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
    table = sub.add_parser("table", help="comparison.csv: our fits and measured numbers "
                           "against the paper's (and steady_bulk.csv)")
    table.add_argument("--fit", nargs="+", default=[], type=Path, help="fit.yaml per e_n")
    table.add_argument("--steady", nargs="+", required=True, type=Path,
                       help="steady.csv of every case")
    table.add_argument("--scene", type=Path, default=Path("config/scenes/mk_n1.yaml"),
                       help="the paper's full model (steady state at each angle)")
    table.add_argument("--out", type=Path, required=True, help="comparison.csv")
    table.add_argument("--steady-bulk-out", type=Path, help="steady_bulk.csv")
    table.set_defaults(func=_table)
    page = sub.add_parser("table-html", help="comparison.csv as an HTML page (the report)")
    page.add_argument("table", type=Path)
    page.add_argument("--out", type=Path, required=True)
    page.set_defaults(func=_table_html)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; bad input is ``error: <message>`` on stderr and exit code 2."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(argv[:1] == ["figure"]).parse_args(argv)
    return run_command(args, args.func, getattr(args, "out", None))


if __name__ == "__main__":
    sys.exit(main())
