"""Work folders, the tiny config and a Snakemake runner for the tests of the real workflow."""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("chuteflow", "lammps_inputs", "continuum", "analysis", "compare", "reproduce")

#: Five angles of one e_n on the tiny bed, 12 time units, and a two-point rheometer sweep of
#: 64 disks: the whole DAG in about 40 s.
TINY = {
    "dem": {
        "size": "tiny",
        "seed": 1,
        "t_final": 12,
        "report_times": [12],
        "stress": True,
        "chunks": False,
        "cases": [{"e_n": 0.5, "angles": [20, 23, 26, 29, 32]}],
    },
    "rheometer": {"size": "tiny", "pressure": 10, "strain": 40, "t_min": 20,
                  "cases": [{"e_n": 0.5, "inertial_numbers": [0.6, 1.2]}]},
    "compare": {"scene": "mk_n1", "parameters": "dem"},
    "continuum": {
        "parameters": "paper",
        "runs": [{"scene": "mk_n1", "e_n": 0.5, "angles": [28, 36]}],
    },
}


def make_workdir(tmp_path: Path, config: dict, packages: bool = False) -> Path:
    """A copy of the workflow with ``config`` as config/config.yaml; with ``packages`` also
    a copy of our packages, which the rules' ``python -m`` then runs (the test may edit it)."""
    work = tmp_path / "work"
    work.mkdir()
    shutil.copy(REPO / "Snakefile", work / "Snakefile")
    shutil.copytree(REPO / "workflow", work / "workflow",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(REPO / "config", work / "config")
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    if packages:
        for name in PACKAGES:
            shutil.copytree(REPO / name, work / name, ignore=_keep_numba_cache)
    return work


def _keep_numba_cache(folder: str, names: list[str]) -> set[str]:
    """Leave out byte code, but keep numba's cache (``*.nbi``, ``*.nbc``): copied with their
    sources' modification times, the compiled kernels stay valid in the copy."""
    if Path(folder).name != "__pycache__":
        return set()
    return {name for name in names if not name.endswith((".nbi", ".nbc"))}


@dataclass(frozen=True)
class FinishedWorkflow:
    """A workflow run to the end: its work folder (read-only) and what Snakemake printed."""

    work: Path
    log: str


def digest(folder: Path) -> dict[str, str]:
    """SHA-256 of every file under ``folder``, by its path inside it."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def copy_workflow(finished: FinishedWorkflow, tmp_path: Path) -> Path:
    """A copy of the finished work folder that a test may run Snakemake in and change."""
    work = tmp_path / "work"
    shutil.copytree(finished.work, work, symlinks=True)
    return work


def snakemake(work: Path, *args: str) -> subprocess.CompletedProcess:
    """The venv's snakemake in ``work`` on two cores, its python first on PATH."""
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return subprocess.run(
        [str(Path(sys.executable).parent / "snakemake"), "--cores", "2", *args],
        cwd=work, env=env, capture_output=True, text=True, timeout=900,
    )


_STATS_ROW = re.compile(r"^(\w+)\s+(\d+)$")


def planned_jobs(work: Path, *args: str) -> dict[str, int]:
    """``{rule: jobs}`` a dry run plans (its job-stats table), without ``all``; {} if none.
    ``args``: targets (or options), before the dry-run options."""
    run = snakemake(work, *args, "-n", "--quiet", "rules")
    assert run.returncode == 0, run.stderr[-4000:]
    text = run.stdout + run.stderr
    if "Nothing to be done" in text:
        return {}
    table = text.split("Job stats:", 1)[1].split("total", 1)[0]
    rows = (_STATS_ROW.match(line.strip()) for line in table.splitlines())
    return {m.group(1): int(m.group(2)) for m in rows if m and m.group(1) != "all"}


def script_module(name: str):
    """workflow/scripts/<name>.py (a script, not a package) loaded as a module."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        name, REPO / "workflow" / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def chromium_and_report(finished: FinishedWorkflow, tmp_path: Path):
    """(the report check module, the Chromium it found, a copy of ``finished`` with its
    ``report.html`` made); the test is skipped where no Chromium is installed."""
    import pytest

    check = script_module("check_report")
    chromium = check.find_chromium()
    if chromium is None:
        pytest.skip("no Chromium for the report check (apt-get install chromium)")
    work = copy_workflow(finished, tmp_path)
    run = snakemake(work, "--report", "report.html")
    assert run.returncode == 0, run.stderr[-4000:]
    return check, chromium, work

