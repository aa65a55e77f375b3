"""Faults of the DEM runner through its real CLI and real LAMMPS on the tiny bed:
a killed or interrupted runner ends LAMMPS and leaves nothing half-done, a failure's log goes
when the case later succeeds, and every bad input is a one-line error, exit 2, nothing written.

The long runs are stopped after their first progress line; they write thermo output only every
1000 time units, so LAMMPS cannot die by chance of a broken stdout pipe instead of the guard.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from tiers import quick_first

LONG = ["--t-final", "2000", "--report-times", "2000", "--var", "thermo_every=1000"]
SHORT = ["--t-final", "6", "--report-times", "6"]


def _cli(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lammps_inputs", *args], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    out = tmp_path_factory.mktemp("dem_faults") / "bed"
    result = _cli("settle", "--e-n", "0.5", "--size", "tiny", "--seed", "3", "--quiet",
                  "--out", str(out))
    assert result.returncode == 0, result.stderr
    return out


def _chute(bed: Path, out: Path, *extra: str) -> list[str]:
    return ["chute", "--bed", str(bed), "--theta", "28", *extra, "--out", str(out)]


def _tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() if p.is_file() else b""
            for p in sorted(root.rglob("*"))}


def _partials(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if p.name.endswith(".partial")]


def _descendants(pid: int) -> list[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry.name))
    found, todo = [], [pid]
    while todo:
        kids = children.get(todo.pop(), [])
        found += kids
        todo += kids
    return found


def _is_lammps_binary(pid: int) -> bool:
    try:
        return Path(os.readlink(f"/proc/{pid}/exe")).name == "lmp"
    except OSError:
        return False


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has ended; only its exit status waits to be collected


def _stop_signals_default_but(ignored: tuple[int, ...]) -> Callable[[], None]:
    """For ``preexec_fn``: the runner's SIGINT, SIGTERM and SIGHUP start at their defaults,
    but ``ignored``, which start ignored.

    A child inherits an ignored signal, and the runner keeps ignoring what it was started
    ignoring (``nohup``; a ``&`` job of a shell without job control has SIGINT ignored).
    Without this the SIGINT test would depend on how pytest itself was started."""
    def preexec() -> None:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, signal.SIG_IGN if sig in ignored else signal.SIG_DFL)
    return preexec


def _start_long_run(bed: Path, out: Path, ranks: int = 1, ignored: tuple[int, ...] = ()
                    ) -> tuple[subprocess.Popen, list[int]]:
    """A chute run of the runner CLI, once LAMMPS is running: the runner and the pids below it
    (guard, launcher, mpirun, ranks), of which ``ranks`` are the LAMMPS binary itself. The
    runner starts with the stop signals ``ignored`` ignored, the others at their defaults."""
    proc = subprocess.Popen([sys.executable, "-m", "lammps_inputs",
                             *_chute(bed, out, *LONG, "--np", str(ranks))],
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=_stop_signals_default_but(ignored))
    line = proc.stderr.readline()
    assert f"[chute {out.name}] t = 0" in line, line + proc.stderr.read()
    pids = _descendants(proc.pid)
    assert sum(_is_lammps_binary(p) for p in pids) == ranks, pids
    return proc, pids


def _wait_until_gone(pids: list[int], timeout: float = 5.0) -> list[int]:
    deadline = time.monotonic() + timeout
    while (left := [p for p in pids if _alive(p)]) and time.monotonic() < deadline:
        time.sleep(0.05)
    return left


@pytest.mark.timeout(120)
@pytest.mark.parametrize("ranks", quick_first([1, 2]))
def test_kill_9_of_the_runner_ends_lammps_and_the_next_run_is_clean(bed, tmp_path, ranks):
    out = tmp_path / "theta28"
    proc, pids = _start_long_run(bed, out, ranks)
    proc.kill()
    proc.wait(timeout=10)
    proc.stderr.close()
    assert _wait_until_gone(pids) == []  # the LAMMPS binary (and every rank) ended too
    assert len(_partials(tmp_path)) == 1  # what the killed runner could not clean up
    result = _cli(*_chute(bed, out, *SHORT, "--quiet"))
    assert result.returncode == 0, result.stderr
    assert json.loads((out / "run.json").read_text())["t_final"] == 6
    hidden = [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert hidden == []  # the next run of the case removed the partial folder (and its lock)


@pytest.mark.timeout(120)
@pytest.mark.parametrize("sig", quick_first([pytest.param(signal.SIGINT, id="SIGINT"),
                                             pytest.param(signal.SIGTERM, id="SIGTERM")]))
def test_interrupt_ends_lammps_and_keeps_the_previous_result(bed, tmp_path, sig):
    out = tmp_path / "theta28"
    assert _cli(*_chute(bed, out, *SHORT, "--quiet")).returncode == 0
    before = _tree(tmp_path)
    proc, pids = _start_long_run(bed, out)
    proc.send_signal(sig)
    assert proc.wait(timeout=30) == 128 + sig
    stderr = proc.stderr.read()
    proc.stderr.close()
    assert "Traceback" not in stderr
    assert _wait_until_gone(pids) == []
    assert _tree(tmp_path) == before  # the previous result as it was, no partial, no log


@pytest.mark.timeout(120)
def test_stop_with_ends_the_run_when_that_process_ends(bed, tmp_path):
    """``--stop-with PID`` (the workflow passes its Snakemake): when PID ends, the run stops
    as on SIGTERM, LAMMPS included, leaving nothing; a PID already gone stops it at once."""
    out = tmp_path / "theta28"
    starter = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"],
                               stdin=subprocess.PIPE)
    proc = subprocess.Popen([sys.executable, "-m", "lammps_inputs",
                             *_chute(bed, out, *LONG, "--stop-with", str(starter.pid))],
                            stderr=subprocess.PIPE, text=True)
    line = proc.stderr.readline()
    assert f"[chute {out.name}] t = 0" in line, line + proc.stderr.read()
    pids = _descendants(proc.pid)
    starter.kill()
    starter.wait(timeout=10)
    assert proc.wait(timeout=30) == 128 + signal.SIGTERM
    proc.stderr.close()
    assert _wait_until_gone(pids) == []
    assert list(tmp_path.iterdir()) == []
    done = _cli(*_chute(bed, out, *SHORT, "--quiet", "--stop-with", str(starter.pid)))
    assert done.returncode == 128 + signal.SIGTERM and not out.exists()


@pytest.mark.timeout(120)
def test_a_runner_started_with_sigint_ignored_keeps_ignoring_it(bed, tmp_path):
    """The ``nohup`` / background-job convention: Ctrl-C at the terminal does not cancel a run
    started in the background; SIGTERM (Snakemake, SLURM) still ends it cleanly."""
    out = tmp_path / "theta28"
    before = _tree(tmp_path)
    proc, pids = _start_long_run(bed, out, ignored=(signal.SIGINT,))
    try:
        proc.send_signal(signal.SIGINT)
        with pytest.raises(subprocess.TimeoutExpired):
            proc.wait(timeout=3)
        assert any(_is_lammps_binary(p) and _alive(p) for p in pids)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 128 + signal.SIGTERM
    finally:
        if proc.poll() is None:  # a failed assertion above: do not leave the run behind
            proc.kill()
        proc.stderr.close()
    assert _wait_until_gone(pids) == []
    assert _tree(tmp_path) == before


def _corrupt_restart(bed: Path, tmp_path: Path) -> tuple[Path, list[str]]:
    broken = tmp_path / "broken_bed"
    shutil.copytree(bed, broken)
    (broken / "bed.restart").write_bytes(b"not a LAMMPS restart file\n" * 10)
    return broken, []


def _lost_density_profile(bed: Path, tmp_path: Path) -> tuple[Path, list[str]]:
    return bed, ["--var", "density_ymax=1"]  # LAMMPS runs; the runner's output check fails


@pytest.mark.timeout(120)
@pytest.mark.parametrize(("make_failure", "in_log"), quick_first([
    pytest.param(_corrupt_restart, "ERROR", id="lammps_error"),
    pytest.param(_lost_density_profile, "CHUTE DONE", id="output_check"),
]))
def test_failed_log_is_removed_when_the_case_later_succeeds(bed, tmp_path, make_failure, in_log):
    out = tmp_path / "theta28"
    failed_log = tmp_path / "theta28.failed.log"
    failing_bed, extra = make_failure(bed, tmp_path)
    result = _cli(*_chute(failing_bed, out, *SHORT, *extra, "--quiet"))
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert f"full log kept in {failed_log}" in result.stderr
    assert in_log in failed_log.read_text()
    assert not out.exists() and _partials(tmp_path) == []
    result = _cli(*_chute(bed, out, *SHORT, "--quiet"))
    assert result.returncode == 0, result.stderr
    assert (out / "run.json").is_file()
    assert not failed_log.exists()  # no stale failure next to a good result


def _bed_json(bed: Path, change) -> bytes:
    info = json.loads((bed / "run.json").read_text())
    change(info)
    return json.dumps(info).encode()


BAD_RUN_JSON = {
    "not_json": (lambda bed: b'{"kind": "settle", ', "run.json: not valid JSON"),
    "binary": (lambda bed: bytes(range(256)), "run.json: not a text file (binary?)"),
    "a_list": (lambda bed: b"[1, 2, 3]", "holds a JSON list, not a mapping"),
    "lacks_keys": (lambda bed: b'{"kind": "settle", "e_n": 0.5}',
                   "lacks contact, n_flow, L, n_base, d_base, rho_p"),
    "lacks_contact_key": (lambda bed: _bed_json(bed, lambda i: i["contact"].pop("k_t")),
                          "lacks contact.k_t"),
    "bad_value": (lambda bed: _bed_json(bed, lambda i: i.update(n_flow="many")),
                  "n_flow = 'many' is not a number"),
    "e_n_out_of_range": (lambda bed: _bed_json(bed, lambda i: i.update(e_n=1.5)),
                         "e_n = 1.5 is outside the allowed range (0, 1]"),
    "a_chute_folder": (lambda bed: _bed_json(bed, lambda i: i.update(kind="chute")),
                       "is not a settle output folder"),
}


@pytest.mark.timeout(60)
@pytest.mark.parametrize("case", quick_first(sorted(BAD_RUN_JSON)))
def test_bad_bed_run_json_is_refused(bed, tmp_path, case):
    content, message = BAD_RUN_JSON[case]
    bad_bed = tmp_path / "bed"
    shutil.copytree(bed, bad_bed)
    (bad_bed / "run.json").write_bytes(content(bed))
    before = _tree(tmp_path)
    result = _cli(*_chute(bad_bed, tmp_path / "theta28", *SHORT))
    assert result.returncode == 2
    assert message in result.stderr and str(bad_bed / "run.json") in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert _tree(tmp_path) == before


SETTLE = ["settle", "--e-n", "0.5", "--size", "tiny"]
#: One CLI case per kind of input; more ranges of the same checks: tests/test_dem_hard.py.
BAD_INPUT = {
    "settle_e_n_0": (["settle", "--e-n", "0", "--size", "tiny"],
                     "e_n = 0.0 is outside the allowed range (0, 1]"),
    "settle_e_n_nan": (["settle", "--e-n", "nan", "--size", "tiny"], "e_n = nan must be finite"),
    "settle_seed_0": ([*SETTLE, "--seed", "0"], "seed = 0 must be a whole number in [1, 9"),
    "settle_seed_beyond_lammps": ([*SETTLE, "--seed", "2147483648"],
                                  "seed = 2147483648 must be a whole number in [1, 900000000]"),
    "var_not_a_number": ([*SETTLE, "--var", "n_flow=many"], "n_flow = 'many' is not a number"),
    "var_python_only_number": ([*SETTLE, "--var", "n_flow=1_00"], "n_flow = '1_00' is not a"),
    "var_nan": ([*SETTLE, "--var", "dt=nan"], "dt = 'nan' is not a number"),
    "var_runner_owned": ([*SETTLE, "--var", "gamma_n=10"], "gamma_n is set by the runner"),
    "var_unknown": ([*SETTLE, "--var", "nonsense=1"], "settle.in has no knob 'nonsense'"),
    "var_twice": ([*SETTLE, "--var", "dt=1e-4", "--var", "dt=2e-4"],
                  "--var dt given more than once"),
    "var_no_value": ([*SETTLE, "--var", "dt"], "--var takes name=value, got 'dt'"),
    "var_check_below_dt": ([*SETTLE, "--var", "check_every=1e-5"],
                           "check_every = 1e-05 must be at least dt = 0.0001"),
    "var_settle_max_below_min": ([*SETTLE, "--var", "t_settle_max=5"],
                                 "t_settle_max = 5 must be greater than t_settle_min = 10"),
    "out_under_a_file": ([*SETTLE, "--out", "{tmp}/a_file/bed"], "{tmp}/a_file is a file"),
    "out_not_an_output": ([*SETTLE, "--out", "{tmp}/notes"], "out = {tmp}/notes exists and is "
                          "not a settle output folder"),
    "out_unwritable": ([*SETTLE, "--out", "/sys/chuteflow_faults/bed"],
                       "cannot write the output folder /sys/chuteflow_faults/bed"),
    "chute_bed_missing": (["chute", "--bed", "{tmp}/no_bed", "--theta", "28", *SHORT],
                          "{tmp}/no_bed not found"),
    "chute_bed_a_file": (["chute", "--bed", "{tmp}/a_file", "--theta", "28", *SHORT],
                         "{tmp}/a_file is not a folder"),
    "chute_out_is_bed": ([*_chute(Path("{bed}"), Path("{bed}"), *SHORT)],
                         "would replace the bed"),
    "chute_out_under_a_file": ([*_chute(Path("{bed}"), Path("{tmp}/a_file/theta28"), *SHORT)],
                               "{tmp}/a_file is a file"),
    "chute_switch_not_0_1": (["chute", "--bed", "{bed}", "--theta", "28", *SHORT, "--var",
                              "density_series=2"], "density_series = 2 must be 0 or 1"),
    "collide_dt_0": (["collide", "--e-n", "0.5", "--dt", "0"], "dt = 0.0 must be > 0"),
    "collide_k_n": (["collide", "--e-n", "0.5", "--k-n=-1"], "k_n = -1.0 must be > 0"),
    "gamma_n_e_n_above_1": (["gamma-n", "--e-n", "1.5"], "e_n = 1.5 is outside the allowed"),
    "gamma_n_dt_negative": (["gamma-n", "--e-n", "0.5", "--dt=-1e-4"], "dt = -0.0001 must be > 0"),
    "gamma_n_dt_inf": (["gamma-n", "--e-n", "0.5", "--dt", "inf"], "dt = inf must be finite"),
    "gamma_n_dt_unresolved": (["gamma-n", "--e-n", "0.5", "--dt", "1"],
                              "does not resolve the contact"),
    "gamma_n_dt_too_fine": (["gamma-n", "--e-n", "0.5", "--dt", "1e-300"],
                            "more than 10000: use a coarser dt"),
}


@pytest.mark.timeout(60)
@pytest.mark.parametrize("case", quick_first(sorted(BAD_INPUT)))
def test_bad_cli_input_is_one_message_exit_2_and_writes_nothing(bed, tmp_path, case):
    argv, message = BAD_INPUT[case]
    (tmp_path / "a_file").write_text("a file, not a folder\n")
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "mine.txt").write_text("not an output of the runner\n")
    fill = {"tmp": str(tmp_path), "bed": str(bed)}
    argv = [a.format(**fill) for a in argv]
    if argv[0] in ("settle", "chute") and "--out" not in argv:
        argv += ["--out", str(tmp_path / "out")]
    before, bed_before = _tree(tmp_path), _tree(bed)
    result = _cli(*argv)
    assert result.returncode == 2, result.stderr
    assert message.format(**fill) in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert ".partial" not in result.stderr  # the folder the user gave, not a hidden temp one
    assert _tree(tmp_path) == before and _tree(bed) == bed_before
    assert not Path("/sys/chuteflow_faults").exists()
