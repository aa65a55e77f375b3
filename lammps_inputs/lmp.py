"""Run the LAMMPS binary as a subprocess: find it, stream its thermo output as progress with an
ETA, and turn every failure into :class:`LammpsRunError` quoting the log's tail.

``import lammps`` in-process needs the MPICH loader path that the pip wheel's ``lmp`` launcher
sets up, so LAMMPS always runs as ``lmp`` (or ``mpirun -np N lmp``) in a child process, started
through :mod:`lammps_inputs.guard` so that it ends with this process even when this process is
killed with SIGKILL.
"""

from __future__ import annotations

import collections
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

DECK_DIR = Path(__file__).resolve().parent
#: Runs LAMMPS in its process group and ends the group when the runner dies (guard.py).
GUARD = DECK_DIR / "guard.py"

#: A thermo line of our decks starts with the step and the time (``thermo_style custom step time``).
_THERMO = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s")
_LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_VERSION = re.compile(r"^(?:LAMMPS|LIGGGHTS) \((.+)\)")


class LammpsRunError(RuntimeError):
    """A LAMMPS run failed (exit code, ERROR in the log, lost atoms, or a missing output)."""


class LammpsNotFoundError(LammpsRunError):
    """No ``lmp`` executable (or no ``mpirun`` for a parallel run) was found."""


def find_executable(name: str) -> str:
    """``name`` next to the running Python (the venv's bin/) first, then on PATH."""
    beside = Path(sys.executable).parent / name
    if beside.is_file() and os.access(beside, os.X_OK):
        return str(beside)
    found = shutil.which(name)
    if found is None:
        raise LammpsNotFoundError(
            f"'{name}' not found next to {sys.executable} or on PATH; "
            "install LAMMPS with pip install 'lammps[mpi]'"
        )
    return found


@dataclass
class RunStats:
    """What a finished LAMMPS run reports about itself."""

    wall_s: float
    cpu_s: float = 0.0
    loop_s: float = 0.0
    steps: int = 0
    atom_steps: float = 0.0
    procs: int = 1
    lammps_version: str = ""
    last_step: int = 0
    last_time: float = 0.0

    @property
    def atom_steps_per_s(self) -> float:
        """Atom-steps per second of the time-stepping loops (LAMMPS's 'Loop time')."""
        return self.atom_steps / self.loop_s if self.loop_s > 0 else 0.0

    @property
    def atom_steps_per_cpu_s(self) -> float:
        """Atom-steps per CPU second of the whole run (all ranks; robust to a shared machine)."""
        return self.atom_steps / self.cpu_s if self.cpu_s > 0 else 0.0

    def as_dict(self) -> dict[str, float | int | str]:
        return {
            "wall_s": round(self.wall_s, 3),
            "cpu_s": round(self.cpu_s, 3),
            "atom_steps_per_cpu_s": round(self.atom_steps_per_cpu_s, 1),
            "loop_s": round(self.loop_s, 3),
            "steps": self.steps,
            "atom_steps_per_s": round(self.atom_steps_per_s, 1),
            "procs": self.procs,
            "lammps_version": self.lammps_version,
        }


@dataclass
class _Progress:
    """Prints 'label: t = ... / t_end (..%), ETA ...' to stderr at most every ``every_s``."""

    label: str
    t_end: float | None
    every_s: float = 5.0
    stream: object = field(default_factory=lambda: sys.stderr)
    _start: float = field(default_factory=time.monotonic)
    _last: float = -1e9
    _t0: float | None = None

    def update(self, t: float, extra: str = "") -> None:
        now = time.monotonic()
        if self._t0 is None:
            self._t0, self._start = t, now
        if now - self._last < self.every_s:
            return
        self._last = now
        elapsed = now - self._start
        msg = f"[{self.label}] t = {t:g}"
        if self.t_end:
            frac = min(max((t - self._t0) / max(self.t_end - self._t0, 1e-12), 0.0), 1.0)
            msg += f" / {self.t_end:g} ({100 * frac:.0f} %)"
            if frac > 0:
                msg += f", elapsed {_fmt(elapsed)}, ETA {_fmt(elapsed * (1 - frac) / frac)}"
        else:
            msg += f", elapsed {_fmt(elapsed)}"
        print(msg + (f", {extra}" if extra else ""), file=self.stream, flush=True)


def _fmt(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600:d}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def _tail(path: Path, lines: Sequence[str], n: int = 25) -> str:
    if path.is_file():
        text = path.read_text(errors="replace").splitlines()
    else:
        text = list(lines)
    return "\n".join(text[-n:])


