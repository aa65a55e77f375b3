"""The tiny workflow through the SLURM profile on a real one-node SLURM, against a local run.

The cluster (tests/slurm_cluster.py: munged, slurmctld, slurmd in a temporary folder) needs
root and the Debian packages slurm-wlm and munge; without them the test is skipped and says
why. LAMMPS on one rank is deterministic, so every CSV, series and dump of the SLURM run must
equal the local run's byte for byte.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from slurm_cluster import SlurmCluster, unavailable
from tiers import slow
from workflow_helpers import TINY

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
#: Two DEM cases with their analysis (SLURM jobs), a case figure and a continuum run (local).
TARGETS = [
    *(f"results/analysis/en0.5/tiny/theta{theta}/steady.csv" for theta in (20, 26)),
    "results/figures/dem_en0.5_tiny_theta20.png",
    "results/continuum/mk_n1/en0.5/theta28/timeseries.csv",
]
COMPARED = ("*.csv", "*.dat", "*.lammpstrj")

QUICK_TIER_NONE = "its one test starts a SLURM cluster and runs the DAG through it (~1 min)"
pytestmark = [slow, pytest.mark.skipif(
    importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
    reason="snakemake-executor-plugin-slurm not installed (pip install -e '.[cluster]')")]


@pytest.fixture(scope="module")
def slurm():
    """A one-node SLURM for this module; its daemons stop again even when a test fails."""
    reason = unavailable()
    if reason:
        pytest.skip(reason)
    root = Path(tempfile.mkdtemp(prefix="chuteflow-slurm-"))
    try:
        with SlurmCluster(root) as cluster:
            yield cluster
    finally:
        shutil.rmtree(root, ignore_errors=True)


def _workdir(parent: Path, name: str) -> Path:
    work = parent / name
    work.mkdir()
    shutil.copy(REPO / "Snakefile", work / "Snakefile")
    shutil.copytree(REPO / "workflow", work / "workflow")
    shutil.copytree(REPO / "config", work / "config")
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(TINY))
    return work


def _snakemake(work: Path, env: dict[str, str], *args: str) -> subprocess.Popen:
    return subprocess.Popen([str(BIN / "snakemake"), *args, *TARGETS], cwd=work, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _finish(proc: subprocess.Popen) -> tuple[int, str]:
    try:
        out, _ = proc.communicate(timeout=600)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return proc.returncode, out


def _outputs(work: Path) -> dict[str, bytes]:
    results = work / "results"
    return {str(path.relative_to(results)): path.read_bytes()
            for pattern in COMPARED for path in results.rglob(pattern)}


@pytest.mark.timeout(900)
def test_tiny_workflow_on_slurm_equals_local_run(tmp_path, slurm, tiny_workflow):
    # jobs run the rules' shell commands on this machine: the venv first on their PATH too
    env = slurm.client_env()
    env["PATH"] = f"{slurm.bin}{os.pathsep}{BIN}{os.pathsep}{env['PATH']}"
    work = _workdir(tmp_path, "slurm")
    start = time.monotonic()
    code, log = _finish(_snakemake(
        work, env, "--workflow-profile", "workflow/profiles/slurm",
        # plugin 2.8.0 accepts --slurm-no-account but guesses the account with sacct
        # anyway, and goes on without one when it cannot (here: no accounting storage)
        "--slurm-no-account", "--slurm-init-seconds-before-status-checks", "2"))
    wall = time.monotonic() - start
    assert code == 0, f"{log[-4000:]}\n{slurm.logs()}"

    # one SLURM job for the bed, one per case (chute + analysis); the rest ran locally
    submitted = re.findall(r"has been submitted with SLURM jobid (\d+)", log)
    assert len(submitted) == 3, log[-4000:]
    run_id = re.search(r"SLURM run ID: (\S+)", log).group(1)
    queue = slurm.run("squeue", "--states=all", "--noheader", "--format=%i|%T", "--name", run_id)
    states = dict(line.split("|") for line in queue.stdout.split())
    assert states == dict.fromkeys(submitted, "COMPLETED"), queue.stdout + queue.stderr
    assert "analysis_case_figure -> " in log and "continuum_run -> " in log  # not submitted
    assert log.count("Group job dem_case") == 2

    # the local reference: the shared tiny run (the same config, every target and more)
    expected, got = _outputs(tiny_workflow.work), _outputs(work)
    for name in ("analysis/en0.5/tiny/theta26/steady.csv", "dem/en0.5/tiny/theta20/series.dat",
                 "dem/en0.5/tiny/theta20/dumps/window_t12.lammpstrj",
                 "continuum/mk_n1/en0.5/theta28/timeseries.csv"):
        assert name in got, sorted(got)
    assert set(got) <= set(expected), sorted(set(got) - set(expected))
    differing = [name for name in got if got[name] != expected[name]]
    assert not differing, differing
    print(f"\nSLURM: {len(submitted)} jobs submitted, wall {wall:.1f} s, "
          f"{len(got)} files identical to the local run")
