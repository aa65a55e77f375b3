"""Slip from the dense series: the DEM writes the base strip's mass-weighted velocity
at every series step (series.dat v_slip, n_slip), the analysis fits v_ss (1 - exp(-t / t_s))
to it, and the continuum can take the series itself as its base velocity.

The dense v_slip counts whole disks by centre in 0 <= y <= 1; layer.csv's v_slip is the
partial-area strip [0, 1) of the window. They are cross-checked on a real tiny LAMMPS run:
per snapshot, the series must be the centre-binned strip of the dumps to print precision;
per window, the dense mean must lie within the stated bound of the partial-area value.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import layer, synthetic
from analysis.case import CaseSettings, analyse_case, write_case
from analysis.series import read_series
from chuteflow.dumps import read_dump, write_dump
from chuteflow.observables import SLIP_STRIP
from continuum.scene import SceneError, load_scene
from continuum.slip import bin_series, slip_velocity
from continuum.stepping import Integrator, layer_average
from lammps_inputs.runner import chute

T_FINAL, REPORTS = 24.0, (12.0, 24.0)


def centre_strip_velocity(dump_path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, mass-weighted vx, count) of the flowing disks centred in the base strip, per
    snapshot of a dump window: the definition of series.dat v_slip, computed from the dump."""
    dump = read_dump(dump_path, expected_snapshots=60)
    flowing = dump.column("type")[0] == 1
    y = dump.column("y")[:, flowing]
    inside = (y >= SLIP_STRIP[0]) & (y <= SLIP_STRIP[1])
    mass = math.pi * dump.column("radius")[:, flowing] ** 2 * inside
    count = inside.sum(axis=1)
    v = (mass * dump.column("vx")[:, flowing]).sum(axis=1) / np.where(count, mass.sum(1), 1)
    return dump.times, v, count


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory, tiny_bed):
    root = tmp_path_factory.mktemp("dense_slip")
    chute(root / "theta28", tiny_bed, theta=28, t_final=T_FINAL, report_times=REPORTS,
          progress=False)
    return root / "theta28"


@pytest.mark.timeout(200)
def test_lammps_series_is_the_centre_binned_base_strip_of_the_dumps(tiny_run):
    series = read_series(tiny_run / "series.dat", ("time", "v_slip", "n_slip"))
    assert np.isfinite(series["v_slip"]).all() and (series["n_slip"] >= 0).all()
    for report in REPORTS:
        times, v, count = centre_strip_velocity(tiny_run / f"dumps/window_t{report:g}.lammpstrj")
        rows = series.set_index(np.round(series["time"], 6)).loc[np.round(times, 6)]
        np.testing.assert_array_equal(rows["n_slip"].to_numpy(), count)
        # dumps print 9 digits, series.dat 10: the same sums to ~1e-8
        np.testing.assert_allclose(rows["v_slip"].to_numpy(), v, atol=1e-7, rtol=1e-6)


@pytest.mark.timeout(200)
def test_window_means_agree_with_the_partial_area_strip_within_the_bound(tiny_run):
    """Bound: both strips average the same first layer of disks, by centre in [0, 1] or by
    area in [0, 1) (which also weighs disks centred up to a radius below 0 or above 1); their
    weight-averaged heights differ by less than half a strip, so the values differ by at most
    half the shear across one strip, |v(strip 1) - v(strip 0)| / 2 of the profile, plus three
    standard errors of the dense window mean (60 snapshots). Measured: 0.06-0.14 of the
    shear on this tiny bed, 0.04-0.08 on the small bed at 38 deg, e_n = 0.1, t = 100-300."""
    tables = analyse_case(tiny_run, CaseSettings(), progress=lambda _m: None)
    dense = tables.timeseries
    assert {"v_slip", "n_slip"} <= set(dense.columns)
    for _, row in tables.layer.iterrows():
        window = dense[(dense["t"] > row["t"] - 6.0 + 1e-9) & (dense["t"] <= row["t"] + 1e-9)]
        assert len(window) == 60
        prof = tables.profiles[tables.profiles["t"] == row["t"]]
        shear = abs(float(prof["vx"].iloc[1] - prof["vx"].iloc[0]))
        error = float(window["v_slip"].std(ddof=1)) / math.sqrt(len(window))
        diff = abs(float(window["v_slip"].mean()) - float(row["v_slip"]))
        assert diff <= 0.5 * shear + 3 * error, (row["t"], diff, shear, error)
    steady = tables.steady.iloc[0]
    assert steady["slip_fit_source"] == "dense"


