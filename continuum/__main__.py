"""CLI for thin Snakemake rules.

    python -m continuum run SCENE.yaml --out DIR [--set key=value ...]
    python -m continuum steady SCENE.yaml [--set key=value ...]
    python -m continuum figure RUN_DIR_OR_FILE... --out fig.png
"""

from __future__ import annotations

import argparse
import json
import sys

from .references import exact_steady, steady_dict
from .scene import SceneError, load_scene
from .stepping import Integrator, SolverError


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m continuum", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="integrate a scene from rest; write CSVs + summary.json")
    run.add_argument("scene")
    run.add_argument("--out", required=True, help="output folder")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="override a scene key (dotted), e.g. --set angle=36")
    steady = sub.add_parser("steady", help="print the exact steady state of a scene (JSON)")
    steady.add_argument("scene")
    steady.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    fig = sub.add_parser("figure", help="v_avg(t), I_bulk(t), h(t) and final profiles")
    fig.add_argument("runs", nargs="+", help="run folders (or files inside them)")
    fig.add_argument("--out", required=True)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "run":
            from analysis.atomic_io import atomic_directory

            from .outputs import write_outputs

            scene = load_scene(args.scene, args.set)
            result = Integrator(scene).run()
            with atomic_directory(args.out) as tmp:
                summary = write_outputs(result, tmp)
            print(f"{scene.name}: {summary['verdict']}; t_end = {result.t_end:g}, "
                  f"steps = {result.steps}, wall = {result.wall_time:.3g} s -> {args.out}",
                  file=sys.stderr)
        elif args.command == "steady":
            scene = load_scene(args.scene, args.set)
            state, reason = exact_steady(scene)
            print(json.dumps({"scene": scene.name, "angle": scene.angle, "e_n": scene.e_n,
                              "steady_state": steady_dict(state), "reason": reason}, indent=2))
        elif args.command == "figure":
            from .plots import figure_runs

            figure_runs(args.runs, args.out)
    except (SceneError, SolverError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
