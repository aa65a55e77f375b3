"""Command line: ``python -m lammps_inputs {settle,chute,collide,gamma-n} ...`` (see --help).

Exit codes: 0 done; 2 bad input (a message naming it, nothing started or written); 1 a LAMMPS
run or the file system failed (a message; the run's log kept as ``<out>.failed.log``);
128 + N cancelled by signal N (SIGTERM, SIGINT, SIGHUP: LAMMPS stopped, no partial folder;
``--stop-with PID``: as SIGTERM when process PID ends).
"""

from __future__ import annotations

import argparse
import json
import os
import select
import signal
import sys
import threading
import time

from chuteflow.dem_files import DemFolderError

from . import contact
from .engines import DEFAULT_ENGINE, ENGINES
from .lmp import LammpsRunError
from .params import SIZES, DeckInputError
from .runner import chute, collide, gamma_n, settle


def _var(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"--var takes name=value, got {text!r}")
    return name, value


def _times(text: str) -> list[float]:
    try:
        return [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--report-times takes numbers like 50,100,200, "
                                         f"got {text!r}") from None


def _overrides(pairs: list[tuple[str, str]]) -> dict[str, str]:
    names = [name for name, _ in pairs]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise DeckInputError(f"--var {', '.join(twice)} given more than once")
    return dict(pairs)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m lammps_inputs", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--out", required=True, help="output folder (written atomically)")
        p.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun -np N lmp)")
        p.add_argument("--var", type=_var, action="append", default=[], metavar="NAME=VALUE",
                       help="set any deck knob (see the deck's header)")
        p.add_argument("--quiet", action="store_true", help="no progress on stderr")
        p.add_argument("--stop-with", type=int, metavar="PID",
                       help="stop as on SIGTERM when process PID ends (the workflow passes "
                       "the Snakemake that started the run: killed, it leaves no run behind)")
        engine(p)

    def engine(p: argparse.ArgumentParser) -> None:
        p.add_argument("--engine", choices=sorted(ENGINES), default=DEFAULT_ENGINE,
                       help="DEM engine: lammps (default) or liggghts (the decks in liggghts/)")

    p = sub.add_parser("settle", help="build and settle a bed (settle.in)")
    p.add_argument("--e-n", type=float, required=True, help="normal restitution, (0, 1]")
    p.add_argument("--size", choices=sorted(SIZES), default="small",
                   help="; ".join(f"{k}: L={v['L']}, n_flow={v['n_flow']}"
                                  for k, v in SIZES.items()))
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--from-bed", help="--engine liggghts: settle this LAMMPS bed of the same "
                   "e_n, size and seed again (default: settle it with LAMMPS first)")
    common(p)

    p = sub.add_parser("chute", help="tilt a settled bed and let it flow (chute.in)")
    p.add_argument("--bed", required=True, help="a settle output folder")
    p.add_argument("--theta", type=float, required=True, help="inclination, degrees, (0, 90)")
    p.add_argument("--t-final", type=float, required=True, help="end time, sqrt(d/g)")
    p.add_argument("--report-times", type=_times, required=True,
                   help="comma-separated ends of the dump windows, e.g. 50,100,200")
    p.add_argument("--stress", action="store_true", help="add contact stress to the dumps")
    p.add_argument("--chunks", action="store_true", help="write LAMMPS's bin profiles")
    common(p)

    p = sub.add_parser("collide", help="measure the restitution of head-on collisions")
    p.add_argument("--e-n", type=float, required=True)
    p.add_argument("--partner", choices=["mobile", "frozen"], default="mobile")
    p.add_argument("--dt", type=float, default=1e-4)
    p.add_argument("--k-n", type=float, default=contact.K_N_PAPER)
    engine(p)

    p = sub.add_parser("gamma-n", help="print gamma_n for e_n (for running a deck by hand)")
    p.add_argument("--e-n", type=float, required=True)
    p.add_argument("--dt", type=float, default=1e-4)
    p.add_argument("--k-n", type=float, default=contact.K_N_PAPER)
    return parser


STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)


def _exit_on_signal(signum: int, _frame: object) -> None:
    # a cancelled job (Snakemake, SLURM, Ctrl-C) ends LAMMPS and removes its unfinished folder;
    # a second signal must not interrupt that clean-up
    for sig in STOP_SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    raise SystemExit(128 + signum)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists (someone else's, which we may not signal, included)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def stop_with(pid: int) -> None:
    """SIGTERM to this run when process ``pid`` ends (at once if it has): a Snakemake killed
    with SIGKILL leaves its shell jobs running, so the runner watches it itself."""
    def watch() -> None:
        try:
            handle = os.pidfd_open(pid)
        except ProcessLookupError:
            handle = None  # gone already
        except OSError:  # no pidfd here: look every second
            handle = None
            while _alive(pid):
                time.sleep(1.0)
        if handle is not None:
            select.select([handle], [], [])  # readable once the process has ended
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name=f"stop-with-{pid}", daemon=True).start()


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    for sig in STOP_SIGNALS:
        if signal.getsignal(sig) is not signal.SIG_IGN:  # nohup, background jobs: keep ignoring
            signal.signal(sig, _exit_on_signal)
    if getattr(args, "stop_with", None) is not None:
        stop_with(args.stop_with)
    try:
        if args.command == "settle":
            info = settle(args.out, args.e_n, args.size, args.seed, ranks=args.np,
                          overrides=_overrides(args.var), progress=not args.quiet,
                          engine=args.engine, from_bed=args.from_bed)
            print(json.dumps({"settled": info["settled"], "run": info["run"]}))
        elif args.command == "chute":
            info = chute(args.out, args.bed, args.theta, args.t_final, args.report_times,
                         stress=args.stress, chunks=args.chunks, ranks=args.np,
                         overrides=_overrides(args.var), progress=not args.quiet,
                         engine=args.engine)
            print(json.dumps({"run": info["run"]}))
        elif args.command == "collide":
            e = collide(args.e_n, args.partner, dt=args.dt, k_n=args.k_n, engine=args.engine)
            print(json.dumps({"e_n": args.e_n, "partner": args.partner, "mean": e.mean(),
                              "min": e.min(), "max": e.max()}))
        else:
            print(repr(gamma_n(args.e_n, args.dt, args.k_n)))
    except (DeckInputError, DemFolderError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except (LammpsRunError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
