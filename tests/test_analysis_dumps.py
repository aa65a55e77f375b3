"""Dump reading, bad input and the case CLI end to end on contract-format synthetic output."""

import gzip
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from analysis.case import CaseSettings, analyse_case
from analysis.synthetic import DUMP_COLUMNS, SyntheticBed, snapshots, write_case
from chuteflow.dumps import DumpError, read_dump, write_dump


def _dump(tmp_path, name="w.lammpstrj", n_snap=4, columns=DUMP_COLUMNS, times=True):
    rng = np.random.default_rng(0)
    data = snapshots(SyntheticBed(box_length=6, n_rows=4), n_snap, rng)
    keep = [DUMP_COLUMNS.index(c) for c in columns]
    t = 1.0 + 0.1 * np.arange(n_snap)
    path = write_dump(tmp_path / name, np.arange(n_snap) * 1000, t if times else None,
                      ((0.0, 6.0), (-2.0, 9.0)), columns, data[:, :, keep])
    return path, data[:, :, keep], t


@pytest.mark.parametrize("name", ["w.lammpstrj", "w.lammpstrj.gz"])
def test_round_trip_plain_and_gzip(tmp_path, name):
    path, data, t = _dump(tmp_path, name)
    dump = read_dump(path, expected_snapshots=4)
    assert dump.columns == DUMP_COLUMNS
    np.testing.assert_allclose(dump.data, data, rtol=1e-8)
    np.testing.assert_allclose(dump.times, t)
    assert dump.box_length_x() == 6.0
    assert list(dump.timesteps) == [0, 1000, 2000, 3000]


def test_lammps_layout_with_trailing_spaces_is_read(tmp_path):
    text = ("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp ff pp\n"
            "0 4\n0 9\n-0.5 0.5\nITEM: ATOMS id type radius x y vx vy\n"
            "1 1 0.5 1 1 0.1 0 \n2 2 1 2 -1 0 0 \n")
    path = tmp_path / "d.lammpstrj"
    path.write_text(text)
    dump = read_dump(path)
    assert dump.times is None and dump.n_atoms == 2
    assert dump.column("vx").tolist() == [[0.1, 0.0]]


def test_time_before_timestep_as_lammps_writes_it(tmp_path):
    snap = ("ITEM: TIME\n{t}\nITEM: TIMESTEP\n{s}\nITEM: NUMBER OF ATOMS\n1\n"
            "ITEM: BOX BOUNDS pp ff pp\n0 4\n0 9\n-0.5 0.5\nITEM: ATOMS id type radius x y vx vy\n"
            "1 1 0.5 1 {s} 0.1 0 \n")
    text = snap.format(t=0.5, s=5) + snap.format(t=0.6, s=6)
    path = tmp_path / "d.lammpstrj"
    path.write_text(text)
    dump = read_dump(path)
    assert dump.times.tolist() == [0.5, 0.6] and dump.timesteps.tolist() == [5, 6]
    assert dump.column("y").ravel().tolist() == [5.0, 6.0]
    path.write_text(text + "ITEM: TIME\n0.7\n")  # cut right after the next snapshot's time
    with pytest.raises(DumpError, match="snapshot 2 is truncated"):
        read_dump(path)


def test_missing_columns_are_named(tmp_path):
    path, *_ = _dump(tmp_path, columns=("id", "type", "radius", "x", "y", "vx"))
    with pytest.raises(DumpError, match=r"missing column\(s\) vy"):
        read_dump(path)


def test_truncated_last_snapshot_names_file_and_snapshot(tmp_path):
    path, *_ = _dump(tmp_path)
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) - 37])  # cut inside the last atom block
    with pytest.raises(DumpError, match=r"w\.lammpstrj: snapshot 3 \(step 3000\) is truncated"):
        read_dump(path)


def test_truncated_gzip_is_a_clear_error(tmp_path):
    path, *_ = _dump(tmp_path, "w.lammpstrj.gz")
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(DumpError, match="truncated or corrupt gzip"):
        read_dump(path)


def test_corrupt_value_and_empty_window(tmp_path):
    path, *_ = _dump(tmp_path)
    text = path.read_text().splitlines()
    text[-3] = text[-3].replace(text[-3].split()[4], "abc", 1)
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(DumpError, match="corrupt atom data"):
        read_dump(path)
    empty = tmp_path / "empty.lammpstrj"
    empty.write_text("")
    with pytest.raises(DumpError, match="empty window"):
        read_dump(empty)
    short, *_ = _dump(tmp_path, "short.lammpstrj", n_snap=3)
    with pytest.raises(DumpError, match="3 snapshot.*expected 60"):
        read_dump(short, expected_snapshots=60)


