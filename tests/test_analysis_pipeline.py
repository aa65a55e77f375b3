"""End to end on real DEM output: lammps_inputs' settle + chute (tiny bed) -> analysis case.

Checks the DEM -> analysis contract on the real files, and two physical facts no synthetic
input can show: (1) LAMMPS's own chunk profile in chunks.dat equals our centre-binned numbers to
its printed precision, while the partial-area ones differ a little; (2) the contact stress
from the per-atom virial (pressure x area in 2D) obeys the y-momentum balance
sigma_yy(y) = rho_p g cos(theta) int_y^h phi dy (Eq. 3) on average over the layer.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from analysis.bulk_series import bulk_height_series, read_density_series

THETA = 28.0
# dense h_bulk vs layer.csv on this tiny bed (h ~ 10 d, 6 bins in the bulk), measured 0.9 %
# and 1.3 % with the same band (centre-binned vs partial-area phi), 0.8 % and 3.1 % with
# the band from h_bulk instead of h_max (one dilute top bin in or out of 6 moves phi_bulk
# by up to ~5 %); the tolerances leave room for other seeds / LAMMPS builds
TOL_WEIGHTING = 0.02
TOL_BAND = 0.05


def _run(args, timeout):
    proc = subprocess.run([sys.executable, *args], capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(args)} failed:\n{proc.stderr[-3000:]}"
    return proc


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    root = tmp_path_factory.mktemp("pipeline")
    bed, case, out = root / "bed", root / "case", root / "out"
    _run(["-m", "lammps_inputs", "settle", "--e-n", "0.5", "--size", "tiny", "--seed", "3",
          "--var", "t_settle_min=2", "--out", str(bed), "--quiet"], timeout=180)
    _run(["-m", "lammps_inputs", "chute", "--bed", str(bed), "--theta", str(THETA),
          "--t-final", "20", "--report-times", "10,20", "--stress", "--chunks",
          "--out", str(case), "--quiet"], timeout=180)
    proc = _run(["-m", "analysis", "case", str(case), "--out", str(out),
                 ], timeout=120)
    return out, proc.stderr, case


@pytest.mark.timeout(400)
def test_real_dem_case_produces_every_table(analysed):
    out, log, _ = analysed
    for name in ("profiles", "layer", "timeseries", "spectrum", "steady", "chunk_check"):
        frame = pd.read_csv(out / f"{name}.csv")
        assert len(frame) > 0, name
    steady = pd.read_csv(out / "steady.csv").iloc[0]
    assert steady["theta_deg"] == THETA and steady["e_n"] == 0.5  # taken from run.json
    layer = pd.read_csv(out / "layer.csv")
    assert (layer["has_contact_stress"] == 1).all()
    assert (layer["v_avg"] > 0).all() and (layer["I_bulk"] > 0).all()
    assert "window 2/2" in log


@pytest.mark.timeout(400)
def test_lammps_chunks_equal_our_centre_binning_partial_areas_differ(analysed):
    out, _, _ = analysed
    check = pd.read_csv(out / "chunk_check.csv")
    occupied = check["n_disks_lammps"] > 0
    # chunks.dat prints 6 significant digits
    np.testing.assert_allclose(check["n_disks_centre"], check["n_disks_lammps"], rtol=1e-5)
    np.testing.assert_allclose(check["density_mass_centre"], check["density_mass_lammps"],
                               rtol=1e-5, atol=1e-9)
    vmax = check["vx_lammps"].abs().max()
    np.testing.assert_allclose(check["vx_centre_number"][occupied],
                               check["vx_lammps"][occupied], rtol=1e-5, atol=1e-5 * vmax)
    inner = check[occupied & (check["n_disks_lammps"] > 5)]
    diff = (inner["vx_partial"] - inner["vx_lammps"]).abs()
    assert diff.max() > 0  # a different weighting ...
    assert diff.max() < 0.1 * vmax  # ... but close in the dense part of the layer


@pytest.mark.timeout(400)
def test_contact_stress_obeys_the_y_momentum_balance(analysed):
    out, _, _ = analysed
    prof = pd.read_csv(out / "profiles.csv")
    ratios = []
    for _, q in prof.groupby("t"):
        phi = q["phi"].to_numpy()
        weight_above = phi[::-1].cumsum()[::-1] - 0.5 * phi  # int_{y_mid}^{top} phi dy
        predicted = math.cos(math.radians(THETA)) * weight_above
        ratios.append(q["sigma_yy"].to_numpy()[1:].sum() / predicted[1:].sum())
    ratio = float(np.mean(ratios))
    print(f"\nsum sigma_yy / sum cos(theta) int phi dy over strips >= 1: {ratios} mean {ratio:.3f}")
    # a sign error, a missing 1/area or a factor 2 in the virial would miss this by >= 2x;
    # a tiny bed over 6-time-unit windows oscillates vertically by ~10-20 %
    assert 0.7 < ratio < 1.3


@pytest.mark.timeout(400)
def test_dense_h_bulk_agrees_with_the_window_averages_of_layer_csv(analysed):
    out, _, case = analysed
    steady = pd.read_csv(out / "steady.csv").iloc[0]
    assert steady["h_bulk_series_source"] == "density_series.dat"
    layer = pd.read_csv(out / "layer.csv")
    series = pd.read_csv(out / "timeseries.csv")
    check = pd.read_csv(out / "chunk_check.csv")
    dens = read_density_series(case / "density_series.dat")
    area_per_length = float(dens.phi[0].sum())  # all disks binned (the DEM test checks it)
    for _, row in layer.iterrows():
        in_window = (series["t"] > row["t"] - 5.95).to_numpy() & (series["t"] <= row["t"] + 1e-9)
        assert in_window.sum() == 60  # the dump window's own 60 snapshot times
        # 1. the same 60 profiles as chunks.dat (same bins, same snapshots): window mean equal
        mean_phi = dens.phi[in_window].mean(axis=0)
        lammps = check.loc[check["t"] == row["t"], "density_mass_lammps"].to_numpy()
        n = min(lammps.size, mean_phi.size)
        np.testing.assert_allclose(mean_phi[:n], lammps[:n], rtol=2e-6, atol=1e-7)
        # 2. same band as layer.csv (h = h_max): only centre vs partial-area weighting differ
        same_band = bulk_height_series(mean_phi[None, :], dens.y_mid, area_per_length,
                                       np.array([row["h_max"]]),
                                       band_height=np.array([row["h_max"]])).h_bulk[0]
        # 3. the dense series itself (band from h_bulk, per snapshot), averaged over the window
        dense = float(series.loc[in_window, "h_bulk"].mean())
        print(f"\nt = {row['t']:g}: layer.csv h_bulk {row['h_bulk']:.4f}, dense profile with "
              f"h_max band {same_band:.4f}, dense series mean {dense:.4f}")
        assert same_band == pytest.approx(row["h_bulk"], rel=TOL_WEIGHTING)
        assert dense == pytest.approx(row["h_bulk"], rel=TOL_BAND)
