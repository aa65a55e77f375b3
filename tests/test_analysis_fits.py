"""Fits recover the paper's parameters from data generated with its tables plus noise."""

import subprocess
import sys
from importlib import resources

import numpy as np
import pandas as pd
import pytest
import yaml
from tiers import slow

from analysis import laws
from analysis.fits import fit_rheology

PAPER = yaml.safe_load(resources.files("chuteflow").joinpath("data/paper_values.yaml").read_text())
RHEO = PAPER["rheology"]
ANGLES = PAPER["dem"]["angles_e05"]  # 16 ... 42 deg, 14 angles
NOISE = {"mu": 0.004, "phi": 0.003, "n1": 0.006}


def _synthetic_steady(e_n: str, seed: int) -> pd.DataFrame:
    """One row per angle: I spread log-uniformly like the paper (0.05 .. 1.5), laws + noise."""
    rng = np.random.default_rng(seed)
    theta = np.asarray(ANGLES, dtype=float)
    inertial = np.geomspace(0.03, 1.5, theta.size)
    mk = RHEO["mk"][e_n]
    dil = RHEO["dilatancy"][e_n]
    nsd = RHEO["normal_stress_difference"][e_n]
    mu = laws.mu_mk(inertial, mk["mu_s"], mk["c1"], mk["c2"], mk["I0"])
    # the linear law holds for theta <= 28 deg in this synthetic set, MK above
    lin = RHEO["linear"]["0.5"]
    low = theta <= 28.0
    mu = np.where(low, laws.mu_linear(inertial, lin["tan_theta_r"], lin["b"]), mu)
    frame = pd.DataFrame({
        "theta_deg": theta,
        "I_bulk": inertial,
        "mu_bulk": mu + rng.normal(0, NOISE["mu"], theta.size),
        "phi_bulk": laws.phi_dilatancy(inertial, dil["phi_max"], dil["a"], dil["alpha"])
        + rng.normal(0, NOISE["phi"], theta.size),
        "N1_over_P_bulk": laws.n1_over_p(inertial, nsd["A"], nsd["B"], nsd["C"], nsd["K"])
        + rng.normal(0, NOISE["n1"], theta.size),
    })  # fmt: skip
    frame["mu_bulk_err"] = NOISE["mu"]
    frame["phi_bulk_err"] = NOISE["phi"]
    frame["N1_over_P_bulk_err"] = NOISE["n1"]
    return frame


def _check(fitted, errors, truth, names, k_sigma=3.0):
    for name in names:
        assert errors[name] > 0, name
        assert abs(fitted[name] - truth[name]) <= k_sigma * errors[name], (
            name, fitted[name], truth[name], errors[name])


def test_linear_fit_uses_only_angles_up_to_28_and_recovers_fig3a():
    frame = _synthetic_steady("0.5", seed=1)
    out = fit_rheology(frame, "0.5")
    _check(out["rheology"]["linear"]["0.5"], out["uncertainty"]["linear"]["0.5"],
           RHEO["linear"]["0.5"], ("tan_theta_r", "b"))
    assert out["fit_info"]["linear"]["n_points"] == int(np.sum(np.asarray(ANGLES) <= 28))


@pytest.mark.parametrize("e_n", ["0.5", "0.1"])
def test_dilatancy_and_n1_law_are_recovered(e_n):
    out = fit_rheology(_synthetic_steady(e_n, seed=2), e_n)
    _check(out["rheology"]["dilatancy"][e_n], out["uncertainty"]["dilatancy"][e_n],
           RHEO["dilatancy"][e_n], ("phi_max", "a", "alpha"))
    _check(out["rheology"]["normal_stress_difference"][e_n],
           out["uncertainty"]["normal_stress_difference"][e_n],
           RHEO["normal_stress_difference"][e_n], ("A", "B", "C", "K"))
    assert out["rheology"]["normal_stress_difference"]["I_star"] == 0.1


