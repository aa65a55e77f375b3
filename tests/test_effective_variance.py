"""Errors in I carried into the rheology fits (effective sigmas, analysis.fits) and into the
fit forecast (analysis.fit_design): closed forms, the laws' analytic slopes, Monte Carlo
scatter of refits, and steady.csv's covariance of the window means."""

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from tiers import quick_first, slow

from analysis import fits
from analysis.case import _steady_row
from analysis.fit_design import forecast, linearised_covariance
from analysis.uncertainty import student_factor
from continuum.laws import LAWS
from reproduce.fit_forecast import inertial_errors_at, parse_sigmas

DILATANCY = {"phi_max": 0.82, "a": 0.31, "alpha": 1.0}
INERTIAL = np.array([0.12, 0.19, 0.25, 0.33, 0.43, 0.57, 0.76, 1.0, 1.25])


def _model(name):
    law = LAWS[name]

    def model(i, *p):
        return law.curve(i, dict(zip(law.parameters, p, strict=True)))

    return law, model


@pytest.mark.parametrize(("name", "params"), [
    ("mk", {"mu_s": 0.24, "c1": 0.68, "c2": 0.22, "I0": 0.39}),
    ("jfp", {"mu_s": 0.23, "mu_m": 0.69, "I0": 0.20}),
    ("dilatancy", {"phi_max": 0.82, "a": 0.31, "alpha": 1.4}),
])
def test_numerical_slope_is_the_laws_analytic_derivative(name, params):
    law, model = _model(name)
    slope = fits.law_slope(model, INERTIAL, list(params.values()))
    np.testing.assert_allclose(slope, law.derivative(INERTIAL, **params), rtol=1e-6)


def test_effective_sigma_is_the_residuals_linearised_error_with_a_floor():
    slope, s_y, s_x = np.array([-0.3, 0.5]), np.array([0.002, 0.004]), np.array([0.01, 0.01])
    cov = np.array([-1.2e-5, 0.0])
    np.testing.assert_allclose(
        fits.effective_sigma(slope, s_y, s_x, cov),
        np.sqrt(s_y**2 + slope**2 * s_x**2 - 2 * slope * cov))
    # (I, y) moving exactly along the law: no residual variance, but the floor
    along = fits.effective_sigma(np.array([-0.3]), np.array([0.003]), np.array([0.01]),
                                 np.array([-0.3 * 1e-4]))
    np.testing.assert_allclose(along, fits.EFFECTIVE_SIGMA_FLOOR * 0.003)


def test_a_straight_law_gets_the_closed_form_weighted_covariance():
    """mu = tan_theta_r + b I: each point's variance s_y^2 + b^2 s_I^2 - 2 b c exactly, so
    the fit is weighted linear regression with those weights."""
    law, model = _model("linear")
    inertial = np.array([0.1, 0.2, 0.35, 0.5, 0.6])
    s_y = np.array([0.004, 0.005, 0.004, 0.006, 0.005])
    s_x = np.array([0.003, 0.004, 0.006, 0.01, 0.012])
    cov = np.array([1e-6, -2e-6, 5e-6, 0.0, 1e-5])
    b = 0.76
    rng = np.random.default_rng(3)
    mu = 0.29 + b * inertial + rng.normal(0, 0.003, inertial.size)
    fit = fits._fit(model, inertial, mu, s_y, [0.3, 0.7], law.parameters, "linear",
                    sigma_x=s_x, cov_xy=cov)
    b_fit = fit.value["b"]
    weights = 1 / (s_y**2 + b_fit**2 * s_x**2 - 2 * b_fit * cov)
    x = np.column_stack([np.ones_like(inertial), inertial])
    np.testing.assert_allclose(fit.covariance, np.linalg.inv(x.T @ (weights[:, None] * x)),
                               rtol=1e-4)
    assert fit.info["effective_variance_passes"] >= 2
    # the forecast at the same slope says the same
    np.testing.assert_allclose(
        linearised_covariance("linear", {"tan_theta_r": 0.29, "b": b_fit}, inertial, s_y,
                              inertial_sigma=s_x, inertial_cov=cov),
        fit.covariance, rtol=1e-4)


