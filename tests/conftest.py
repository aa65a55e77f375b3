"""Set-ups that several test files share, each made once per test session.

Under pytest-xdist every worker is a process of its own: the first worker that needs a set-up
makes it, under a lock, in the session's common temporary folder; the others wait for it and
use the same folder. A set-up that fails is not made again: every test that needs it fails
with the first error.

The set-ups are read-only for the tests: a test that runs Snakemake in the finished workflow,
or otherwise writes, works on a copy (``workflow_helpers.copy_workflow``).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import subprocess
import sys
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from workflow_helpers import REPO, TINY, FinishedWorkflow, make_workdir, snakemake


def _session_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The temporary folder every worker of this session sees."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def shared(tmp_path_factory: pytest.TempPathFactory, name: str,
           make: Callable[[Path], None]) -> Path:
    """The folder ``make`` filled, made once for the whole session (all workers)."""
    root = _session_root(tmp_path_factory)
    folder, failed = root / f"shared-{name}", root / f"shared-{name}.failed"
    with _locked(root / f"shared-{name}.lock"):
        if failed.exists():
            pytest.fail(f"the shared set-up {name!r} failed earlier:\n{failed.read_text()}")
        if not (folder / ".made").exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            try:
                make(folder)
            except BaseException:
                failed.write_text(traceback.format_exc()[-6000:])
                raise
            (folder / ".made").touch()
    return folder


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """One test of the tiny workflow first, its other tests last: under pytest-xdist the
    worker given the first test makes the workflow (about two minutes) while the other runs
    the tests that need none, instead of waiting for it when it meets one early."""
    needs = [item for item in items if "tiny_workflow" in getattr(item, "fixturenames", ())]
    if needs:
        later = set(needs)
        items[:] = [needs[0], *(item for item in items if item not in later), *needs[1:]]


@pytest.fixture(scope="session")
def compiled_kernels(tmp_path_factory) -> Path:
    """The continuum's numba kernels compiled into its own cache (``continuum/__pycache__``),
    which every later process, and every copy of the package made with it, reuses instead of
    compiling again (about 10 s each)."""
    def make(folder: Path) -> None:
        done = subprocess.run(
            [sys.executable, "-m", "continuum", "run", str(REPO / "config/scenes/mk_n1.yaml"),
             "--out", str(folder / "run"), "--set", "numerics.t_final=5",
             "--set", "numerics.report_times=[5]", "--set", "outputs.progress=false"],
            cwd=REPO, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]

    return shared(tmp_path_factory, "compiled-kernels", make)


@pytest.fixture(scope="session")
def tiny_workflow(tmp_path_factory, compiled_kernels) -> FinishedWorkflow:
    """The whole DAG on the tiny config (``workflow_helpers.TINY``: five angles of e_n 0.5, 12
    time units, the comparison on the workflow's own fit), with its own copy of our packages,
    run once: about 1.5 min on two cores."""
    def make(folder: Path) -> None:
        work = make_workdir(folder, TINY, packages=True)
        run = snakemake(work)
        (folder / "snakemake.log").write_text(run.stderr)
        assert run.returncode == 0, run.stderr[-4000:]

    folder = shared(tmp_path_factory, "tiny-workflow", make)
    return FinishedWorkflow(folder / "work", (folder / "snakemake.log").read_text())


@pytest.fixture(scope="session")
def tiny_bed(tmp_path_factory) -> Path:
    """The tiny bed (L = 10 d, 100 disks; e_n 0.5, seed 3) settled by the real LAMMPS, for the
    tests that tilt it; read-only (a chute writes its own folder)."""
    from lammps_inputs.runner import settle

    def make(folder: Path) -> None:
        settle(folder / "bed", e_n=0.5, size="tiny", seed=3, progress=False)

    return shared(tmp_path_factory, "tiny-bed", make) / "bed"