def _end_group(proc: subprocess.Popen) -> None:
    """Stop the run's whole process group (SIGTERM, then SIGKILL after 5 s)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=5)
            break
        except subprocess.TimeoutExpired:
            continue


def command_line(deck: str | os.PathLike, variables: Mapping[str, object], log_name: str,
                   *, ranks: int = 1, launcher: Sequence[str] | None = None) -> list[str]:
    """The command line of one run: the binary (or ``launcher``), the deck, its log and every
    ``-var`` (a value that is empty or holds whitespace is refused: LAMMPS splits on it),
    under ``mpirun -np ranks`` when more than one rank."""
    prefix = list(launcher) if launcher else [find_executable("lmp"), "-nocite", "-nonbuf"]
    cmd = [*prefix, "-in", str(Path(deck).resolve()), "-log", log_name]
    for name, value in variables.items():
        values = value if isinstance(value, (list, tuple)) else [value]
        words = [str(v) for v in values]
        if any(not w or any(c.isspace() for c in w) for w in words):
            raise ValueError(f"LAMMPS variable {name}={value!r}: values must be non-empty and "
                             "contain no whitespace (LAMMPS splits on it)")
        cmd += ["-var", name, *words]
    if ranks > 1:
        cmd = [find_executable("mpirun"), "-np", str(ranks), *cmd]
    return cmd


def _read_screen_line(line: str, stats: RunStats, shown: _Progress | None) -> None:
    """Take a thermo line (time, progress), a loop summary (steps, atom-steps, wall time) or
    the version banner of the screen output into ``stats``."""
    if m := _THERMO.match(line):
        stats.last_step, stats.last_time = int(m.group(1)), float(m.group(2))
        if shown is not None:
            fields = line.split()  # our decks: step time ke ...
            shown.update(stats.last_time, f"ke {fields[2]}" if len(fields) > 2 else "")
    elif m := _LOOP.match(line):
        stats.loop_s += float(m.group(1))
        stats.procs = int(m.group(2))
        stats.steps += int(m.group(3))
        stats.atom_steps += float(m.group(3)) * float(m.group(4))
    elif not stats.lammps_version and (m := _VERSION.match(line)):
        stats.lammps_version = m.group(1)


def run_lammps(
    deck: str | os.PathLike,
    variables: Mapping[str, object],
    workdir: str | os.PathLike,
    *,
    ranks: int = 1,
    label: str = "lammps",
    t_end: float | None = None,
    progress: bool = True,
    progress_every_s: float = 5.0,
    launcher: Sequence[str] | None = None,
) -> tuple[RunStats, list[str]]:
    """Run ``deck`` with ``-var`` settings in ``workdir`` (log: ``workdir/log.lammps``), on
    ``ranks`` MPI ranks (``mpirun -np ranks lmp``) when more than one.  ``launcher`` replaces
    ``lmp -nocite -nonbuf`` (another engine's binary, see ``engines.py``).

    Returns the run statistics and the screen output lines.  Raises :class:`LammpsRunError`
    on a non-zero exit, on any line starting with ``ERROR`` (which includes LAMMPS's "Lost
    atoms"), quoting the tail of the log.
    """
    workdir = Path(workdir)
    log = workdir / "log.lammps"
    cmd = command_line(deck, variables, log.name, ranks=ranks, launcher=launcher)
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")

    stats = RunStats(wall_s=0.0, procs=ranks)
    shown = _Progress(label, t_end, every_s=progress_every_s)
    lines: collections.deque[str] = collections.deque(maxlen=400)
    errors: list[str] = []
    start = time.monotonic()
    # own process group, led by the guard: the launcher, the binary and mpirun (which ends its
    # ranks) stop together on abort, and on the runner's death (the guard's parent-death signal)
    guarded = [sys.executable, "-I", "-S", str(GUARD), str(os.getpid()), *cmd]
    proc = subprocess.Popen(guarded, cwd=workdir, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env, bufsize=1,
                            start_new_session=True)
    assert proc.stdout is not None
    try:
        for raw in proc.stdout:
            line = raw.rstrip("\n")
            lines.append(line)
            if line.startswith("ERROR"):
                errors.append(line)
            else:
                _read_screen_line(line, stats, shown if progress else None)
        _, status, usage = os.wait4(proc.pid, 0)  # wait() plus the CPU time of the run
        rc = proc.returncode = os.waitstatus_to_exitcode(status)
        stats.cpu_s = usage.ru_utime + usage.ru_stime
    except BaseException:
        _end_group(proc)
        raise
    stats.wall_s = time.monotonic() - start
    if rc != 0 or errors:
        reason = errors[0] if errors else f"exit code {rc}"
        raise LammpsRunError(
            f"LAMMPS run '{label}' failed: {reason}\n"
            f"command: {' '.join(cmd)}\n--- tail of {log.name} ---\n{_tail(log, lines)}"
        )
    if progress:
        print(f"[{label}] done: {stats.steps} steps in {_fmt(stats.wall_s)}, "
              f"{stats.atom_steps_per_s / 1e6:.1f} M atom-steps/s", file=sys.stderr, flush=True)
    return stats, list(lines)


def require_outputs(paths: Sequence[Path], label: str, log: Path) -> None:
    """Raise :class:`LammpsRunError` naming every expected output that LAMMPS did not write."""
    missing = [str(p) for p in paths if not p.is_file() or p.stat().st_size == 0]
    if missing:
        raise LammpsRunError(
            f"LAMMPS run '{label}' finished but did not write: {', '.join(missing)}\n"
            f"--- tail of {log.name} ---\n{_tail(log, [])}"
        )