def _refit_scatter(s_y, s_x, corr, n_refits=300, seed=11, **fit_kwargs):
    """Fitted dilatancy parameters of noisy replicates: each point's (I, phi) drawn from a
    bivariate normal around the law with 1-sigmas (s_x, s_y) and correlation ``corr``."""
    law, model = _model("dilatancy")
    rng = np.random.default_rng(seed)
    truth = law.curve(INERTIAL, DILATANCY)
    cov = corr * s_x * s_y
    chol = np.linalg.cholesky(np.array([[s_x**2, cov], [cov, s_y**2]]))
    fitted, reported = [], []
    for _ in range(n_refits):
        dx, dy = chol @ rng.standard_normal((2, INERTIAL.size))
        fit = fits._fit(model, INERTIAL + dx, truth + dy, np.full(INERTIAL.size, s_y),
                        list(DILATANCY.values()), law.parameters, "dilatancy",
                        bounds=law.fit_bounds(INERTIAL, truth), **fit_kwargs)
        fitted.append(list(fit.value.values()))
        reported.append(list(fit.error.values()))
    return np.array(fitted).std(axis=0, ddof=1), np.median(reported, axis=0)


@pytest.mark.parametrize("corr", quick_first([0.0, -0.6]))
def test_effective_sigmas_report_the_scatter_of_refits_with_errors_in_i(corr):
    s_y, s_x = 0.002, 0.01
    n = INERTIAL.size
    scatter, reported = _refit_scatter(
        s_y, s_x, corr, sigma_x=np.full(n, s_x), cov_xy=np.full(n, corr * s_x * s_y))
    np.testing.assert_allclose(reported / scatter, 1.0, atol=0.15)
    predicted = np.sqrt(np.diag(linearised_covariance(
        "dilatancy", DILATANCY, INERTIAL, np.full(n, s_y), inertial_sigma=np.full(n, s_x),
        inertial_cov=np.full(n, corr * s_x * s_y))))
    np.testing.assert_allclose(predicted / scatter, 1.0, atol=0.15)


@slow
def test_leaving_out_i_errors_or_their_covariance_misreports_the_scatter():
    s_y, s_x, n = 0.002, 0.01, INERTIAL.size
    scatter, y_only = _refit_scatter(s_y, s_x, 0.0)
    assert (y_only < 0.7 * scatter).all()  # errors in I ignored: 1-sigmas too small
    scatter, independent = _refit_scatter(s_y, s_x, -0.6, sigma_x=np.full(n, s_x))
    assert (independent > 1.3 * scatter).all()  # moves along the law counted as off it


def test_unweighted_fits_ignore_i_errors():
    law, model = _model("dilatancy")
    phi = law.curve(INERTIAL, DILATANCY) + np.random.default_rng(5).normal(0, 0.002, 9)
    plain = fits._fit(model, INERTIAL, phi, None, [0.8, 0.3, 1.0], law.parameters, "d",
                      bounds=law.fit_bounds(INERTIAL, phi))
    with_x = fits._fit(model, INERTIAL, phi, None, [0.8, 0.3, 1.0], law.parameters, "d",
                       bounds=law.fit_bounds(INERTIAL, phi), sigma_x=np.full(9, 0.01))
    assert plain.value == with_x.value and "effective_variance_passes" not in with_x.info


def _steady_frame(i_err, with_cov=True):
    inertial = np.array([0.2, 0.35, 0.5, 0.75, 1.0])
    phi = 0.82 - 0.31 * inertial
    mu = 0.3 + 0.3 * inertial
    frame = pd.DataFrame({
        "theta_deg": [24, 26, 30, 34, 38], "I_bulk": inertial, "mu_bulk": mu,
        "phi_bulk": phi, "N1_over_P_bulk": [-0.05, 0.0, 0.1, 0.25, 0.35],
        "I_bulk_err": i_err, "mu_bulk_err": 0.005, "phi_bulk_err": 0.002,
        "N1_over_P_bulk_err": 0.02})
    if with_cov:
        frame["phi_bulk_I_cov"] = -0.6 * frame["I_bulk_err"] * 0.002
    return frame


