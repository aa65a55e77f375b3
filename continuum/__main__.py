"""CLI for thin Snakemake rules.

    python -m continuum run SCENE.yaml --out DIR [--set key=value ...]
    python -m continuum steady SCENE.yaml [--set key=value ...]
    python -m continuum predict-steady SCENE.yaml [--set ...] [--bed BED_DIR] --factor F
        --t-min T --cap T --fractions 0.25,0.5,1 --out PLAN.json [--args-out ARGS]
    python -m continuum figure [continuum] RUN_DIR_OR_FILE... --out fig.png

Every error (bad scene or parameter file, bad --set, unwritable output, unreadable run folder,
a solver failure) is one line on stderr and exit status 2; nothing is half written.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
from pathlib import Path

from chuteflow.figures import (
    add_figure_commands,
    draw_figure,
    read_figure_inputs,
    with_default_figure,
)
from chuteflow.path_checks import OutputFolderError, check_name_lengths

from .scene import SceneError, load_scene

#: errors that are the user's to fix, each printed as one line with exit status 2; a class
#: whose module was never imported cannot have been raised (so a bad scene fails fast, before
#: the solver, pandas or matplotlib are loaded)
USER_ERRORS = (("continuum.stepping", "SolverError"), ("continuum.run_files", "RunFileError"))


class OutputError(RuntimeError):
    """The output the user named cannot be written."""


def is_user_error(err: BaseException) -> bool:
    """Bad input (SceneError), unwritable output (OutputError) or one of ``USER_ERRORS``."""
    classes = tuple(getattr(sys.modules[module], name) for module, name in USER_ERRORS
                    if module in sys.modules and hasattr(sys.modules[module], name))
    return isinstance(err, (SceneError, OutputError, *classes))


def _parser() -> argparse.ArgumentParser:
    """The CLI; the figure sub-commands are the figures registered by then (see main)."""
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
    predict = sub.add_parser("predict-steady", help="time to steady state (v_avg within "
                             "--tol of the exact steady value) and the DEM run plan (JSON)")
    predict.add_argument("scene")
    predict.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    predict.add_argument("--bed", help="settled DEM bed folder: bed.h_min = its run.json "
                         "settled.h_max")
    predict.add_argument("--tol", type=float, default=0.02)
    predict.add_argument("--factor", type=float, required=True, help="t_final / t_steady")
    predict.add_argument("--t-min", type=float, required=True)
    predict.add_argument("--cap", type=float, required=True)
    predict.add_argument("--fractions", required=True, help="report times as fractions of "
                         "t_final, comma separated")
    predict.add_argument("--n-snap", type=int, default=60)
    predict.add_argument("--snap-dt", type=float, default=0.1)
    predict.add_argument("--series-dt", type=float, default=0.1)
    predict.add_argument("--out", required=True, help="plan JSON")
    predict.add_argument("--args-out", help="also the chute runner's flags "
                         "(--t-final T --report-times T1,T2,...) as one line")
    fig = sub.add_parser("figure", help="PNG figures: continuum (the default, its name may "
                         "be left out) v_avg(t), I_bulk(t), h(t) and final profiles")
    add_figure_commands(fig.add_subparsers(dest="figure", required=True), "continuum")
    return parser


def check_writable(out: str, folder: bool) -> None:
    """Before any work: ``out`` (a folder, or a file) can be created where the user named it."""
    path = Path(out)
    kind = "folder" if folder else "file"
    try:
        check_name_lengths(path)
    except OutputFolderError as err:
        raise OutputError(f"--out: {err}") from None
    if path.exists() and path.is_dir() != folder:
        raise OutputError(f"--out {out}: exists and is not a {kind}")
    parent = path.parent
    ancestor = parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if ancestor.exists() and not ancestor.is_dir():
        raise OutputError(f"--out {out}: '{ancestor}' is a file, not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as err:
        raise OutputError(f"--out {out}: cannot write the output {kind} there "
                          f"({err.strerror}: {err.filename or parent})") from None
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"--out {out}: cannot write into '{parent}' (permission denied)")


def _hold(*outs: str) -> contextlib.ExitStack:
    """The outputs held for this run alone (chuteflow.atomic_io.output_lock): a second run
    writing one of them at the same time is refused."""
    from chuteflow.atomic_io import (  # lazy: pandas, after the checks
        OutputBusyError,
        output_lock,
    )

    stack = contextlib.ExitStack()
    try:
        for out in outs:
            stack.enter_context(output_lock(out))
    except OutputBusyError as err:
        stack.close()
        raise OutputError(str(err)) from None
    return stack


def _run(args) -> None:
    scene = load_scene(args.scene, args.set)
    check_writable(args.out, folder=True)
    from chuteflow.atomic_io import (  # lazy: pandas, after the scene is known good
        NonFiniteOutputError,
        atomic_directory,
    )

    from .outputs import write_outputs  # lazy: the compiled solver, only for `run`
    from .stepping import Integrator  # lazy: the compiled solver, only for `run`

    with _hold(args.out):
        result = Integrator(scene).run()
        try:
            with atomic_directory(args.out) as tmp:
                summary = write_outputs(result, tmp)
        except NonFiniteOutputError as err:
            raise OutputError(f"{args.out}: nothing written: {err}") from None
        except OSError as err:
            raise OutputError(f"--out {args.out}: cannot write the output folder "
                              f"({err.strerror})") from None
    print(f"{scene.name}: {summary['verdict']}; t_end = {result.t_end:g}, "
          f"steps = {result.steps}, wall = {result.wall_time:.3g} s -> {args.out}",
          file=sys.stderr)
    if result.limit is not None:
        print(f"{scene.name}: stopped at the model's limit at t = {result.limit.t:.6g}: "
              f"{result.limit.detail}", file=sys.stderr)


def _figure(args) -> None:
    from chuteflow.figure_io import save_figure  # lazy: pandas, only for `figure`

    check_writable(args.out, folder=False)
    tables = read_figure_inputs(args)
    with _hold(args.out):
        try:
            save_figure(draw_figure(args, tables), args.out)
        except ValueError as err:  # not a .png name
            raise OutputError(str(err)) from None
        except OSError as err:
            raise OutputError(f"--out {args.out}: cannot write the figure "
                              f"({err.strerror or err})") from None


def _steady(args) -> None:
    scene = load_scene(args.scene, args.set)
    from .references import exact_steady, steady_dict  # lazy: scipy, only for `steady`

    state, reason = exact_steady(scene)
    print(json.dumps({"scene": scene.name, "angle": scene.angle, "e_n": scene.e_n,
                      "steady_state": steady_dict(state), "reason": reason}, indent=2))


def _bed_height(bed: str) -> float:
    """settled.h_max of a settled DEM bed's run.json (the layer height at rest)."""
    from chuteflow.dem_files import read_bed  # lazy: pandas, only with --bed

    try:
        return read_bed(bed).settled_height
    except ValueError as err:
        raise SceneError(f"--bed {bed}: {err}") from None