def exponential_with_noise(t: np.ndarray, v_ss: float, t_s: float, sd: float, phi: float,
                           rng: np.random.Generator) -> np.ndarray:
    """v_ss (1 - exp(-t / t_s)) plus AR(1) noise of standard deviation sd and lag-1
    correlation phi (DEM snapshots 0.1 apart are correlated)."""
    noise = np.empty(t.size)
    noise[0] = rng.normal(0.0, sd)
    kicks = rng.normal(0.0, sd * math.sqrt(1 - phi**2), t.size)
    for k in range(1, t.size):
        noise[k] = phi * noise[k - 1] + kicks[k]
    return layer.slip_law(t, v_ss, t_s) + noise


def test_dense_fit_recovers_v_ss_and_t_s_within_its_errors_for_correlated_noise():
    t = np.arange(0.0, 300.0 + 1e-9, 0.1)
    pulls, inflations = [], []
    for seed in range(20):
        v = exponential_with_noise(t, 2.0, 30.0, 0.3, 0.9, np.random.default_rng(seed))
        fit = layer.fit_slip_dense(t, v)
        assert fit.determined, fit.reason
        pulls += [(fit.v_ss - 2.0) / fit.v_ss_err, (fit.t_s - 30.0) / fit.t_s_err]
        inflations.append(fit.inflation)
        assert -1 < fit.corr < 1 and fit.n_points == t.size
    pulls = np.abs(pulls)
    assert pulls.max() < 3.5
    assert 0.5 <= np.mean(pulls < 1) <= 0.9  # ~68 % within 1 sigma: honest errors
    # AR(1): 1 + 2 sum phi^k = (1 + phi) / (1 - phi) = 19 samples per independent one
    assert np.median(inflations) == pytest.approx(19, rel=0.35)
    white = layer.fit_slip_dense(t, exponential_with_noise(t, 2.0, 30.0, 0.3, 0.0,
                                                           np.random.default_rng(1)))
    assert white.inflation < 1.3
    assert white.scatter == pytest.approx(1.96 * 0.3 / 2.0, rel=0.15)  # 95 % of |N(0, 0.3)|


def test_rows_without_a_disk_in_the_strip_are_left_out():
    t = np.arange(0.0, 100.0, 0.1)
    v = exponential_with_noise(t, 1.0, 5.0, 0.05, 0.0, np.random.default_rng(3))
    n = np.full(t.size, 12)
    n[::7] = 0
    v_written = np.where(n > 0, v, 0.0)  # the DEM writes 0 for an empty strip
    full = layer.fit_slip_dense(t[n > 0], v[n > 0])
    masked = layer.fit_slip_dense(t, v_written, n)
    assert masked.v_ss == full.v_ss and masked.t_s == full.t_s
    with pytest.raises(ValueError, match="rows with a disk in the base strip"):
        layer.fit_slip_dense(t, np.zeros(t.size), np.zeros(t.size))


def synthetic_case(folder: Path, slip=None, reports=(10.0, 20.0, 30.0)) -> Path:
    """A synthetic case whose report windows carry slip(T) in strip 0 and whose series.dat
    carries the dense slip(t) (``slip`` None: an old folder without the dense columns)."""
    bed = synthetic.SyntheticBed(box_length=10, n_rows=10, seed=4)
    case = synthetic.write_case(folder, bed, report_times=reports, t_end=40.0, slip=slip)
    rng = np.random.default_rng(5)
    window_slip = slip or (lambda t: 0.6 * (1 - np.exp(-t / 1.5)))
    radii = None
    for report in reports:
        # strip 0's velocity is v_slip + gdot * 0.5: take gdot / 2 off to give it slip(T)
        speed = float(window_slip(np.array(report))) - 0.1
        data = synthetic.snapshots(replace(bed, v_slip=speed), 60, rng)
        radii = data[0, :, 2].copy() if radii is None else radii
        data[:, :, 2] = radii  # the same disks in every window, as in a real run
        times = report - 0.1 * np.arange(59, -1, -1)
        write_dump(case / "dumps" / f"window_t{report:g}.lammpstrj",
                   np.rint(times / 1e-4).astype(int), times,
                   ((0.0, bed.box_length), (-2.0, bed.n_rows + 5.0)), synthetic.DUMP_COLUMNS,
                   data)
    return case


