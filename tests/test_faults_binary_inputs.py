"""Every file a command line reads, replaced by binary garbage, is named in its one ``error:``
line (exit 2), and nothing is written: the DEM case files, a bed, the continuum run files, the
analysis tables, fit, scene and parameter files."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from tiers import quick_first

ROOT = Path(__file__).resolve().parents[1]
GARBAGE = bytes(range(128, 256)) * 40 + b"\x00\xd5\xff" * 100


def _results(tiny_workflow) -> Path:
    return tiny_workflow.work / "results"


#: (the file to corrupt, relative to results/ of the tiny workflow; the command, with {copy}
#: the corrupted copy of the file's folder and {out} a new output)
CASES = [
    ("dem/en0.5/tiny/theta26/density_series.dat", ["analysis", "case", "{copy}", "--out", "{out}"]),
    ("dem/en0.5/tiny/theta26/series.dat", ["analysis", "case", "{copy}", "--out", "{out}"]),
    ("dem/en0.5/tiny/theta26/run.json", ["analysis", "case", "{copy}", "--out", "{out}"]),
    ("dem/en0.5/tiny/theta26/dumps/window_t12.lammpstrj",
     ["analysis", "case", "{copy}", "--out", "{out}"]),
    ("dem/en0.5/tiny/bed/run.json",
     ["lammps_inputs", "chute", "--bed", "{copy}", "--theta", "24", "--t-final", "12",
      "--report-times", "12", "--out", "{out}"]),
    ("continuum/mk_n1/en0.5/theta28/summary.json",
     ["continuum", "figure", "continuum", "{copy}", "--out", "{out}.png"]),
    ("continuum/mk_n1/en0.5/theta28/timeseries.csv",
     ["continuum", "figure", "continuum", "{copy}", "--out", "{out}.png"]),
    ("continuum/mk_n1/en0.5/theta28/profiles.csv",
     ["compare", "figure", "compare", "--dem", "{results}/analysis/en0.5/tiny/theta26/steady.csv",
      "--continuum", "{copy}", "--out", "{out}.png"]),
    ("analysis/en0.5/tiny/theta26/steady.csv",
     ["analysis", "fit", "--e-n", "0.5", "{copy}/steady.csv",
      "{results}/analysis/en0.5/tiny/theta20/steady.csv", "--out", "{out}.yaml"]),
    ("analysis/en0.5/tiny/fit.yaml",
     ["reproduce", "table", "--steady", "{results}/analysis/en0.5/tiny/theta26/steady.csv",
      "--fit", "{copy}/fit.yaml", "--out", "{out}.csv"]),
    ("analysis/en0.5/tiny/fit.yaml",
     ["continuum", "run", str(ROOT / "config/scenes/linear.yaml"), "--set",
      "parameters={copy}/fit.yaml", "--out", "{out}"]),
    ("compare/mk_n1/en0.5/tiny/theta26/scene.yaml", ["continuum", "run", "{copy}/scene.yaml",
                                                      "--out", "{out}"]),
]


@pytest.mark.parametrize(("corrupt", "command"), quick_first(
    [pytest.param(c, a, id=f"{a[0]} {a[1]}: {Path(c).name}") for c, a in CASES], quick=2))
def test_a_binary_input_is_named_and_nothing_is_written(tiny_workflow, tmp_path, corrupt,
                                                        command):
    results = _results(tiny_workflow)
    source = results / corrupt
    top = source.parent.parent if source.parent.name == "dumps" else source.parent
    copy = tmp_path / "copy"
    shutil.copytree(top, copy)
    bad = copy / source.relative_to(top)
    os.chmod(bad, 0o644)
    bad.write_bytes(GARBAGE)
    out = tmp_path / "out"
    args = [a.format(copy=copy, out=out, results=results) for a in command]
    done = subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    assert "Traceback" not in done.stderr, done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and str(bad) in errors[0], done.stderr[-2000:]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["copy"]
