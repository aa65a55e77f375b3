"""Command line of the compare package (called by the rules of workflow/rules/compare.smk).

    python -m compare scene --template config/scenes/mk_n1.yaml --dem-case DEM_CASE_DIR
           --analysis ANALYSIS_DIR --fit FIT.yaml --out scene.yaml
           [--fallback error|paper] [--h-min mass|settled] [--slip dem|series|none]
           [--dense-times 100]
    python -m compare band SCENE.yaml --fit FIT.yaml|none [--steady STEADY.csv] [--samples 64]
           [--seed 0] --out band.csv          (writes band.csv and band.json beside it)
    python -m compare figure [compare] --dem ANALYSIS_DIR... --continuum RUN_DIR...
           [--band BAND.csv...] --out fig.png
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from chuteflow.cli import command_parser, run_command
from chuteflow.figure_io import save_figure
from chuteflow.figures import add_figure_commands, draw_figure, with_default_figure

from .scene import SLIP_SOURCES


def _say(message: str) -> None:
    print(f"[compare] {message}", file=sys.stderr)


def _scene(args: argparse.Namespace) -> int:
    from .scene import compose_scene, write_scene  # lazy: the continuum, only for scene

    result = compose_scene(args.template, args.dem_case, args.analysis, args.fit,
                           fallback=args.fallback, h_min=args.h_min, slip=args.slip,
                           n_dense=args.dense_times)
    _say(f"wrote {write_scene(result, args.out)}")
    return 0


def _band(args: argparse.Namespace) -> int:
    from .bands import make_band, say_stderr, write_band  # lazy: the continuum, only for band

    table, summary = make_band(args.scene, args.fit, args.steady, args.samples, args.seed,
                               say_stderr)
    written = write_band(table, summary, args.out)
    _say(f"band: {summary['label']}; rejected draws {sum(summary['rejected'].values())}, "
         f"failed runs {sum(summary['failed'].values())}; wrote "
         f"{', '.join(map(str, written))}")
    return 0


def _figure(args: argparse.Namespace) -> int:
    _say(f"wrote {save_figure(draw_figure(args), args.out)}")
    return 0


def build_parser(figures: bool = True) -> argparse.ArgumentParser:
    """The CLI; ``figures``: offer the registered figures (imports matplotlib)."""
    parser, sub = command_parser("python -m compare", __doc__)
    scene = sub.add_parser("scene", help="continuum scene for one DEM case (the bridge)")
    scene.add_argument("--template", type=Path, required=True, help="config/scenes/*.yaml")
    scene.add_argument("--dem-case", type=Path, required=True, dest="dem_case",
                       help="chute folder of `lammps_inputs chute` (run.json)")
    scene.add_argument("--analysis", type=Path, required=True,
                       help="its `analysis case` folder (steady.csv, layer.csv)")
    scene.add_argument("--fit", type=Path, required=True,
                       help="fit_en<e>.yaml, or 'paper' for the paper's table")
    scene.add_argument("--out", type=Path, required=True, help="scene YAML to write")
    scene.add_argument("--fallback", choices=("error", "paper"), default="error",
                       help="a law the scene needs is missing from the fit: error (default) "
                       "or use the paper's table for the whole scene, with a warning")
    scene.add_argument("--h-min", choices=("mass", "settled"), default="mass", dest="h_min",
                       help="bed.h_min: DEM mass / phi_max (default) or the settled bed's "
                       "h_max")
    scene.add_argument("--slip", choices=SLIP_SOURCES, default="dem",
                       help="base slip: the DEM's exponential fit (default), its dense series "
                       "(timeseries.csv v_slip, 1-unit bins) or none")
    scene.add_argument("--dense-times", type=int, default=100, dest="dense_times",
                       help="evenly spaced report times added to the DEM's")
    scene.set_defaults(func=_scene)
    band = sub.add_parser("band", help="uncertainty band of a comparison scene: quantiles of "
                          "v_avg, I, phi, h, v_slip over sampled fit parameters and slip")
    band.add_argument("scene", type=Path, help="scene.yaml of `compare scene`")
    band.add_argument("--fit", required=True, help="fit_en<e>.yaml with its covariance: "
                      "section (sampled around the scene's parameters), or 'none'")
    band.add_argument("--steady", type=Path, help="the DEM case's steady.csv (slip errors "
                      "and scatter; needed when the scene has exponential slip)")
    band.add_argument("--samples", type=int, default=64, help="number of runs (default 64)")
    band.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    band.add_argument("--out", type=Path, required=True,
                      help="band.csv (band.json is written beside it)")
    band.set_defaults(func=_band)
    figure = sub.add_parser("figure", help="PNG figures: compare (the default, its name "
                            "may be left out) DEM against continuum v_avg, I, phi, h vs t")
    kinds = figure.add_subparsers(dest="figure", required=True)
    if figures:
        from . import plots as figure_module  # noqa: F401  lazy: matplotlib, registers
    add_figure_commands(kinds, "compare")
    figure.set_defaults(func=_figure)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; bad input is ``error: <message>`` on stderr and exit code 2."""
    argv = list(sys.argv[1:] if argv is None else argv)
    figures = argv[:1] == ["figure"]
    if figures:
        from . import plots  # noqa: F401  lazy: matplotlib; importing registers the figure
    args = build_parser(figures).parse_args(with_default_figure(argv, "compare", "compare"))
    return run_command(args, args.func, args.out)


if __name__ == "__main__":
    sys.exit(main())