def test_a_slip_steady_before_the_first_report_time_is_now_determined(tmp_path):
    """t_s = 1.5: both report windows (t = 10, 20) already see v_ss, and two points cannot
    fit two parameters (the twin then ran without slip); the dense series from t = 0 fixes
    both and recovers (v_ss, t_s)."""
    rng = np.random.default_rng(8)

    def slip(t):
        return layer.slip_law(t, 0.6, 1.5) + rng.normal(0.0, 0.02, np.shape(t))

    old = analyse_case(synthetic_case(tmp_path / "old", reports=(10.0, 20.0)), CaseSettings(),
                       progress=lambda _m: None).steady.iloc[0]
    assert old["slip_fit_source"] == "report windows"
    assert old["slip_fit_ok"] == 0 and "at least 3 report times" in old["slip_fit_reason"]

    case = synthetic_case(tmp_path / "new", slip, reports=(10.0, 20.0))
    tables = analyse_case(case, CaseSettings(), progress=lambda _m: None)
    new = tables.steady.iloc[0]
    assert new["slip_fit_source"] == "dense" and new["slip_fit_ok"] == 1, new["slip_fit_reason"]
    assert abs(new["v_ss"] - 0.6) < 3 * new["v_ss_err"]
    assert abs(new["t_s"] - 1.5) < 3 * new["t_s_err"] and new["t_s_err"] < 0.3
    assert -1 < new["v_ss_t_s_corr"] < 1
    assert new["slip_scatter"] == pytest.approx(1.96 * 0.02 / 0.6, rel=0.2)
    out = tmp_path / "an"
    write_case(tables, out)
    ts = pd.read_csv(out / "timeseries.csv")
    assert ts["v_slip"].notna().all() and (ts["n_slip"] == 10).all()
    written = pd.read_csv(out / "steady.csv").iloc[0]
    for column in ("v_ss", "v_ss_err", "t_s", "t_s_err", "v_ss_t_s_corr", "slip_scatter"):
        assert written[column] == pytest.approx(new[column], rel=1e-12), column


# --------------------------------------------------------------------- continuum: slip series

def slip_scene(slip, t_final=200.0) -> dict:
    return {"angle": 28, "e_n": 0.5, "bed": {"h_min": 10.0},
            "effects": {"rheology": "jfp", "n1": False, "slip": slip},
            "numerics": {"elements": 20, "t_final": t_final, "stop_at_steady": False,
                         "report_times": [5.0, 20.0, 60.0, t_final]},
            "outputs": {"progress": False}}