@pytest.mark.parametrize("e_n", ["0.5", "0.1"])
def test_mk_fit_recovers_table_ii(e_n):
    frame = _synthetic_steady(e_n, seed=3)
    mk = RHEO["mk"][e_n]
    frame["mu_bulk"] = laws.mu_mk(frame["I_bulk"], mk["mu_s"], mk["c1"], mk["c2"], mk["I0"])
    frame["mu_bulk"] += np.random.default_rng(30).normal(0, NOISE["mu"], len(frame))
    out = fit_rheology(frame, e_n)
    _check(out["rheology"]["mk"][e_n], out["uncertainty"]["mk"][e_n], mk,
           ("mu_s", "c1", "c2", "I0"))


def test_jfp_fit_recovers_table_i():
    frame = _synthetic_steady("0.5", seed=4)
    jfp = RHEO["jfp"]["0.5"]
    frame["mu_bulk"] = laws.mu_jfp(frame["I_bulk"], jfp["mu_s"], jfp["mu_m"], jfp["I0"])
    frame["mu_bulk"] += np.random.default_rng(40).normal(0, NOISE["mu"], len(frame))
    out = fit_rheology(frame, "0.5")
    _check(out["rheology"]["jfp"]["0.5"], out["uncertainty"]["jfp"]["0.5"], jfp,
           ("mu_s", "mu_m", "I0"))


