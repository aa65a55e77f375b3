"""The fit forecast (analysis.fit_design) against closed forms, the real fits' covariance and
Monte Carlo scatter of refits; its CLI end to end."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis import fits
from analysis.fit_design import forecast, linearised_covariance
from continuum.laws import LAWS
from reproduce.fit_forecast import paper_steady_inertial, parse_sigmas, sigmas_at

MK_05 = {"mu_s": 0.24, "c1": 0.68, "c2": 0.22, "I0": 0.39}
N1_05 = {"A": 0.10, "B": 0.43, "C": -0.1, "K": -0.06}
#: a design wide enough in I that MK is well determined (a linearisation regime)
WIDE_I = np.array([0.06, 0.12, 0.19, 0.25, 0.33, 0.43, 0.57, 0.76, 1.0, 1.25, 1.5, 1.7])


def test_linear_law_has_the_closed_form_covariance():
    inertial = np.array([0.1, 0.2, 0.35, 0.5])
    sigma = np.array([0.01, 0.02, 0.01, 0.03])
    x = np.column_stack([np.ones_like(inertial), inertial])
    exact = np.linalg.inv(x.T @ np.diag(1 / sigma**2) @ x)
    got = linearised_covariance("linear", {"tan_theta_r": 0.3, "b": 0.7}, inertial, sigma)
    np.testing.assert_allclose(got, exact, rtol=1e-7)


@pytest.mark.parametrize(("name", "params"), [
    ("mk", MK_05), ("jfp", {"mu_s": 0.23, "mu_m": 0.69, "I0": 0.20}),
    ("dilatancy", {"phi_max": 0.82, "a": 0.31, "alpha": 1.0}),
])
def test_forecast_is_the_covariance_the_real_fit_reports_for_data_on_the_curve(name, params):
    law = LAWS[name]
    sigma = np.full(WIDE_I.size, 0.004)
    y = law.curve(WIDE_I, params)

    def model(i, *p):
        return law.curve(i, dict(zip(law.parameters, p, strict=True)))

    fit = fits._fit(model, WIDE_I, y, sigma, list(params.values()), law.parameters, name)
    np.testing.assert_allclose(linearised_covariance(name, params, WIDE_I, sigma),
                               fit.covariance, rtol=2e-3)


def test_n1_forecast_matches_the_two_piece_fit_with_and_without_points_below_i_star():
    law = LAWS["normal_stress_difference"]
    for inertial in (WIDE_I, WIDE_I[2:]):  # K from two points below I*, or from the quadratic
        sigma = np.linspace(0.01, 0.02, inertial.size)
        ratio = law.curve(inertial, {**N1_05, "I_star": 0.1})
        fit = fits._n1_law(inertial, ratio, sigma, 0.1)
        np.testing.assert_allclose(
            linearised_covariance("normal_stress_difference", N1_05, inertial, sigma),
            fit.covariance, rtol=2e-3, atol=1e-12)


def test_monte_carlo_refits_scatter_as_forecast():
    rng = np.random.default_rng(7)
    law = LAWS["mk"]
    sigma = np.full(WIDE_I.size, 0.003)
    truth = law.curve(WIDE_I, MK_05)

    def model(i, *p):
        return law.curve(i, dict(zip(law.parameters, p, strict=True)))

    fitted = np.array([list(
        fits._fit(model, WIDE_I, truth + rng.normal(0, sigma), sigma, list(MK_05.values()),
                  law.parameters, "mk").value.values()) for _ in range(300)], dtype=float)
    predicted = np.sqrt(np.diag(linearised_covariance("mk", MK_05, WIDE_I, sigma)))
    np.testing.assert_allclose(fitted.std(axis=0, ddof=1) / predicted, 1.0, atol=0.15)


def test_too_few_or_coincident_points_determine_nothing():
    rows = forecast({"mk": MK_05}, [24, 26, 28], [0.19, 0.25, 0.33],
                    {"mu": [0.005] * 3})
    assert [r.determined for r in rows] == [False] * 4 and np.isinf(rows[0].sigma)
    rows = forecast({"jfp": {"mu_s": 0.23, "mu_m": 0.69, "I0": 0.2}}, [24] * 4, [0.2] * 4,
                    {"mu": [0.005] * 4})
    assert not any(r.determined for r in rows)


def test_linear_law_sees_only_angles_up_to_28_deg():
    rows = forecast({"linear": {"tan_theta_r": 0.29, "b": 0.76}}, [24, 26, 28, 34],
                    [0.19, 0.25, 0.33, 0.76], {"mu": [0.005] * 4})
    assert {r.n_points for r in rows} == {3}


def test_more_angles_at_high_i_shrink_the_forecast_errors():
    small, wide = [24, 26, 28, 30, 34], [24, 26, 28, 30, 34, 36, 38]
    err = {}
    for angles in (small, wide):
        inertial = paper_steady_inertial(angles, 0.5)
        rows = forecast({"mk": MK_05}, angles, inertial, {"mu": [0.005] * len(angles)})
        err[len(angles)] = np.array([r.sigma for r in rows])
    assert (err[7] < err[5]).all()
    np.testing.assert_allclose(paper_steady_inertial([24, 34], 0.5), [0.189, 0.758], atol=2e-3)


def test_bad_inputs_are_refused_with_the_reason():
    with pytest.raises(ValueError, match="one sigma per point"):
        linearised_covariance("mk", MK_05, [0.1, 0.2], [0.01])
    with pytest.raises(ValueError, match="sigmas must be finite and > 0"):
        linearised_covariance("mk", MK_05, [0.1, 0.2, 0.3, 0.4, 0.5], [0.01, 0, 1, 1, 1])
    with pytest.raises(ValueError, match="c2, I0 missing"):
        linearised_covariance("mk", {"mu_s": 0.2, "c1": 0.5}, [0.1], [0.01])
    with pytest.raises(ValueError, match="KIND=VALUE"):
        parse_sigmas(["mu:0.1"])
    with pytest.raises(ValueError, match="finite and > 0"):
        parse_sigmas(["phi=-1"])
    with pytest.raises(ValueError, match="no sigma for kind 'phi'"):
        sigmas_at([24], None, {"mu": 0.01})
    with pytest.raises(ValueError, match="no steady state at 10 deg"):
        paper_steady_inertial([10], 0.5)


def test_measured_sigmas_come_from_the_nearest_steady_angle():
    measured = pd.DataFrame({"theta_deg": [24.0, 30.0], "mu": [0.01, 0.02],
                             "phi": [0.001, 0.002], "n1": [0.1, 0.2]})
    got = sigmas_at([22, 26, 28, 40], measured, {"n1": 0.05})
    np.testing.assert_array_equal(got["mu"], [0.01, 0.01, 0.02, 0.02])
    np.testing.assert_array_equal(got["n1"], [0.05] * 4)


def _steady_csv(path, theta, mu_err, steady=1):
    pd.DataFrame([{"e_n": 0.5, "theta_deg": theta, "is_steady": steady, "I_bulk": 0.3,
                   "mu_bulk": 0.5, "phi_bulk": 0.7, "N1_over_P_bulk": 0.05,
                   "I_bulk_err": 0.01, "mu_bulk_err": mu_err, "phi_bulk_err": 0.002,
                   "N1_over_P_bulk_err": 0.01}]).to_csv(path, index=False)
    return path


def test_cli_writes_the_forecast_and_refuses_bad_input_before_writing(tmp_path):
    files = [_steady_csv(tmp_path / f"s{t}.csv", t, e) for t, e in ((24, 0.004), (30, 0.006))]
    files.append(_steady_csv(tmp_path / "s26.csv", 26, 0.5, steady=0))  # not steady: ignored
    out = tmp_path / "forecast.csv"
    cmd = [sys.executable, "-m", "reproduce", "fit-design", "--e-n", "0.5", "--angles", "24",
           "26", "28", "30", "34", "36", "38", "--measured", *map(str, files), "--out", str(out)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(out)
    assert set(table["law"]) == set(LAWS) and "nan" not in out.read_text().lower()
    assert table["forecast_sigma"].notna().all() and (table["fit_note"] == "no fit given").all()
    mk = table[table["law"] == "mk"].set_index("parameter")
    assert mk.loc["mu_s", "paper_value"] == 0.24
    assert mk["forecast_determined"].isin([0, 1]).all()
    assert "s_mu   0.0040  0.0040  0.0060  0.0060  0.0060" in run.stdout
    bad = subprocess.run([*cmd[:-2], "--sigma", "mu=abc", "--out", str(tmp_path / "x.csv")],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "is not a number" in bad.stderr
    assert not (tmp_path / "x.csv").exists()


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "reproduce", "fit-design", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_cli_puts_the_real_fit_beside_the_forecast_and_leaves_out_angles_without_steady(
        tmp_path):
    files = [_steady_csv(tmp_path / f"s{t}.csv", t, 0.004) for t in (24, 30)]
    fit = tmp_path / "fit.yaml"
    fit.write_text(yaml.safe_dump({
        "rheology": {"mk": {"0.5": {"mu_s": 0.3, "c1": 0.5, "c2": 0.1, "I0": 0.2}}},
        "uncertainty": {"mk": {"0.5": {"mu_s": 0.1, "c1": 0.6, "c2": 0.05, "I0": 0.3}}},
        "fit_info": {"jfp": {"skipped": "fitted JFP parameters are outside the domain"}}}))
    out = tmp_path / "forecast.csv"
    run = _cli("--e-n", "0.5", "--angles", 10, 24, 26, 28, 30, 34, "--measured", *files,
               "--fit", fit, "--out", out)
    assert run.returncode == 0, run.stderr
    assert "left out 10 deg" in run.stderr
    table = pd.read_csv(out, keep_default_na=False)
    assert set(table["angles"]) == {"24 26 28 30 34"}
    mk = table[table["law"] == "mk"].set_index("parameter")
    assert mk["fit_determined"].tolist() == ["1", "0", "1", "0"]
    assert mk.loc["c1", "fit_sigma"] == "0.6"
    jfp = table[table["law"] == "jfp"]
    assert (jfp["fit_note"] == "not fitted: fitted JFP parameters are outside the domain").all()
    assert (jfp["fit_value"] == "").all() and (table["sigma_source"] == "steady cases").all()


def test_cli_without_a_steady_case_needs_the_fallback_and_then_says_so(tmp_path):
    files = [_steady_csv(tmp_path / f"s{t}.csv", t, 0.004, steady=0) for t in (24, 30)]
    out = tmp_path / "forecast.csv"
    args = ["--e-n", "0.5", "--angles", 24, 30, "--measured", *files, "--out", out]
    refused = _cli(*args)
    assert refused.returncode == 2 and "no steady case of e_n 0.5" in refused.stderr
    assert not out.exists()
    run = _cli(*args, "--unsteady-fallback")
    assert run.returncode == 0, run.stderr
    assert pd.read_csv(out)["sigma_source"].str.startswith("all cases (none steady").all()
    assert _cli("--e-n", "0.3", "--angles", 24, "--sigma", "mu=0.1", "phi=0.1", "n1=0.1",
                "--out", out).returncode == 2


def test_cli_with_no_standard_error_anywhere_writes_the_fit_and_no_forecast(tmp_path):
    files = [_steady_csv(tmp_path / f"s{t}.csv", t, 0.0, steady=0) for t in (24, 30)]
    out = tmp_path / "forecast.csv"
    run = _cli("--e-n", "0.5", "--angles", 24, 30, "--measured", *files, "--unsteady-fallback",
               "--out", out)
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(out, keep_default_na=False)
    assert (table["sigma_source"].str.startswith("none: no case has a positive")).all()
    assert (table[["forecast_sigma", "forecast_determined"]] == "").all().all()
    assert len(table) == sum(len(law.parameters) for law in LAWS.values())
