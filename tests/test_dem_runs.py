"""End-to-end DEM runs on a tiny bed (L = 10 d, 100 disks) with the real LAMMPS: settle, tilt,
flow, and every documented output in the documented format (lammps_inputs/OUTPUTS.md)."""

import json
import re

import numpy as np
import pytest

from analysis.bulk_series import read_density_series
from analysis.series import read_series
from chuteflow.dumps import read_dump
from chuteflow.observables import SERIES_COLUMNS
from lammps_inputs.runner import chute

DUMP_COLUMNS = ["id", "type", "radius", "x", "y", "vx", "vy", "omegaz"]


@pytest.fixture(scope="module")
def bed(tiny_bed):
    """The shared tiny bed (tests/conftest.py), settled once for the session."""
    return tiny_bed


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    """The folder the module's chutes write into (the bed's is shared and read-only)."""
    return tmp_path_factory.mktemp("dem")


@pytest.fixture(scope="module")
def flow28(bed, cases):
    out = cases / "theta28"
    chute(out, bed, theta=28, t_final=12, report_times=[6, 12], stress=True, chunks=True,
          progress=False)
    return out


@pytest.fixture(scope="module")
def flow28_no_outputs(bed, cases):
    out = cases / "theta28_no_outputs"
    chute(out, bed, theta=28, t_final=6, report_times=[6], overrides={"outputs": 0},
          progress=False)
    return out


@pytest.fixture(scope="module")
def flow28_bare(bed, cases):
    out = cases / "theta28_bare"
    chute(out, bed, theta=28, t_final=12, report_times=[6, 12], progress=False)
    return out


def _bed_dump(bed):
    return read_dump(bed / "bed.dump", expected_snapshots=1)


@pytest.mark.timeout(120)
def test_settled_bed(bed):
    info = json.loads((bed / "run.json").read_text())
    assert info["settled"]["ke"] < 1e-6
    assert info["settled"]["n_flow"] == 100 == info["n_flow"]
    dump = _bed_dump(bed)
    kind, radius, y = (dump.column(c)[0] for c in ("type", "radius", "y"))
    flow, base = kind == 1, kind == 2
    assert flow.sum() == 100 and base.sum() == 5  # floor(L / d_base) base disks
    # polydispersity: diameters uniform in 1 +- 5 %, mean diameter d = 1
    assert radius[flow].min() >= 0.475 and radius[flow].max() <= 0.525
    assert radius[flow].max() - radius[flow].min() > 0.04  # really polydisperse
    assert abs(2 * radius[flow].mean() - 1) < 0.02
    np.testing.assert_allclose(radius[base], 1.0)
    np.testing.assert_allclose(y[base], -1.0)  # top of the base at y = 0
    assert (y[flow] - radius[flow]).min() > -0.5  # nothing fell through the base
    assert 8 < info["settled"]["h_max"] < 13  # 100 disks at phi ~ 0.8 on L = 10