def test_fit_rheology_takes_i_errors_and_covariances_from_steady_csv():
    def dilatancy_error(frame):
        fit = fits.fit_rheology(frame, "0.5", partial=True)
        return fit["uncertainty"]["dilatancy"]["0.5"]["a"], fit["fit_info"]["dilatancy"]

    no_i, _ = dilatancy_error(_steady_frame(0.0))
    independent, info = dilatancy_error(_steady_frame(0.01, with_cov=False))
    correlated, _ = dilatancy_error(_steady_frame(0.01))
    assert no_i < correlated < independent
    assert 1 <= info["effective_variance_passes"] < fits.EFFECTIVE_VARIANCE_PASSES
    assert "effective_variance_note" not in info
    off = fits.fit_rheology(_steady_frame(0.0), "0.5", partial=True)["fit_info"]
    assert off["effective_variance"].startswith("off")
    # an older steady.csv row without the covariance counts as 0, the others keep theirs
    mixed = _steady_frame(0.01)
    mixed.loc[0, "phi_bulk_I_cov"] = np.nan
    partly, _ = dilatancy_error(mixed)
    assert correlated < partly < independent


def test_the_linear_law_takes_the_i_errors_of_its_own_angles():
    frame = _steady_frame(0.01)
    frame["theta_deg"] = [22, 24, 26, 28, 38]
    frame["mu_bulk"] = 0.29 + 0.76 * frame["I_bulk"]
    fit = fits.fit_rheology(frame, "0.5", partial=True)
    info = fit["fit_info"]["linear"]
    assert info["n_points"] == 4 and info["effective_variance_passes"] >= 1
    keep = frame["theta_deg"] <= 28
    x = np.column_stack([np.ones(4), frame["I_bulk"][keep]])
    weights = 1 / (0.005**2 + fit["rheology"]["linear"]["0.5"]["b"] ** 2 * 0.01**2)
    expected = np.sqrt(np.diag(np.linalg.inv(weights * x.T @ x)))
    got = [fit["uncertainty"]["linear"]["0.5"][k] for k in ("tan_theta_r", "b")]
    np.testing.assert_allclose(got, expected, rtol=1e-3)


def test_n1_quadratic_takes_i_errors_and_the_forecast_agrees():
    n1 = {"A": 0.10, "B": 0.43, "C": -0.1, "K": -0.06}
    law = LAWS["normal_stress_difference"]
    ratio = law.curve(INERTIAL, {**n1, "I_star": 0.1})
    s_n1, s_i = np.full(INERTIAL.size, 0.02), np.full(INERTIAL.size, 0.03)
    cov = np.full(INERTIAL.size, 2e-4)
    plain = fits._n1_law(INERTIAL, ratio, s_n1, 0.1)
    with_i = fits._n1_law(INERTIAL, ratio, s_n1, 0.1, s_i, cov)
    assert (np.diag(with_i.covariance)[:3] > np.diag(plain.covariance)[:3]).all()
    np.testing.assert_allclose(
        linearised_covariance("normal_stress_difference", n1, INERTIAL, s_n1,
                              inertial_sigma=s_i, inertial_cov=cov),
        with_i.covariance, rtol=2e-3, atol=1e-12)


def test_steady_csv_gives_the_covariance_of_the_window_means():
    rng = np.random.default_rng(2)
    n = 8
    inertial = 0.5 + rng.normal(0, 0.02, n)
    layer = pd.DataFrame({
        "t": np.arange(n) * 100.0, "bulk_defined": [1, 1, 1, 1, 0, 1, 1, 1],
        "I_bulk": inertial,
        "mu_bulk": 0.5 + 0.2 * (inertial - 0.5) + rng.normal(0, 0.003, n),
        "phi_bulk": 0.66 - 0.3 * (inertial - 0.5) + rng.normal(0, 0.001, n),
        "N1_over_P_bulk": rng.normal(0.1, 0.02, n), "P_bulk": 10.0, "eta_bulk": 1.0,
        "h_bulk": 25.0, "Re_hmax": 1.0, "Re_hbulk": 1.0, "v_avg": 30.0, "h_max": 30.0,
        "v_slip": 5.0, "bulk_sparse": 0})
    settings = SimpleNamespace(theta_deg=30.0, e_n=0.5)
    steady = SimpleNamespace(is_steady=True, at_rest=False, t_start=200.0, reason="",
                             mean=1.0, drift=0.0, drift_err=0.01, trend_quantity="ke",
                             trend_z=0.5, z_critical=2.0, n_eff=100.0)
    row = _steady_row(settings, steady, layer, 10.0)  # windows 100 apart: independent
    window = layer[layer["t"] >= 200.0]
    defined = window[window["bulk_defined"] == 1]
    for column in ("mu_bulk", "phi_bulk", "N1_over_P_bulk"):
        # the mean of I is over the 5 defined windows, phi's over all 6 (mu's, N1's over 5);
        # the Student factor of 5 windows squared, as in their errors
        n_mean = len(window) if column == "phi_bulk" else len(defined)
        expected = (np.cov(defined["I_bulk"], defined[column])[0, 1] / n_mean
                    * student_factor(5) ** 2)
        assert row[f"{column}_I_cov"] == pytest.approx(expected, rel=1e-12)
    assert len(defined) == 5 and len(window) == 6
    assert row["phi_bulk_I_cov"] < 0 < row["mu_bulk_I_cov"]
    one = _steady_row(settings, SimpleNamespace(**{**vars(steady), "is_steady": False}), layer,
                      10.0)
    assert one["n_windows"] == 1 and one["errors_determined"] == 0
    assert np.isnan(one["mu_bulk_I_cov"]) and np.isnan(one["mu_bulk_err"])
    assert "too few independent windows" in one["errors_reason"]


