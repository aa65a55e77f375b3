"""One writer per output (chuteflow.atomic_io.output_lock): a command line started while
another run writes the same ``--out`` is refused at its start, naming the output, and leaves
it alone; once that run ends (or is killed), the output is free again and no lock is left."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tiers import slow

from chuteflow.atomic_io import OutputBusyError, output_lock

ROOT = Path(__file__).resolve().parents[1]
LINEAR = str(ROOT / "config" / "scenes" / "linear.yaml")
RUN = ["--set", "numerics.t_final=50", "--set", "numerics.report_times=[50]",
       "--set", "outputs.progress=false"]


def cli(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_a_second_holder_is_refused_and_the_lock_is_gone_after(tmp_path):
    out = tmp_path / "run"
    with output_lock(out):
        assert (tmp_path / ".run.writing").exists()
        with pytest.raises(OutputBusyError, match="another run is writing it now"), \
                output_lock(out):
            pass
    assert list(tmp_path.iterdir()) == []
    with output_lock(out):  # free again
        pass


def test_a_lock_of_a_killed_run_is_free(tmp_path):
    out = tmp_path / "run"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from chuteflow.atomic_io import output_lock\n"
         f"with output_lock({str(out)!r}):\n    print('held', flush=True); time.sleep(60)"],
        cwd=ROOT, stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    with pytest.raises(OutputBusyError):
        with output_lock(out):
            pass
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait(timeout=30)
    assert (tmp_path / ".run.writing").exists()  # left by the killed run, but not held
    with output_lock(out):
        pass
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def steady_files(tiny_workflow) -> list[Path]:
    return sorted((tiny_workflow.work / "results/analysis/en0.5/tiny").glob("theta*/steady.csv"))


@slow
def test_every_cli_refuses_an_output_another_run_is_writing(tmp_path, tiny_bed, steady_files):
    commands = {
        "run": ["continuum", "run", LINEAR, *RUN, "--out", "{out}"],
        "fit.yaml": ["analysis", "fit", "--e-n", "0.5", *steady_files[:2], "--out", "{out}"],
        "table.csv": ["reproduce", "table", "--steady", steady_files[0], "--out", "{out}"],
        "case": ["analysis", "case", steady_files[0].parents[4] / "dem/en0.5/tiny/theta26",
                 "--out", "{out}"],
        "chute": ["lammps_inputs", "chute", "--bed", tiny_bed, "--theta", 24, "--t-final", 6,
                  "--report-times", 6, "--out", "{out}", "--quiet"],
    }
    for name, command in commands.items():
        out = tmp_path / name
        args = [str(a).format(out=out) for a in command]
        with output_lock(out):
            started = time.monotonic()
            done = cli(*args)
            assert done.returncode == 2, (name, done.stderr[-2000:])
            assert f"{out}: another run is writing it now" in done.stderr, done.stderr
            assert not out.exists()
        assert time.monotonic() - started < 60, name  # refused at its start, not at its end
        done = cli(*args)
        assert done.returncode == 0, (name, done.stderr[-2000:])
        assert out.exists()
    assert not list(tmp_path.glob(".*.writing"))