def test_case_cli_end_to_end(tmp_path):
    bed = SyntheticBed()
    case = write_case(tmp_path / "case", bed, report_times=(10.0, 20.0, 30.0, 40.0),
                      t_end=200.0, gz=True)
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "analysis", "case", str(case), "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "window 4/4" in proc.stderr  # progress is shown
    prof = pd.read_csv(out / "profiles.csv")
    assert sorted(prof["t"].unique()) == [10.0, 20.0, 30.0, 40.0]
    lay = pd.read_csv(out / "layer.csv")
    # prescribed field: v = v_slip + gdot y, uniform stress (10, 9, -3)
    assert lay["v_slip"].to_numpy() == pytest.approx(0.5 + 0.2 * 0.5, abs=0.01)
    steady = pd.read_csv(out / "steady.csv").iloc[0]
    assert steady["mu_bulk"] == pytest.approx(3.0 / 9.5, abs=0.002)
    assert steady["N1_over_P_bulk"] == pytest.approx(1.0 / 9.5, abs=0.002)
    assert steady["I_bulk"] == pytest.approx(0.2 / np.sqrt(9.5), rel=0.03)
    assert steady["phi_bulk"] == pytest.approx(np.pi / 4, abs=0.02)
    assert steady["is_steady"] == 1
    # series.dat carries a 0.1-frequency oscillation in KE and com_y
    assert steady["com_y_verdict"] == "dominant peak"
    assert steady["com_y_f_peak"] == pytest.approx(0.1, abs=0.002)
    assert steady["Re_hmax"] > 0
    spec = pd.read_csv(out / "spectrum.csv")
    assert list(spec.columns) == ["f", "A_com_y", "A_h_bulk", "A_ke"]


def test_case_with_a_truncated_dump_writes_nothing(tmp_path):
    case = write_case(tmp_path / "case", SyntheticBed(), report_times=(10.0, 20.0), t_end=100.0)
    path = case / "dumps" / "window_t20.lammpstrj"
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) - 100])
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "analysis", "case", str(case), "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "window_t20.lammpstrj: snapshot 59" in proc.stderr
    assert not out.exists()


def test_bad_settings_are_named_before_work(tmp_path):
    case = write_case(tmp_path / "case", SyntheticBed(), report_times=(10.0,), t_end=50.0)
    with pytest.raises(ValueError, match="strip thickness must be > 0"):
        analyse_case(case, CaseSettings(thickness=-1.0))
    with pytest.raises(ValueError, match=r"e_n must be in \(0, 1\]"):
        analyse_case(case, CaseSettings(e_n=1.5))
    with pytest.raises(ValueError, match="bulk range"):
        analyse_case(case, CaseSettings(bulk=(0.9, 0.1)))
    with pytest.raises(FileNotFoundError, match="no window_t"):
        analyse_case(tmp_path, CaseSettings(theta_deg=20.0, e_n=0.5))


def test_gzip_module_is_what_reads_gz(tmp_path):
    # the .gz reader must accept a file written by the standard gzip tool chain
    path, data, _ = _dump(tmp_path, "plain.lammpstrj")
    gz = tmp_path / "window.lammpstrj.gz"
    gz.write_bytes(gzip.compress(path.read_bytes()))
    np.testing.assert_allclose(read_dump(gz).data, data, rtol=1e-8)


def test_ave_chunk_reader_blocks_and_truncation(tmp_path):
    from analysis.chunks import read_ave_chunk

    head = ("# Chunk-averaged data for fix profile and group flow\n"
            "# Timestep Number-of-chunks Total-count\n"
            "# Chunk Coord1 Ncount density/number density/mass vx vy\n")
    block = "{s} 2 20\n  1 0.5 10 1 0.78 0.1 0\n  2 1.5 10 1 0.77 0.3 0\n"
    path = tmp_path / "chunks.dat"
    path.write_text(head + block.format(s=1000) + block.format(s=2000))
    blocks = read_ave_chunk(path)
    assert sorted(blocks) == [1000, 2000]
    assert blocks[2000]["vx"].tolist() == [0.1, 0.3]
    path.write_text(head + block.format(s=1000) + "2000 2 20\n  1 0.5 10 1 0.78 0.1 0\n")
    with pytest.raises(ValueError, match="block at step 2000 is truncated"):
        read_ave_chunk(path)