def _predict_steady(args) -> None:
    from .time_to_steady import plan_run  # lazy: the compiled solver, only for `predict-steady`

    settings = list(args.set) + ([f"bed.h_min={_bed_height(args.bed)}"] if args.bed else [])
    scene = load_scene(args.scene, settings)
    try:
        fractions = [float(f) for f in args.fractions.split(",")]
        plan_run(1.0, args.factor, args.t_min, args.cap, fractions, args.n_snap, args.snap_dt,
                 args.series_dt)  # the settings, checked before the run
    except ValueError as err:
        raise SceneError(f"--fractions/--factor/--t-min/--cap: {err}") from None
    for out in filter(None, (args.out, args.args_out)):
        check_writable(out, folder=False)
    with _hold(*filter(None, (args.out, args.args_out))):
        _write_plan(args, scene, fractions)


def _write_plan(args, scene, fractions: list[float]) -> None:
    from chuteflow.atomic_io import write_files_atomic  # lazy: pandas, after the checks

    from .time_to_steady import (  # lazy: the compiled solver, only for `predict-steady`
        PlanError,
        plan_run,
        predict_time_to_steady,
    )

    try:
        prediction = predict_time_to_steady(scene, args.tol)
        plan = plan_run(prediction.t_steady, args.factor, args.t_min, args.cap, fractions,
                        args.n_snap, args.snap_dt, args.series_dt)
    except PlanError as err:
        raise SceneError(str(err)) from None
    times = ",".join(f"{t:g}" for t in plan.report_times)
    record = {"scene": scene.name, "angle": scene.angle, "e_n": scene.e_n, "h_min": scene.h_min,
              "tol": args.tol, "t_steady_predicted": prediction.t_steady,
              "v_avg_steady": prediction.v_steady, "prediction": prediction.reason,
              "continuum_t_end": prediction.t_end, "factor": args.factor, "t_min": args.t_min,
              "cap": args.cap, "fractions": fractions, "t_final": plan.t_final,
              "report_times": list(plan.report_times), "plan": plan.reason}
    files = {args.out: json.dumps(record, indent=2) + "\n"}
    if args.args_out:
        files[args.args_out] = f"--t-final {plan.t_final:g} --report-times {times}\n"
    write_files_atomic(files)
    print(f"{scene.name} {scene.angle:g} deg e_n {scene.e_n:g} h_min {scene.h_min:.4g}: "
          f"{prediction.reason}; t_steady = {prediction.t_steady}; t_final = "
          f"{plan.t_final:g} ({plan.reason}); report times {times}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["figure"]:  # only then: the figures load pandas
        from . import plots  # noqa: F401  lazy: matplotlib; importing registers the figure
    args = _parser().parse_args(with_default_figure(argv, "continuum", "continuum"))
    command = {"run": _run, "steady": _steady, "predict-steady": _predict_steady,
               "figure": _figure}[args.command]
    try:
        command(args)
    except Exception as err:
        if not is_user_error(err):
            raise
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