@pytest.mark.timeout(120)
def test_tilted_bed_flows_and_writes_documented_outputs(bed, flow28):
    info = json.loads((flow28 / "run.json").read_text())
    for key in ("dt", "L", "n_flow", "rho_p", "y_origin", "report_times", "theta", "e_n"):
        assert key in info
    assert info["run"]["atom_steps_per_s"] > 0 and info["run"]["wall_s"] > 0
    assert (flow28 / "log.lammps").is_file()

    # series.dat: one '# ' header naming the columns, every 0.1 from t = 0 to t_final
    header = (flow28 / "series.dat").read_text().splitlines()[0]
    assert header.split()[1:] == list(SERIES_COLUMNS) and header.startswith("# ")
    series = read_series(flow28 / "series.dat", required=tuple(SERIES_COLUMNS))
    np.testing.assert_allclose(series["time"], np.arange(121) * 0.1, atol=1e-9)
    assert (series["n_flow"] == 100).all()
    assert series["ke"].iloc[0] < 1e-6  # tilted from rest
    late = series[series["time"] >= 10]
    assert late["vcom_x"].min() > 0.2 and late["ke"].min() > 1e-2  # it flows down +x
    assert (series["ke"] >= series["ke_rot"]).all()

    bed_dump = _bed_dump(bed)
    base = bed_dump.column("type")[0] == 2
    for t_end in (6, 12):
        dump = read_dump(flow28 / f"dumps/window_t{t_end}.lammpstrj", expected_snapshots=60)
        assert list(dump.columns) == DUMP_COLUMNS + ["sxx", "syy", "sxy"]
        np.testing.assert_allclose(dump.times, t_end - 5.9 + 0.1 * np.arange(60), atol=1e-9)
        np.testing.assert_allclose(dump.timesteps, np.round(dump.times / info["dt"]))
        assert dump.box_length_x() == pytest.approx(10.0)
        np.testing.assert_array_equal(dump.column("id")[0], bed_dump.column("id")[0])
        # the base never moves: same positions as in the settled bed, zero velocity
        for c in ("x", "y"):
            np.testing.assert_array_equal(
                dump.column(c)[:, base], np.broadcast_to(bed_dump.column(c)[0, base],
                                                         (60, base.sum())))
        for c in ("vx", "vy", "omegaz"):
            assert (dump.column(c)[:, base] == 0).all()
        flow = ~base
        # x is wrapped at re-neighbouring: within a skin of [0, L)
        assert dump.column("x").min() > -0.3 and dump.column("x").max() < 10.3
        # contact stress: pressure x area, compressive = negative; the bed is under load
        syy = dump.column("syy")[:, flow]
        assert np.isfinite(syy).all() and syy.sum(axis=1).max() < 0

    # density_series.dat: solids-fraction profile every 0.1 from t = 0, all disks binned;
    # density/mass in 2D is mass per bin area L x 1 and a disk's mass is pi r^2, so the bins
    # add up to the flowing area per length (to the printed 8 digits) at every time
    assert info["density_series"] == "density_series.dat"
    dens = read_density_series(flow28 / "density_series.dat")
    np.testing.assert_array_equal(dens.steps, np.arange(121) * 1000)
    assert (dens.count == 100).all()
    flow_radius = bed_dump.column("radius")[0][~base]
    area_per_length = np.pi * np.sum(flow_radius**2) / 10.0
    np.testing.assert_allclose(dens.phi.sum(axis=1), area_per_length, rtol=1e-7)
    # the settled bed at t = 0 (random close packing of disks): phi ~ 0.8 in its bulk
    settled = dens.phi[0, 2:8]
    assert 0.75 < settled.mean() < 0.87 and settled.max() < 0.907  # < hexagonal packing

    # chunks.dat: LAMMPS's own bins, one block per window, all 100 disks counted
    text = (flow28 / "chunks.dat").read_text()
    blocks = re.findall(r"^(\d+) (\d+) ([0-9.e+-]+)$", text, flags=re.M)
    assert [int(b[0]) for b in blocks] == [60000, 120000]
    assert all(float(b[2]) == pytest.approx(100) for b in blocks)
    rows = np.array([line.split() for line in text.splitlines()
                     if not line.startswith("#") and len(line.split()) == 7], dtype=float)
    assert rows.shape[0] == 2 * int(blocks[0][1])
    np.testing.assert_allclose(rows[: int(blocks[0][1]), 1], np.arange(int(blocks[0][1])) + 0.5)


@pytest.mark.timeout(120)
def test_stress_off_means_no_stress_anywhere(flow28_bare):
    dump = read_dump(flow28_bare / "dumps/window_t12.lammpstrj", expected_snapshots=60)
    assert list(dump.columns) == DUMP_COLUMNS
    log = (flow28_bare / "log.lammps").read_text()
    assert "stress/atom" not in log
    # only the density series' own bins: not those of chunks.dat
    chunk_commands = [line.split()[:2] for line in log.splitlines()
                      if "chunk/atom" in line or "ave/chunk" in line]
    assert chunk_commands and all(c in (["compute", "density_bins"], ["fix", "density_series"])
                                  for c in chunk_commands)
    assert not (flow28_bare / "chunks.dat").exists()
    info = json.loads((flow28_bare / "run.json").read_text())
    assert info["stress"] is False and info["chunks"] is False


@pytest.mark.timeout(120)
def test_below_angle_of_repose_bed_stays_at_rest(bed, tmp_path):
    out = tmp_path / "theta14"
    chute(out, bed, theta=14, t_final=20, report_times=[20], progress=False)
    series = read_series(out / "series.dat", required=("time", "ke", "com_x", "vcom_x"))
    late = series[series["time"] >= 15]
    assert late["ke"].max() < 1e-6  # back at rest after the jolt of the tilt
    assert late["vcom_x"].abs().max() < 1e-3
    assert np.ptp(late["com_x"]) < 1e-3  # no creep downhill
    assert series["com_x"].iloc[-1] - series["com_x"].iloc[0] < 0.5  # only a small slump


@pytest.mark.timeout(120)
def test_series_off_means_no_density_series(flow28_no_outputs):
    assert not (flow28_no_outputs / "density_series.dat").exists()
    assert not (flow28_no_outputs / "series.dat").exists()
    log = (flow28_no_outputs / "log.lammps").read_text().splitlines()
    commands = "\n".join(line for line in log if not line.lstrip().startswith("#"))
    for command in ("chunk/atom", "ave/chunk", "ave/time"):
        assert command not in commands
    info = json.loads((flow28_no_outputs / "run.json").read_text())
    assert info["outputs"] is False and info["density_series"] is None


@pytest.mark.timeout(120)
def test_density_series_can_be_left_out_alone(bed, tmp_path):
    out = tmp_path / "theta28_no_density"
    chute(out, bed, theta=28, t_final=6, report_times=[6], overrides={"density_series": 0},
          progress=False)
    assert (out / "series.dat").is_file() and not (out / "density_series.dat").exists()
    assert json.loads((out / "run.json").read_text())["density_series"] is None
