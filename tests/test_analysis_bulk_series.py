"""Dense h_bulk(t) from density_series.dat (analysis.bulk_series) on known profiles.

A uniform layer of solids fraction phi_b(t) holding a fixed area per length a fills bins
[0, h) with h = a / phi_b exactly (the top bin partly): its mass-equivalent height is h, and
the bulk band [0.2 h, 0.8 h] lies in full bins, so the fixed point must return h(t) to
rounding, whatever its start guess, dilute disks above the layer included.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.bulk_series import bulk_height_series, read_density_series
from analysis.case import CaseSettings, analyse_case
from analysis.series import amplitude_spectrum
from analysis.synthetic import SyntheticBed, write_case
from chuteflow.dem_files import DENSITY_SERIES as DENSITY_FILE
from chuteflow.dumps import read_dump


def uniform_layer(area_per_length: float, phi_b: np.ndarray, n_bins: int,
                  dilute: float = 0.0) -> np.ndarray:
    """phi[t, k] of a layer at phi_b(t) up to h = a / phi_b, ``dilute`` above it."""
    h = area_per_length / phi_b
    lo = np.arange(n_bins)[None, :]
    filled = np.clip(h[:, None] - lo, 0.0, 1.0)  # covered part of each unit bin
    return phi_b[:, None] * filled + dilute * (1.0 - filled)


def write_density_file(path, steps, phi) -> None:
    """The LAMMPS fix ave/chunk format of density_series.in (compressed: occupied bins)."""
    lines = ["# Chunk-averaged data for fix density_series and group flow",
             "# Timestep Number-of-chunks Total-count",
             "# Chunk OrigID Coord1 Ncount density/mass"]
    for step, row in zip(steps, phi, strict=True):
        occupied = np.flatnonzero(row > 0)
        lines.append(f"{step} {occupied.size} 0")
        lines += [f"  {i + 1} {k + 1} {k + 0.5} 0 {row[k]:.17g}"
                  for i, k in enumerate(occupied)]
    path.write_text("\n".join(lines) + "\n")


def test_fixed_point_returns_the_height_of_an_oscillating_uniform_layer():
    t = np.arange(0.0, 100.0, 0.1)
    phi_b = 0.80 + 0.04 * np.sin(2 * np.pi * 0.1 * t)  # known phi_bulk(t)
    a = 20.0  # area per length: h between 23.8 and 26.3
    phi = uniform_layer(a, phi_b, 40, dilute=0.01)
    for start in (np.full(t.size, 12.0), np.full(t.size, 35.0), a / phi_b):
        got = bulk_height_series(phi, np.arange(40) + 0.5, a, start)
        np.testing.assert_allclose(got.phi_bulk, phi_b, rtol=1e-13)
        np.testing.assert_allclose(got.h_bulk, a / phi_b, rtol=1e-13)
        assert got.n_two_cycles == 0 and got.iterations <= 6
    # the oscillation comes back in the spectrum at its own frequency and amplitude
    freq, amp = amplitude_spectrum(got.h_bulk, 0.1)
    k = int(np.argmax(amp[1:])) + 1
    assert freq[k] == pytest.approx(0.1)
    expected = 0.5 * (a / 0.76 - a / 0.84)  # half the peak-to-peak of a / phi_b
    assert amp[k] == pytest.approx(expected, rel=0.02)  # non-sinusoidal 1/phi: small harmonics


def test_the_band_follows_h_bulk_not_a_given_height():
    a, phi_b = 20.0, np.array([0.8])
    phi = uniform_layer(a, phi_b, 60, dilute=0.05)  # dilute top: h_max far above h_bulk
    fixed = bulk_height_series(phi, np.arange(60) + 0.5, a, np.array([50.0]))
    assert fixed.h_bulk[0] == pytest.approx(25.0, rel=1e-13)
    banded = bulk_height_series(phi, np.arange(60) + 0.5, a, np.array([50.0]),
                                band_height=np.array([50.0]))
    assert banded.h_bulk[0] > 30.0  # band [10, 40] takes in the dilute top


def test_bad_profiles_are_refused_with_the_reason(tmp_path):
    y = np.arange(5) + 0.5
    with pytest.raises(ValueError, match="no bin centre lies in the bulk"):
        bulk_height_series(np.full((1, 5), 0.8), y, 0.1, np.array([0.1]))
    with pytest.raises(ValueError, match="bulk solids fraction is 0"):
        bulk_height_series(np.zeros((1, 5)), y, 3.0, np.array([4.0]))
    with pytest.raises(ValueError, match=r"phi must be \(times, bins\)"):
        bulk_height_series(np.zeros((2, 5)), y, 3.0, np.array([4.0]))
    bad = tmp_path / "bad.dat"
    bad.write_text("# a\n# b\n# Chunk OrigID Coord1 Ncount density/mass\n0 2 10\n  1 1 0.5 5 0.8\n")
    with pytest.raises(ValueError, match="truncated"):
        read_density_series(bad)


def test_reader_puts_compressed_bins_back_on_the_grid(tmp_path):
    phi = np.array([[0.8, 0.0, 0.7, 0.1], [0.9, 0.85, 0.0, 0.0]])
    path = tmp_path / DENSITY_FILE
    write_density_file(path, [0, 1000], phi)
    prof = read_density_series(path)
    np.testing.assert_array_equal(prof.steps, [0, 1000])
    np.testing.assert_array_equal(prof.phi, phi)
    np.testing.assert_array_equal(prof.y_mid, np.arange(4) + 0.5)


def _area_per_length(case):
    dump = read_dump(case / "dumps" / "window_t10.lammpstrj", expected_snapshots=60)  # first
    flow = dump.column("type")[0] == 1
    return float(np.sum(math.pi * dump.column("radius")[0][flow] ** 2)) / dump.box_length_x()


def test_case_uses_density_series_and_old_folders_fall_back_to_2_com_y(tmp_path):
    case = write_case(tmp_path / "case", SyntheticBed(), report_times=(10.0, 20.0), t_end=60.0)
    quiet = {"progress": lambda _msg: None}
    old = analyse_case(case, CaseSettings(), **quiet)  # (d): no density_series.dat
    assert old.steady["h_bulk_series_source"].iloc[0] == "2*com_y"
    np.testing.assert_allclose(old.timeseries["h_bulk"], 2 * old.timeseries["com_y"])
    assert "phi_bulk" not in old.timeseries

    t = old.timeseries["t"].to_numpy()
    a = _area_per_length(case)
    phi_b = 0.78 + 0.03 * np.sin(2 * np.pi * 0.2 * t)
    write_density_file(case / DENSITY_FILE, np.rint(t / 1e-4).astype(int),
                       uniform_layer(a, phi_b, 30))
    new = analyse_case(case, CaseSettings(), **quiet)
    assert new.steady["h_bulk_series_source"].iloc[0] == DENSITY_FILE
    np.testing.assert_allclose(new.timeseries["h_bulk"], a / phi_b, rtol=1e-12)
    np.testing.assert_allclose(new.timeseries["phi_bulk"], phi_b, rtol=1e-12)
    in_window = t >= new.steady["spectrum_t_start"].iloc[0]
    assert new.steady["delta_h_bulk"].iloc[0] == pytest.approx(np.ptp(a / phi_b[in_window]))
    assert new.steady["h_bulk_f_peak"].iloc[0] == pytest.approx(0.2, abs=0.005)
    # com_y is untouched: its spectrum is no longer half of h_bulk's
    ratio = new.spectrum["A_com_y"] / new.spectrum["A_h_bulk"]
    assert not np.allclose(ratio[1:], 0.5)

    short = case / DENSITY_FILE  # a density file that does not match series.dat is refused
    write_density_file(short, [0, 1000], uniform_layer(a, phi_b[:2], 30))
    with pytest.raises(ValueError, match="2 profiles but series.dat has"):
        analyse_case(case, CaseSettings(), **quiet)


def test_a_band_flipping_between_two_bin_sets_gives_the_mean_of_the_two_heights():
    # a dilute bin at y = 1.5 next to the base: h = 7 takes it in (phi_bulk 0.7, h -> 8),
    # h = 8 leaves it out (phi_bulk 0.8, h -> 7); no h is a fixed point between them
    phi = np.array([[0.8, 0.3, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8, 0.1]] * 2)
    got = bulk_height_series(phi, np.arange(10) + 0.5, 5.6, np.array([7.0, 12.0]))
    assert got.n_two_cycles == 2
    np.testing.assert_allclose(got.h_bulk, 7.5, rtol=1e-14)