@slow
def test_fit_cli_writes_paper_schema(tmp_path):
    frame = _synthetic_steady("0.5", seed=5)
    paths = []
    for k, row in frame.iterrows():
        path = tmp_path / f"steady_{k}.csv"
        row_frame = row.to_frame().T
        row_frame["e_n"] = 0.5
        row_frame["is_steady"] = 1
        row_frame.to_csv(path, index=False)
        paths.append(str(path))
    out = tmp_path / "fit_en0.5.yaml"
    proc = subprocess.run([sys.executable, "-m", "analysis", "fit", "--e-n", "0.5", "--out",
                           str(out), "--strict", *paths], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    fit = yaml.safe_load(out.read_text())
    for key in ("linear", "jfp", "mk", "dilatancy", "normal_stress_difference"):
        assert set(fit["rheology"][key]["0.5"]) == set(RHEO[key]["0.5"]), key
        assert set(fit["uncertainty"][key]["0.5"]) == set(RHEO[key]["0.5"]), key
    assert fit["rheology"]["normal_stress_difference"]["I_star"] == RHEO[
        "normal_stress_difference"]["I_star"]
    # wrong e_n among the inputs is an error naming the file
    bad = tmp_path / "steady_bad.csv"
    pd.read_csv(paths[0]).assign(e_n=0.1).to_csv(bad, index=False)
    proc = subprocess.run([sys.executable, "-m", "analysis", "fit", "--e-n", "0.5", "--out",
                           str(tmp_path / "x.yaml"), *paths, str(bad)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2 and "steady_bad.csv" in proc.stderr
    assert not (tmp_path / "x.yaml").exists()
    # a short laptop run: three angles, none steady -> partial fit of all, with a warning
    few = []
    for k in range(3):
        path = tmp_path / f"few_{k}.csv"
        pd.read_csv(paths[k]).assign(is_steady=0).to_csv(path, index=False)
        few.append(str(path))
    out_few = tmp_path / "few.yaml"
    proc = subprocess.run([sys.executable, "-m", "analysis", "fit", "--e-n", "0.5", "--out",
                           str(out_few), *few], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "no case is steady" in proc.stderr and "mk skipped" in proc.stderr
    fit_few = yaml.safe_load(out_few.read_text())
    assert fit_few["fit_info"]["cases_used"] == "all cases: none was steady"
    assert "mk" not in fit_few["rheology"] and "linear" in fit_few["rheology"]
    proc = subprocess.run([sys.executable, "-m", "analysis", "fit", "--e-n", "0.5", "--out",
                           str(out_few), "--steady-only", *few], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2 and "no steady case" in proc.stderr
    # four of all the angles steady: the 3-parameter laws are fitted to those four, MK (4
    # parameters: needs five) to every case, saying which cases it used
    mixed = []
    for k, path in enumerate(paths):
        target = tmp_path / f"mixed_{k}.csv"
        pd.read_csv(path).assign(is_steady=int(k in (0, 4, 8, 12))).to_csv(target, index=False)
        mixed.append(str(target))
    out_mixed = tmp_path / "mixed.yaml"
    proc = subprocess.run([sys.executable, "-m", "analysis", "fit", "--e-n", "0.5", "--out",
                           str(out_mixed), *mixed], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    fit_mixed = yaml.safe_load(out_mixed.read_text())
    info = fit_mixed["fit_info"]
    assert "mk" in fit_mixed["rheology"] and "mk" in fit_mixed["covariance"]
    assert info["mk"]["cases_used"].startswith(f"all {len(paths)} cases: only 4 steady")
    assert info["mk"]["n_points"] == len(paths)
    for law in ("jfp", "dilatancy"):
        assert info[law]["n_points"] == 4 and "cases_used" not in info[law], law
    assert "mk" in info["cases_used"] and "from all cases" in info["cases_used"]
    assert "WARNING mk: only 4 steady" in proc.stderr
    # a law the wider fit cannot give either says both reasons
    linear_only = tmp_path / "linear_only.yaml"
    proc = subprocess.run([sys.executable, "-m", "analysis", "fit", "--e-n", "0.5", "--out",
                           str(linear_only), *mixed[:4]], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    mk_info = yaml.safe_load(linear_only.read_text())["fit_info"]["mk"]
    assert "got 1 steady; fitted to all 4 cases instead: MK fit needs more than 4" in mk_info[
        "skipped"]
    proc = subprocess.run([sys.executable, "-m", "analysis", "fit", "--e-n", "0.5", "--out",
                           str(out_mixed), "--steady-only", *mixed], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and "mk skipped" in proc.stderr
    assert "mk" not in yaml.safe_load(out_mixed.read_text())["rheology"]


def test_too_few_angles_is_a_clear_error_or_a_partial_fit():
    frame = _synthetic_steady("0.5", seed=6).iloc[:4]  # 16 .. 22 deg
    with pytest.raises(ValueError, match="fit needs more than"):
        fit_rheology(frame, "0.5")
    out = fit_rheology(frame, "0.5", partial=True)
    # 4 points (all I < 0.1): 2- and 3-parameter laws fit; MK (4) and N1 above I* cannot
    assert set(out["rheology"]) == {"linear", "jfp", "dilatancy"}
    assert "fit needs more than 4" in out["fit_info"]["mk"]["skipped"]
    assert "normal_stress_difference" in out["fit_info"]
    assert "normal_stress_difference" not in out["uncertainty"]


@pytest.mark.filterwarnings("ignore::scipy.optimize.OptimizeWarning")  # the bent N1 data
def test_a_fit_outside_the_laws_domain_is_reported_not_written():
    frame = _synthetic_steady("0.5", seed=7)
    # an N1/P that bends down above I*: the fitted quadratic has A < 0, which never reaches
    # f = 2 and would make the continuum's I(gdot) unbounded at the free surface
    high = frame["I_bulk"] > 0.1
    frame.loc[high, "N1_over_P_bulk"] = 0.4 * frame.loc[high, "I_bulk"] - 0.3 * frame.loc[
        high, "I_bulk"] ** 2
    with pytest.raises(ValueError, match="outside its domain"):
        fit_rheology(frame, "0.5")
    out = fit_rheology(frame, "0.5", partial=True)
    assert "normal_stress_difference" not in out["rheology"]
    assert "A > 0" in out["fit_info"]["normal_stress_difference"]["skipped"]
    assert {"linear", "jfp", "mk", "dilatancy"} <= set(out["rheology"])


def test_parameters_the_data_do_not_determine_are_flagged():
    good = fit_rheology(_synthetic_steady("0.5", seed=8), "0.5")
    assert "poorly_determined" not in good["fit_info"]["mk"]
    # five angles, all at small I: MK's c2 and I0 trade off against each other
    few = _synthetic_steady("0.5", seed=8).iloc[:5]
    out = fit_rheology(few, "0.5", partial=True)
    flagged = out["fit_info"]["mk"].get("poorly_determined", [])
    assert flagged, out["fit_info"]["mk"]
    for name in flagged:
        assert out["uncertainty"]["mk"]["0.5"][name] >= abs(out["rheology"]["mk"]["0.5"][name])
