"""Lists and output paths checked alike by every command line: a time or angle given twice or
out of order, one case given twice, and an output name the file system cannot hold are each
one ``error:`` line (exit 2), before any work, with nothing written."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from tiers import slow

ROOT = Path(__file__).resolve().parents[1]
LINEAR = str(ROOT / "config" / "scenes" / "linear.yaml")
SHORT = ["--set", "numerics.t_final=50", "--set", "outputs.progress=false"]
RUN = [*SHORT, "--set", "numerics.report_times=[50]"]


def cli(package: str, *args: object, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", package, *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def refused(done: subprocess.CompletedProcess, *words: str) -> str:
    """Exit 2 and one ``error:`` line holding every word, no traceback."""
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    assert "Traceback" not in done.stderr, done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, done.stderr
    for word in words:
        assert word in errors[0], (word, errors[0])
    return errors[0]


@pytest.mark.parametrize(("times", "message"), [
    ("[10, 10, 50]", "numerics.report_times: 10 is given twice"),
    ("[50, 10]", "numerics.report_times must increase: 10 comes after 50"),
])
def test_continuum_report_times_given_twice_or_out_of_order_are_refused(tmp_path, times,
                                                                        message):
    out = tmp_path / "run"
    refused(cli("continuum", "run", LINEAR, *SHORT, "--set", f"numerics.report_times={times}",
                "--out", out), message)
    assert not out.exists()


def test_a_shorter_t_final_says_which_report_times_to_set(tmp_path):
    line = refused(cli("continuum", "run", ROOT / "config/scenes/mk_n1.yaml", "--set",
                       "numerics.t_final=3000", "--out", tmp_path / "run"),
                   "numerics.report_times: 3500 outside [0, t_final = 3000]")
    assert ("--set 'numerics.report_times=[1, 2, 5, 10, 20, 30, 50, 75, 100, 150, 200, 250, "
            "300, 400, 500, 600, 700, 800, 1000, 1250, 1500, 1750, 2000, 2500, 3000]'") in line


@pytest.fixture(scope="module")
def steady_files(tiny_workflow) -> list[Path]:
    return sorted((tiny_workflow.work / "results/analysis/en0.5/tiny").glob("theta*/steady.csv"))


def test_a_case_given_twice_is_refused_by_every_reader_of_steady_files(tmp_path, steady_files):
    first, second = steady_files[:2]
    copy = tmp_path / "copy.csv"
    shutil.copy(first, copy)
    out = tmp_path / "fit.yaml"
    refused(cli("analysis", "fit", "--e-n", "0.5", first, second, first, "--out", out),
            f"{first}: is given twice")
    refused(cli("reproduce", "table", "--steady", first, copy, "--out", tmp_path / "t.csv"),
            f"{copy}: holds the same rows as {first}")
    refused(cli("reproduce", "fit-design", "--e-n", "0.5", "--angles", 24, 24, 30,
                "--sigma", "mu=0.01", "phi=0.01", "n1=0.01", "I=0.01",
                "--out", tmp_path / "fd.csv"), "--angles: 24 given twice")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["copy.csv"]


def _too_long(tmp_path: Path) -> Path:
    return tmp_path / ("n" * 300)


def test_an_output_name_too_long_for_the_file_system_is_refused(tmp_path):
    refused(cli("continuum", "run", LINEAR, *RUN, "--out", _too_long(tmp_path)),
            "300 bytes long; the file system allows 255")
    last = tmp_path / ("m" * 250)  # a folder name may be 255 bytes, an output 241
    refused(cli("continuum", "run", LINEAR, *RUN, "--out", last),
            "250 bytes long; the file system allows 255, and 241 for an output")
    assert list(tmp_path.iterdir()) == []


@slow
def test_an_output_name_too_long_is_refused_by_every_cli(tmp_path, tiny_bed, steady_files):
    long = _too_long(tmp_path)
    case = steady_files[0].parent
    tiny_run = next((steady_files[0].parents[4] / "continuum").glob("*/en*/theta*"))
    runs = {
        "continuum run": ("continuum", "run", LINEAR, *RUN, "--out", long),
        "continuum figure": ("continuum", "figure", "continuum", "--out", long / "f.png",
                             tiny_run),
        "lammps_inputs chute": ("lammps_inputs", "chute", "--bed", tiny_bed, "--theta", 24,
                                "--t-final", 12, "--report-times", 12, "--out", long),
        "analysis fit": ("analysis", "fit", "--e-n", "0.5", *steady_files[:2], "--out", long),
        "reproduce table": ("reproduce", "table", "--steady", steady_files[0], "--out", long),
        "compare figure": ("compare", "figure", "compare", "--dem", case, "--continuum",
                           tiny_run, "--out", long),
        "analysis case": ("analysis", "case", case, "--out", long),
    }
    for name, args in runs.items():
        line = refused(cli(*args), "300 bytes long; the file system allows 255")
        assert "n" * 24 in line, (name, line)
    assert list(tmp_path.iterdir()) == []
