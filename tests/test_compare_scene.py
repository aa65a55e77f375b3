"""The DEM-to-continuum bridge (`python -m compare scene`): a scene the continuum accepts, with
the DEM case's angle, e_n, mass-equivalent h_min and fitted slip; bad input refused before
anything is written; then one real (coarse) continuum run of the composed scene.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis import laws, synthetic
from analysis.case import CaseSettings, analyse_case, write_case
from analysis.fits import fit_rheology
from chuteflow.dumps import read_dump, write_dump
from compare.__main__ import main
from compare.scene import compose_scene, mass_per_width
from continuum.scene import load_scene

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / "config" / "scenes" / "mk_n1.yaml"
THETA, E_N, T_FINAL = 24.0, 0.5, 40.0
REPORTS = (10.0, 20.0, 30.0, 40.0)
V_SS, T_S = 0.6, 8.0  # slip of the synthetic case: v_slip(t) = V_SS (1 - exp(-t / T_S))


def write_dem_case(case_dir: Path, bed_dir: Path) -> Path:
    """A synthetic chute folder in the DEM contract: the same disks (radii) in every window,
    as in a real run, and a base slip growing as V_SS (1 - exp(-t / T_S))."""
    bed = synthetic.SyntheticBed(box_length=10, n_rows=10, seed=4)
    synthetic.write_case(case_dir, bed, report_times=REPORTS, t_end=T_FINAL)
    rng = np.random.default_rng(7)
    radii = None
    for report in REPORTS:
        slip = V_SS * (1.0 - math.exp(-report / T_S))
        data = synthetic.snapshots(replace(bed, v_slip=slip), 60, rng)
        radii = data[0, :, 2].copy() if radii is None else radii
        data[:, :, 2] = radii
        times = report - 0.1 * np.arange(59, -1, -1)
        write_dump(case_dir / "dumps" / f"window_t{report:g}.lammpstrj",
                   np.rint(times / 1e-4).astype(int), times,
                   ((0.0, bed.box_length), (-2.0, bed.n_rows + 5.0)), synthetic.DUMP_COLUMNS,
                   data)
    run = json.loads((case_dir / "run.json").read_text())
    run.pop("theta_deg")
    run.update(kind="chute", theta=THETA, e_n=E_N, t_final=T_FINAL, bed=str(bed_dir),
               report_times=list(REPORTS))
    (case_dir / "run.json").write_text(json.dumps(run, indent=1))
    bed_dir.mkdir(parents=True, exist_ok=True)
    (bed_dir / "run.json").write_text(json.dumps(
        {"kind": "settle", "e_n": E_N, "settled": {"h_max": 10.37, "ke": 1e-7, "time": 9.0}}))
    return case_dir


def write_fit(path: Path, e_n: str = "0.5", drop: tuple[str, ...] = ()) -> Path:
    """A fit file from `analysis.fits` on points made with the paper's e_n = 0.5 laws."""
    inertial = np.array([0.08, 0.15, 0.25, 0.4, 0.6, 0.9])
    rng = np.random.default_rng(1)
    frame = pd.DataFrame({
        "theta_deg": [20.0, 24, 28, 32, 36, 40],
        "I_bulk": inertial,
        "mu_bulk": laws.mu_mk(inertial, 0.24, 0.68, 0.22, 0.39) + rng.normal(0, 2e-3, 6),
        "phi_bulk": laws.phi_dilatancy(inertial, 0.82, 0.31, 1.0) + rng.normal(0, 1e-3, 6),
        "N1_over_P_bulk": laws.n1_over_p(inertial, 0.1, 0.43, -0.1, -0.06)
        + rng.normal(0, 2e-3, 6),
    })
    result = fit_rheology(frame, e_n, partial=True)
    for law in drop:
        result["rheology"].pop(law)
        result["fit_info"][law] = {"skipped": "fit needs more angles (test)"}
    path.write_text(yaml.safe_dump(result, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def dem(tmp_path_factory):
    root = tmp_path_factory.mktemp("bridge")
    case = write_dem_case(root / "case", root / "bed")
    tables = analyse_case(case, CaseSettings(), progress=lambda _: None)
    write_case(tables, root / "an")
    return root, case, root / "an", write_fit(root / "fit.yaml")


def cli(*args: str) -> subprocess.CompletedProcess:
    """The real command line, in a subprocess (used once per kind of call: it costs ~1.5 s)."""
    return subprocess.run([sys.executable, "-m", "compare", *args], capture_output=True,
                          text=True, cwd=REPO, timeout=120)


def run_main(capsys, *args: str) -> tuple[int, str]:
    """The same CLI in-process: exit code and stderr."""
    code = main(list(args))
    return code, capsys.readouterr().err


def test_mass_equivalent_height_equals_disk_area_from_the_dumps(dem):
    """h_bulk phi_bulk of layer.csv is the disk area per width; check it against the dumps."""
    root, case, an, _ = dem
    dump = read_dump(case / "dumps" / "window_t10.lammpstrj", ("type", "radius"))
    flowing = dump.column("type")[0] == 1
    area = float(np.sum(math.pi * dump.column("radius")[0][flowing] ** 2))
    mass = mass_per_width(pd.read_csv(an / "layer.csv"))
    assert mass == pytest.approx(area / dump.box_length_x(), rel=1e-9)


def test_scene_has_the_dem_angle_e_n_h_min_and_slip(dem, tmp_path):
    root, case, an, fit = dem
    out = tmp_path / "scene.yaml"
    proc = cli("scene", "--template", str(TEMPLATE), "--dem-case", str(case), "--analysis",
               str(an), "--fit", str(fit), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    scene = load_scene(out)
    steady = pd.read_csv(an / "steady.csv").iloc[0]
    fitted = yaml.safe_load(fit.read_text())["rheology"]
    assert scene.angle == THETA and scene.e_n == E_N
    assert scene.parameters == str(fit)
    assert scene.laws["mk"] == pytest.approx(fitted["mk"]["0.5"])
    phi_max = fitted["dilatancy"]["0.5"]["phi_max"]
    assert scene.phi_max == phi_max
    mass = mass_per_width(pd.read_csv(an / "layer.csv"))
    assert scene.h_min == pytest.approx(mass / phi_max, abs=1e-6)
    assert scene.slip.kind == "exponential"
    assert scene.slip.v_ss == steady["v_ss"] and scene.slip.t_s == steady["t_s"]
    # the analysis' v_slip is strip 0 (centre y = 0.5): V_SS + gdot / 2 with gdot = 0.2
    assert scene.slip.v_ss == pytest.approx(V_SS + 0.1, rel=0.02)
    assert scene.slip.t_s == pytest.approx(T_S, rel=0.2)
    assert scene.numerics["t_final"] == T_FINAL
    assert set(REPORTS) <= set(scene.numerics["report_times"])
    assert len(scene.numerics["report_times"]) == 100  # DEM times are on the dense grid too
    # the template's other choices survive
    template = load_scene(TEMPLATE)
    assert (scene.rheology, scene.n1, scene.dilation) == (
        template.rheology, template.n1, template.dilation)
    assert scene.numerics["elements"] == template.numerics["elements"]
    assert "bed.h_min: mass-equivalent" in out.read_text()


def test_settled_height_option_and_no_slip(dem):
    root, case, an, fit = dem
    result = compose_scene(TEMPLATE, case, an, fit, h_min="settled", slip="none")
    assert result.scene.h_min == 10.37 and result.scene.slip.kind == "none"


def test_fit_paper_takes_the_paper_table_and_says_when_it_lacks_a_law(dem, tmp_path):
    root, case, an, _ = dem
    scene = compose_scene(TEMPLATE, case, an, "paper").scene
    assert scene.parameters == "paper" and scene.laws["mk"]["c1"] == 0.68
    assert scene.h_min == pytest.approx(mass_per_width(pd.read_csv(an / "layer.csv")) / 0.82)
    linear = tmp_path / "linear.yaml"
    linear.write_text(TEMPLATE.read_text().replace("rheology: mk", "rheology: linear"))
    run = json.loads((case / "run.json").read_text())
    other = tmp_path / "case"
    other.mkdir()
    (other / "run.json").write_text(json.dumps({**run, "e_n": 0.1}))
    other_an = tmp_path / "an"
    other_an.mkdir()
    pd.read_csv(an / "steady.csv").assign(e_n=0.1).to_csv(other_an / "steady.csv", index=False)
    (other_an / "layer.csv").write_text((an / "layer.csv").read_text())
    with pytest.raises(ValueError, match=r"paper's table lacks .* linear"):
        compose_scene(linear, other, other_an, "paper")  # linear law only for e_n = 0.5


def test_slip_none_with_warning_when_the_dem_slip_fit_failed(dem, tmp_path):
    root, case, an, fit = dem
    bad = tmp_path / "an"
    bad.mkdir()
    (bad / "layer.csv").write_text((an / "layer.csv").read_text())
    steady = pd.read_csv(an / "steady.csv")
    steady["slip_fit_ok"], steady["t_s"] = 0, 0.0
    steady.to_csv(bad / "steady.csv", index=False)
    result = compose_scene(TEMPLATE, case, bad, fit)
    assert result.scene.slip.kind == "none"
    assert any("no usable DEM slip fit" in w for w in result.warnings)
    assert "no usable DEM slip fit" in result.text


def test_partial_fit_is_an_error_naming_the_law_or_falls_back_to_the_paper(
    dem, tmp_path, capsys
):
    root, case, an, _ = dem
    partial = write_fit(tmp_path / "partial.yaml", drop=("mk",))
    out = tmp_path / "scene.yaml"
    args = ("scene", "--template", str(TEMPLATE), "--dem-case", str(case), "--analysis",
            str(an), "--fit", str(partial), "--out", str(out))
    code, err = run_main(capsys, *args)
    assert code == 2
    assert "rheology.mk is missing" in err and "--fallback paper" in err
    assert "fit needs more angles (test)" in err
    assert not out.exists()
    code, err = run_main(capsys, *args, "--fallback", "paper")
    assert code == 0, err
    assert "WARNING" in err and "paper" in err
    scene = load_scene(out)
    assert scene.parameters == "paper"
    assert scene.laws["mk"] == {"mu_s": 0.24, "c1": 0.68, "c2": 0.22, "I0": 0.39}


@pytest.mark.parametrize("problem", ["no_run_json", "no_steady", "steady_column", "fit_e_n",
                                     "case_e_n", "theta", "no_template", "lost_disks"])
def test_bad_input_is_a_clear_error_and_nothing_is_written(dem, tmp_path, capsys, problem):
    root, case, an, fit = dem
    bad_case, bad_an = tmp_path / "case", tmp_path / "an"
    bad_case.mkdir()
    bad_an.mkdir()
    run = json.loads((case / "run.json").read_text())
    steady = pd.read_csv(an / "steady.csv")
    layer = pd.read_csv(an / "layer.csv")
    template, fit_path = TEMPLATE, fit
    expect = ""
    if problem == "no_run_json":
        expect = "run.json: file not found"
    else:
        (bad_case / "run.json").write_text(json.dumps(run))
    if problem == "no_steady":
        expect = "steady.csv: file not found"
    elif problem == "steady_column":
        steady.drop(columns=["v_ss"]).to_csv(bad_an / "steady.csv", index=False)
        expect = "missing column(s) v_ss"
    else:
        steady.to_csv(bad_an / "steady.csv", index=False)
    if problem == "fit_e_n":
        fit_path = write_fit(tmp_path / "fit01.yaml", e_n="0.1")
        expect = "fit_info.e_n = 0.1"
    elif problem == "case_e_n":
        steady.assign(e_n=0.1).to_csv(bad_an / "steady.csv", index=False)
        expect = "e_n = 0.1"
    elif problem == "theta":
        steady.assign(theta_deg=30.0).to_csv(bad_an / "steady.csv", index=False)
        expect = "theta_deg = 30"
    elif problem == "no_template":
        template = tmp_path / "missing.yaml"
        expect = "missing.yaml"
    if problem == "lost_disks":
        layer.loc[1, "phi_bulk"] *= 0.9
        expect = "h_bulk * phi_bulk varies"
    layer.to_csv(bad_an / "layer.csv", index=False)
    out = tmp_path / "scene.yaml"
    code, err = run_main(capsys, "scene", "--template", str(template), "--dem-case",
                         str(bad_case), "--analysis", str(bad_an), "--fit", str(fit_path),
                         "--out", str(out))
    assert code == 2, err
    assert err.startswith("error: ") and expect in err, err
    assert not out.exists()


@pytest.mark.timeout(120)
def test_composed_scene_runs_in_the_continuum_and_compares_with_the_dem(dem, tmp_path, capsys):
    """One real continuum run of the bridged scene (coarse grid), then the compare figure."""
    root, case, an, fit = dem
    scene_path = tmp_path / "scene.yaml"
    result = compose_scene(TEMPLATE, case, an, fit, n_dense=20)
    scene_path.write_text(result.text)
    run_dir = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "continuum", "run", str(scene_path), "--out", str(run_dir),
         "--set", "numerics.elements=12", "--set", "outputs.progress=false"],
        capture_output=True, text=True, timeout=120, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["angle"] == THETA and summary["e_n"] == E_N
    ts = pd.read_csv(run_dir / "timeseries.csv")
    assert ts["t"].max() == pytest.approx(T_FINAL)
    assert ts["v_slip"].iloc[-1] == pytest.approx(
        result.scene.slip.v_ss * (1 - math.exp(-T_FINAL / result.scene.slip.t_s)), rel=1e-9)
    # mass balance: h(t) phi_avg(t) = h_min phi_max = the DEM's disk area per width
    assert result.scene.h_min * result.scene.phi_max == pytest.approx(
        mass_per_width(pd.read_csv(an / "layer.csv")), rel=1e-6)
    out = tmp_path / "compare.png"
    code, err = run_main(capsys, "figure", "--dem", str(an), "--continuum",
                         str(run_dir), "--out", str(out))
    assert code == 0, err
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