def test_the_forecast_takes_i_errors_given_or_measured_at_the_nearest_angle():
    measured = pd.DataFrame({"theta_deg": [24.0, 34.0], "mu": [0.005, 0.009],
                             "phi": [0.001, 0.003], "n1": [0.02, 0.02], "I": [0.004, 0.011],
                             "phi_I_cov": [-2e-6, -2e-5]})
    s_i, cov = inertial_errors_at([26, 28, 38], measured, {})
    np.testing.assert_array_equal(s_i, [0.004, 0.004, 0.011])
    assert list(cov) == ["phi"]
    np.testing.assert_array_equal(cov["phi"], [-2e-6, -2e-6, -2e-5])
    s_i, cov = inertial_errors_at([26, 30], measured, parse_sigmas(["I=0.02"]))
    np.testing.assert_array_equal(s_i, [0.02, 0.02])
    assert cov == {}
    assert inertial_errors_at([26], measured.drop(columns="I"), {}) == (None, {})
    plain = forecast({"dilatancy": DILATANCY}, [24, 26, 30, 34, 38], INERTIAL[:5],
                     {"phi": [0.002] * 5})
    with_i = forecast({"dilatancy": DILATANCY}, [24, 26, 30, 34, 38], INERTIAL[:5],
                      {"phi": [0.002] * 5}, inertial_sigma=[0.01] * 5)
    assert all(w.sigma > p.sigma for w, p in zip(with_i, plain, strict=True))
    with pytest.raises(ValueError, match="one finite I sigma"):
        linearised_covariance("dilatancy", DILATANCY, INERTIAL, np.full(9, 0.002),
                              inertial_sigma=[0.01])


def test_windows_with_a_near_empty_bulk_strip_are_left_out_of_the_bulk_means():
    layer = pd.DataFrame({
        "t": [100.0, 200.0, 300.0, 400.0], "bulk_defined": 1, "bulk_sparse": [0, 1, 0, 0],
        "I_bulk": [0.5, 256.0, 0.52, 0.48], "mu_bulk": 0.5, "phi_bulk": 0.6,
        "N1_over_P_bulk": 0.1, "P_bulk": 10.0, "eta_bulk": 1.0, "h_bulk": 25.0, "Re_hmax": 1.0,
        "Re_hbulk": 1.0, "v_avg": 30.0, "h_max": 30.0, "v_slip": 5.0})
    steady = SimpleNamespace(is_steady=True, at_rest=False, t_start=100.0, reason="steady",
                             mean=1.0, drift=0.0, drift_err=0.01, trend_quantity="ke",
                             trend_z=0.5, z_critical=2.0, n_eff=100.0)
    settings = SimpleNamespace(theta_deg=34.0, e_n=0.5)
    row = _steady_row(settings, steady, layer, 10.0)
    assert row["n_windows"] == 4 and row["n_windows_sparse"] == 1
    assert row["I_bulk"] == pytest.approx(0.5) and row["errors_determined"] == 1
    every = _steady_row(settings, steady, layer.assign(bulk_sparse=1), 10.0)
    assert every["n_windows_sparse"] == 0 and every["I_bulk"] > 60
    assert "every window has a near-empty bulk strip" in every["steady_reason"]
