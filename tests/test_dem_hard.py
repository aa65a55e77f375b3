"""Hard DEM cases with the real LAMMPS: a dilating flow at 42 deg, the paper-size settle, a run
that loses atoms, and bad input refused before LAMMPS starts."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from tiers import slow

from analysis.series import read_series
from lammps_inputs import contact
from lammps_inputs.lmp import LammpsRunError
from lammps_inputs.params import DeckInputError
from lammps_inputs.runner import chute, settle


@pytest.fixture(scope="module")
def thin_bed(tmp_path_factory):
    """L = 10 d, 60 disks (h ~ 6 d): a thin layer reaches the dilute regime quickly."""
    out = tmp_path_factory.mktemp("dem_hard") / "bed60"
    settle(out, e_n=0.5, size="tiny", seed=1, overrides={"n_flow": 60}, progress=False)
    return out


@slow
@pytest.mark.timeout(300)
def test_42_degrees_layer_more_than_doubles_and_nothing_is_lost(thin_bed):
    out = thin_bed.parent / "theta42"
    chute(out, thin_bed, theta=42, t_final=250, report_times=[250], progress=False)
    series = read_series(out / "series.dat", required=("time", "com_y", "h_max", "n_flow"))
    assert (series["n_flow"] == 60).all()  # no atom lost (LAMMPS would also have stopped)
    start, late = series.iloc[0], series[series["time"] >= 200]
    assert late["com_y"].mean() > 2 * start["com_y"]  # the layer more than doubles
    assert late["h_max"].max() > 2 * start["h_max"]  # dilute disks fly high
    assert late["vcom_x"].mean() > 10  # far above the dense regime
    # the shrink-wrapped top followed them: every disk is inside the box of its snapshot
    text = (out / "dumps/window_t250.lammpstrj").read_text().split("ITEM: BOX BOUNDS")[-1]
    y_hi = float(text.splitlines()[2].split()[1])
    y = np.array([line.split()[4] for line in text.splitlines()[5:]], dtype=float)
    assert y.max() <= y_hi


@slow
@pytest.mark.timeout(600)
def test_paper_size_bed_settles_without_lost_atoms(tmp_path):
    """N = 2000, L = 40 d from the lattice start: h ~ 50 d as in Sec. II (about 20 s here)."""
    info = settle(tmp_path / "paper", e_n=0.5, size="paper", progress=False)
    assert info["settled"]["n_flow"] == 2000 and info["settled"]["ke"] < 1e-6
    assert 45 < info["settled"]["h_max"] < 55


def _explosive_time_step(monkeypatch):
    """Skip the pre-check that refuses an unresolved contact, so LAMMPS itself blows up."""
    monkeypatch.setattr(contact, "gamma_n_for_time_step",
                        lambda e, k, m, dt: contact.gamma_n_from_restitution(e, k, m))


@pytest.mark.timeout(120)
def test_lost_atoms_give_clear_error_and_no_finished_output(thin_bed, monkeypatch):
    good = thin_bed.parent / "theta28"
    chute(good, thin_bed, theta=28, t_final=6, report_times=[6], progress=False)
    before = (good / "run.json").read_text()
    _explosive_time_step(monkeypatch)
    with pytest.raises(LammpsRunError, match=r"Lost atoms[\s\S]*tail of log.lammps"):
        chute(good, thin_bed, theta=28, t_final=6, report_times=[6], progress=False,
              overrides={"dt": 0.005})
    assert (good / "run.json").read_text() == before  # the previous good result survives
    with pytest.raises(LammpsRunError, match="Lost atoms"):
        chute(thin_bed.parent / "fresh", thin_bed, theta=28, t_final=6, report_times=[6],
              progress=False, overrides={"dt": 0.005})
    assert not (thin_bed.parent / "fresh").exists()
    assert "Lost atoms" in (thin_bed.parent / "fresh.failed.log").read_text()
    leftovers = [p.name for p in thin_bed.parent.iterdir() if p.name.endswith(".partial")]
    assert leftovers == []


@pytest.mark.timeout(60)
def test_unresolved_time_step_is_refused_before_lammps(thin_bed, tmp_path):
    with pytest.raises(DeckInputError, match="does not resolve the contact"):
        chute(tmp_path / "c", thin_bed, theta=28, t_final=6, report_times=[6],
              overrides={"dt": 0.005})
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"theta": 0}, r"theta = 0 is outside the allowed range \(0, 90\)"),
        ({"theta": 90}, r"theta = 90 .*\(0, 90\)"),
        ({"theta": -5}, r"theta = -5 .*\(0, 90\)"),
        ({"t_final": 0}, r"t_final = 0 must be > 0"),
        ({"t_final": 10, "report_times": [6, 12]}, r"report time 12 is beyond t_final = 10"),
        ({"report_times": [5]}, r"report time 5 is earlier than the start of its window.*5.9"),
        ({"report_times": [10, 12]}, r"windows .* must not overlap"),
        ({"report_times": [6.05]}, r"multiple of snap_dt"),
        ({"overrides": {"n_snap": 0}}, r"n_snap = 0 must be > 0"),
        ({"overrides": {"k_n": 2e4}}, r"contact model belongs to the bed"),
        ({"overrides": {"nonsense": 1}}, r"has no knob 'nonsense'"),
    ],
)
def test_bad_chute_input_is_refused_before_lammps(thin_bed, tmp_path, kwargs, message):
    args = {"theta": 28, "t_final": 12, "report_times": [6, 12]} | kwargs
    with pytest.raises(DeckInputError, match=message):
        chute(tmp_path / "c", thin_bed, **args)
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"e_n": 0}, r"e_n = 0 is outside the allowed range \(0, 1\]"),
        ({"e_n": 1.2}, r"e_n = 1.2 .*\(0, 1\]"),
        ({"size": "huge"}, r"size = 'huge' is not one of paper, small, tiny"),
        ({"overrides": {"L": -10}}, r"L = -10 must be > 0"),
        ({"overrides": {"n_flow": 0}}, r"n_flow = 0 must be > 0"),
        ({"overrides": {"n_flow": 10.5}}, r"n_flow = 10.5 must be a whole number"),
        ({"overrides": {"dt": 0}}, r"dt = 0 must be > 0"),
        ({"overrides": {"gamma_n": 10}}, r"gamma_n is set by the runner"),
        ({"ranks": 0}, r"np \(MPI ranks\) = 0 must be a whole number >= 1"),
    ],
)
def test_bad_settle_input_is_refused_before_lammps(tmp_path, kwargs, message):
    args = {"e_n": 0.5, "size": "tiny"} | kwargs
    with pytest.raises(DeckInputError, match=message):
        settle(tmp_path / "b", **args)
    assert not (tmp_path / "b").exists()


@pytest.mark.timeout(60)
def test_cli_reports_bad_input_with_exit_code_2(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "lammps_inputs", "settle", "--e-n", "1.5", "--size", "tiny",
         "--out", str(tmp_path / "b")], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "e_n = 1.5 is outside the allowed range (0, 1]" in result.stderr
    assert not (tmp_path / "b").exists()


@pytest.mark.timeout(60)
def test_cli_chute_runs_and_records_performance(thin_bed, tmp_path):
    out = tmp_path / "cli28"
    result = subprocess.run(
        [sys.executable, "-m", "lammps_inputs", "chute", "--bed", str(thin_bed), "--theta", "28",
         "--t-final", "6", "--report-times", "6", "--var", "thermo_every=0.5", "--out",
         str(out)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert "[chute cli28] t = 0 / 6" in result.stderr  # progress from LAMMPS's thermo output
    info = json.loads((out / "run.json").read_text())
    assert info["variables"]["thermo_every"] == "0.5"
    assert info["run"]["steps"] == 60000 and info["run"]["atom_steps_per_s"] > 1e5
    assert json.loads(result.stdout)["run"]["steps"] == 60000


@pytest.mark.timeout(120)
def test_two_mpi_ranks_run_the_same_deck(thin_bed, tmp_path):
    info = chute(tmp_path / "np2", thin_bed, theta=28, t_final=6, report_times=[6], ranks=2,
                 progress=False)
    assert info["run"]["procs"] == 2  # from LAMMPS's own "Loop time ... on 2 procs"
    series = read_series(tmp_path / "np2/series.dat", required=("time", "n_flow"))
    assert len(series) == 61 and (series["n_flow"] == 60).all()


def _processes_mentioning(text: str) -> list[int]:
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmdline = (proc / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if text in cmdline:
            found.append(int(proc.name))
    return found


@pytest.mark.timeout(120)
def test_cancelled_run_stops_lammps_and_leaves_nothing(thin_bed, tmp_path):
    out = tmp_path / "cancelled"
    proc = subprocess.Popen(
        [sys.executable, "-m", "lammps_inputs", "chute", "--bed", str(thin_bed), "--theta", "28",
         "--t-final", "2000", "--report-times", "2000", "--out", str(out)],
        stderr=subprocess.PIPE, text=True)
    assert "[chute cancelled] t = 0" in proc.stderr.readline()  # LAMMPS is running
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".partial")] == []
    time.sleep(0.5)
    assert _processes_mentioning(str(thin_bed / "bed.restart")) == []
