"""Run a command so that it dies with the process that started it, even on SIGKILL (Linux).

``python guard.py PARENT_PID CMD ...``: :func:`lammps_inputs.lmp.run_lammps` starts LAMMPS
through this guard as the leader of a new process group.  The guard asks the kernel for SIGTERM
when its parent dies (``prctl(PR_SET_PDEATHSIG)``), runs ``CMD`` in its own group and, on
SIGTERM, SIGINT or SIGHUP, ends the whole group: SIGTERM, up to 5 s for ``CMD`` to exit, then
SIGKILL.  A parent-death signal set on ``lmp`` itself would not be enough: the pip wheel's
``lmp`` is a Python launcher that forks the real binary, and a fork does not inherit it;
``mpirun`` moves its ranks to groups of their own but ends them on SIGTERM.

Otherwise the guard is transparent: ``CMD`` inherits its stdout and stderr, and the guard
exits as ``CMD`` did (same exit code, or killed by the same signal).  Standard library only,
so it starts in milliseconds.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys

PR_SET_PDEATHSIG = 1
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
GRACE_S = 5.0


def die_with_parent(parent_pid: int) -> None:
    """SIGTERM to this process when ``parent_pid`` (its parent) dies; at once if it did."""
    prctl = getattr(ctypes.CDLL(None, use_errno=True), "prctl", None)
    if prctl is not None and prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() != parent_pid:  # the parent died before the request took effect
        os.kill(os.getpid(), signal.SIGTERM)


def end_group(child: subprocess.Popen | None) -> None:
    """SIGTERM to the guard's process group, up to GRACE_S for ``child`` to exit, then SIGKILL
    to whatever is left of the group, this guard included."""
    for sig in STOP_SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    os.killpg(0, signal.SIGTERM)
    if child is not None:
        try:
            child.wait(timeout=GRACE_S)
        except subprocess.TimeoutExpired:
            pass
    os.killpg(0, signal.SIGKILL)


def exit_as(returncode: int) -> None:
    """Exit with ``returncode`` as :class:`subprocess.Popen` reports it (-N: killed by N)."""
    if returncode < 0:
        signal.signal(-returncode, signal.SIG_DFL)
        os.kill(os.getpid(), -returncode)
    sys.exit(returncode)


class _Stop(Exception):
    pass


def _raise_stop(_signum: int, _frame: object) -> None:
    raise _Stop


def main(argv: list[str]) -> None:
    parent_pid, cmd = int(argv[0]), argv[1:]
    for sig in STOP_SIGNALS:
        signal.signal(sig, _raise_stop)
    child = None
    try:
        die_with_parent(parent_pid)
        child = subprocess.Popen(cmd)
        returncode = child.wait()
    except _Stop:
        end_group(child)
        raise SystemExit(128 + signal.SIGKILL) from None  # end_group's SIGKILL came first
    exit_as(returncode)


if __name__ == "__main__":
    main(sys.argv[1:])