def write_slip_csv(path: Path, t: np.ndarray, v: np.ndarray, extra: str = "") -> Path:
    lines = ["t,v_slip" + (",n_slip" if extra else "")]
    tail = f",{extra}" if extra else ""
    lines += [f"{a:.10g},{b:.10g}{tail}" for a, b in zip(t, v, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.timeout(120)
def test_continuum_with_a_series_of_the_exponential_reproduces_the_exponential(tmp_path):
    t = np.arange(0.0, 150.0 + 1e-9, 0.1)  # ends before t_final: the last value is held
    path = write_slip_csv(tmp_path / "slip.csv", t, layer.slip_law(t, 4.0, 10.0), "12")
    exponential = load_scene(slip_scene({"exponential": {"v_ss": 4.0, "t_s": 10.0}}))
    series = load_scene(slip_scene({"series": {"file": str(path), "bin": 1.0}}))
    assert series.slip.file == str(path) and series.slip.bin == 1.0
    # bins of w = 1 interpolated linearly: the bin mean is off by w^2 |v''| / 24 and the chord
    # by w^2 |v''| / 8, at most w^2 v_ss / (6 t_s^2) with |v''| <= v_ss / t_s^2
    late = np.linspace(0.5, 150.0, 400)
    got = [slip_velocity(series.slip, x) for x in late]
    np.testing.assert_allclose(got, layer.slip_law(late, 4.0, 10.0), rtol=0,
                               atol=4.0 / (6 * 10.0**2))
    assert slip_velocity(series.slip, 500.0) == pytest.approx(4.0, rel=1e-6)  # held
    runs = [Integrator(sc).run() for sc in (exponential, series)]
    for a, b in zip(*(r.snapshots for r in runs), strict=True):
        assert a.t == b.t
        assert layer_average(runs[1].layer, b.v) == pytest.approx(
            layer_average(runs[0].layer, a.v), rel=5e-3, abs=5e-3)


def test_bin_series_means_and_keeps_the_first_row():
    t = np.arange(0.0, 3.0, 0.5)
    v = np.arange(6.0)
    bt, bv = bin_series(t, v, 1.0)
    np.testing.assert_allclose(bt, [0.0, 0.25, 1.25, 2.25])
    np.testing.assert_allclose(bv, [0.0, 0.5, 2.5, 4.5])
    assert bin_series(t, v, 0.0) == (t, v)


@pytest.mark.parametrize("problem, text, expect", [
    ("missing", None, "slip series file not found"),
    ("columns", "t,v\n0,1\n", "lacks column(s) v_slip"),
    ("number", "t,v_slip\n0,1\n1,abc\n", "column v_slip, data row 2"),
    ("finite", "t,v_slip\n0,1\n1,inf\n", "not finite"),
    ("order", "t,v_slip\n0,1\n2,1\n1,1\n", "increase strictly"),
    ("empty", "t,v_slip,n_slip\n0,0,0\n", "no data row"),
    ("short", "t,v_slip\n0,1\n1\n", "fewer or more fields"),
])
def test_a_bad_series_file_is_refused_naming_it(tmp_path, problem, text, expect):
    path = tmp_path / f"{problem}.csv"
    if text is not None:
        path.write_text(text)
    with pytest.raises(SceneError, match=r"effects\.slip\.series\.file") as err:
        load_scene(slip_scene({"series": {"file": str(path)}}))
    assert str(path) in str(err.value) and expect in str(err.value)


def test_series_keys_are_checked(tmp_path):
    path = write_slip_csv(tmp_path / "s.csv", np.arange(3.0), np.ones(3))
    with pytest.raises(SceneError, match="bin = -1: must be >= 0"):
        load_scene(slip_scene({"series": {"file": str(path), "bin": -1}}))
    with pytest.raises(SceneError, match="unknown slip key"):
        load_scene(slip_scene({"series": {"file": str(path), "column": "v"}}))


# ----------------------------------------------------------------------------- the bridge

def test_bridge_gives_the_scene_the_dense_series(tmp_path):
    from compare.scene import SLIP_SERIES_BIN, compose_scene

    template = Path(__file__).resolve().parents[1] / "config" / "scenes" / "mk_n1.yaml"
    rng = np.random.default_rng(2)
    for name, slip in (("new", lambda t: layer.slip_law(t, 0.6, 8.0)
                        + rng.normal(0, 0.02, np.shape(t))), ("old", None)):
        case = synthetic_case(tmp_path / name, slip)
        run = json.loads((case / "run.json").read_text())
        run.pop("theta_deg")
        run.update(kind="chute", theta=24.0, t_final=40.0)
        (case / "run.json").write_text(json.dumps(run))
        write_case(analyse_case(case, CaseSettings(), progress=lambda _m: None), case / "an")
    result = compose_scene(template, tmp_path / "new", tmp_path / "new" / "an", "paper",
                           slip="series")
    slip = result.scene.slip
    assert slip.kind == "series" and slip.bin == SLIP_SERIES_BIN
    assert slip.file == str(tmp_path / "new" / "an" / "timeseries.csv")
    assert slip.t[0] == 0.0 and slip.t[-1] == pytest.approx(40.0)  # t = 40 alone in its bin
    assert slip_velocity(slip, 30.0) == pytest.approx(layer.slip_law(30.0, 0.6, 8.0), abs=0.02)
    assert "dense series" in result.text
    with pytest.raises(ValueError, match="lacks column.s. v_slip.*rerun the DEM"):
        compose_scene(template, tmp_path / "old", tmp_path / "old" / "an", "paper",
                      slip="series")


def test_compare_slip_config_key_is_checked():
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "workflow" / "lib"))
    import config_checks

    assert config_checks.compare_slip({"compare": {"scene": "mk_n1"}}) == "dem"
    for value in config_checks.COMPARE_SLIP:
        assert config_checks.compare_slip({"compare": {"slip": value}}) == value
    with pytest.raises(config_checks.ConfigError, match=r"^config key compare\.slip = 'fit'"):
        config_checks.compare_slip({"compare": {"slip": "fit"}})
