"""Command line of the reproduce package (called by workflow/rules/paper_*.smk).

    python -m reproduce figure NAME --out results/paper/figNN_name.png INPUTS...
    python -m reproduce table --fit FIT.yaml... --steady STEADY.csv... --scene SCENE.yaml
        --out comparison.csv [--steady-bulk-out steady_bulk.csv] [--summary-out summary.csv]
    python -m reproduce table-html comparison.csv --out comparison.html
    python -m reproduce front-page --summary summary.csv --comparison comparison.csv
        --out front_page.html
    python -m reproduce movie MOVIE_RUN_DIR --out movie.mp4 [--fps 10]
    python -m reproduce fit-design --e-n 0.5 --angles 24 26 28 30 34 36
        [--measured STEADY_CSV ...] [--sigma mu=0.004 ...] [--fit fit.yaml] --out plan.csv

Every error is one line ``error: <message>`` on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

import numpy as np

from analysis.case_files import read_steady_files
from analysis.fit_design import forecast
from analysis.fit_files import read_fit
from analysis.fits import KIND_COLUMNS
from chuteflow.atomic_io import csv_text, write_csv_atomic, write_files_atomic, write_text_atomic
from chuteflow.cli import command_parser, parse_e_n, run_command
from chuteflow.figure_io import save_figure
from chuteflow.figures import add_figure_commands, draw_figure
from chuteflow.readers import read_csv_checked

from .against_paper import COLUMNS, comparison_table, table_html
from .fit_forecast import (
    DEFAULT_SCENE,
    NO_SIGMA,
    choose_sigmas,
    forecast_table,
    inertial_errors_at,
    paper_laws,
    paper_steady_states,
    parse_sigmas,
    sigmas_at,
)
from .front_page import front_page_html
from .movie import FPS, write_movie
from .steady_bulk import steady_bulk_table
from .summary_table import COLUMNS as SUMMARY_COLUMNS
from .summary_table import summary_table

#: the modules that register the package's figures (imported only for `figure`)
FIGURE_MODULES = (*(f"reproduce.plots_{name}" for name in (
    "laws", "snapshots", "linear", "parez", "compare", "oscillations", "spectra")),
    "reproduce.steady_bulk")


def _say(message: str) -> None:
    print(f"[reproduce] {message}", file=sys.stderr)


def drawn_figure(args: argparse.Namespace):
    """The figure ``args`` names as it is saved: drawn, its legends and insets off the data."""
    from .clear_of_data import clear_overlays  # lazy: matplotlib, only when a figure is drawn

    return clear_overlays(draw_figure(args))


def _figure(args: argparse.Namespace) -> int:
    _say(f"{args.figure}: wrote {save_figure(drawn_figure(args), args.out)}")
    return 0


def _table(args: argparse.Namespace) -> int:


    fits = [read_fit(path, need_e_n=True) for path in args.fit]
    steady = read_steady_files(args.steady)
    if not Path(args.scene).is_file():
        raise ValueError(f"--scene {args.scene}: no such file")
    table = comparison_table(fits, steady)
    files = {args.out: csv_text(table, args.out, index=False)}
    if args.steady_bulk_out:
        bulk = steady_bulk_table(steady, args.scene)
        files[args.steady_bulk_out] = csv_text(bulk, args.steady_bulk_out, index=False)
    if args.summary_out:
        summary = summary_table(steady)
        files[args.summary_out] = csv_text(summary, args.summary_out, index=False)
    for path in write_files_atomic(files):
        _say(f"wrote {path}")
    return 0


def _movie(args: argparse.Namespace) -> int:
    frames = write_movie(args.case, args.out, fps=args.fps)
    _say(f"movie: wrote {args.out} ({frames} frames, {frames / args.fps:g} s at {args.fps} fps)")
    return 0


def _table_html(args: argparse.Namespace) -> int:


    frame = read_csv_checked(args.table, COLUMNS)
    frame = frame.astype(object).where(frame.notna(), "")
    _say(f"wrote {write_text_atomic(args.out, table_html(frame, str(args.table)))}")
    return 0


def _front_page(args: argparse.Namespace) -> int:
    summary = read_csv_checked(args.summary, SUMMARY_COLUMNS)
    comparison = read_csv_checked(args.comparison, COLUMNS)
    comparison = comparison.astype(object).where(comparison.notna(), "")
    page = front_page_html(summary, comparison, str(args.summary), str(args.comparison))
    _say(f"wrote {write_text_atomic(args.out, page)}")
    return 0


def _fit_design(args: argparse.Namespace) -> int:


    e_n = parse_e_n(args.e_n)
    given = parse_sigmas(args.sigma)
    if not args.angles or any(not 0 < a < 90 for a in args.angles):
        raise ValueError(f"--angles must be inclinations in (0, 90) deg, got {args.angles}")
    if twice := sorted({a for a in args.angles if args.angles.count(a) > 1}):
        raise ValueError(f"--angles: {', '.join(f'{a:g}' for a in twice)} given twice (each "
                         "planned angle is one point of the fit)")
    fit = read_fit(args.fit, e_n, where="--e-n").data if args.fit else None
    measured, source = None, "given (--sigma)"
    if args.measured:
        measured, source = choose_sigmas(args.measured, e_n, args.unsteady_fallback)
        if source != "steady cases":
            _say(f"fit-design: no steady case of e_n {e_n:g} to take sigmas from: {source}")
    states, missing = paper_steady_states(args.angles, e_n, args.scene)
    for theta, why in missing.items():
        _say(f"fit-design: left out {theta:g} deg: {why}")
    angles = list(states)
    if not angles:
        raise ValueError(f"the paper's model has a steady state at none of {args.angles} deg")
    params, absent = paper_laws(e_n)
    if not params:
        raise ValueError(f"the paper has no parameter table for e_n {e_n:g}")
    inertial = np.asarray(list(states.values()))
    no_sigma = source == NO_SIGMA and not set(KIND_COLUMNS) <= set(given)
    sigma = {} if no_sigma else sigmas_at(angles, measured, given)
    inertial_sigma, inertial_cov = inertial_errors_at(angles, measured, given)
    rows = forecast(params, angles, inertial, None if no_sigma else sigma,
                    inertial_sigma=inertial_sigma, inertial_cov=inertial_cov)
    write_csv_atomic(forecast_table(rows, e_n, fit, source, angles), args.out)
    print("angle  " + "  ".join(f"{a:6g}" for a in angles))
    print("I      " + "  ".join(f"{i:6.3f}" for i in inertial))
    for kind, values in sigma.items():
        print(f"s_{kind:<5}" + "  ".join(f"{v:6.4f}" for v in values))
    if inertial_sigma is not None and not no_sigma:
        print("s_I    " + "  ".join(f"{v:6.4f}" for v in inertial_sigma)
              + f"   (effective sigmas; covariance with I: {', '.join(inertial_cov) or 'none'})")
    print(f"{'law':<26}{'parameter':<12}{'paper':>9}{'1-sigma':>10}{'rel':>7}  determined")
    for r in rows:
        print(f"{r.law:<26}{r.parameter:<12}{r.value:>9.3g}{r.sigma:>10.3g}{r.relative:>7.2f}"
              f"  {'yes' if r.determined else 'NO'}")
    for name in absent:
        _say(f"fit-design: the paper has no {name} table for e_n {e_n:g}: left out")
    _say(f"fit-design: wrote {args.out}")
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
    table.add_argument("--summary-out", type=Path, help="summary.csv: per case the headline "
                       "numbers (v_avg, h, slip, bulk rheology, frequencies) and verdicts")
    table.set_defaults(func=_table)
    movie = sub.add_parser("movie", help="mp4 of a DEM movie run (dem.movie): every snapshot, "
                           "disks coloured by v_x")
    movie.add_argument("case", type=Path, help="the movie run's folder (one dump window)")
    movie.add_argument("--out", type=Path, required=True, help="movie.mp4")
    movie.add_argument("--fps", type=int, default=FPS, help="frames per second")
    movie.set_defaults(func=_movie)
    page = sub.add_parser("table-html", help="comparison.csv as an HTML page (the report)")
    page.add_argument("table", type=Path)
    page.add_argument("--out", type=Path, required=True)
    page.set_defaults(func=_table_html)
    front = sub.add_parser("front-page", help="the run's answers on one HTML page (the "
                           "report's first view): cases and verdicts, laws against the paper")
    front.add_argument("--summary", type=Path, required=True, help="summary.csv")
    front.add_argument("--comparison", type=Path, required=True, help="comparison.csv")
    front.add_argument("--out", type=Path, required=True, help="front_page.html")
    front.set_defaults(func=_front_page)
    design = sub.add_parser("fit-design", help="which steady angles determine each law: the "
                            "linearised 1-sigma of every parameter, before any DEM runs")
    design.add_argument("--e-n", required=True, dest="e_n")
    design.add_argument("--angles", type=float, nargs="+", required=True,
                        help="planned steady angles in degrees")
    design.add_argument("--measured", type=Path, nargs="*", default=[],
                        help="steady.csv files: each point's sigma is the standard error of "
                        "the nearest measured steady angle")
    design.add_argument("--sigma", nargs="*", default=[], metavar="KIND=VALUE",
                        help="a 1-sigma per point for a kind (mu, phi, n1; I: each point's "
                        "I, for effective sigmas), overriding --measured")
    design.add_argument("--unsteady-fallback", action="store_true", dest="unsteady_fallback",
                        help="with --measured and no steady case: take the sigmas of all "
                        "cases (said in the table's sigma_source)")
    design.add_argument("--scene", type=Path, default=DEFAULT_SCENE,
                        help="the paper's full model: the steady I at each angle")
    design.add_argument("--fit", type=Path, help="fit.yaml: its values and 1-sigmas beside "
                        "the forecast")
    design.add_argument("--out", type=Path, required=True, help="forecast CSV")
    design.set_defaults(func=_fit_design)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; bad input is ``error: <message>`` on stderr and exit code 2."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(argv[:1] == ["figure"]).parse_args(argv)
    return run_command(args, args.func, getattr(args, "out", None))


if __name__ == "__main__":
    sys.exit(main())
