"""Uncertainty bands of the continuum predictions compared with DEM: the fit's
covariance (analysis.fits), the sampled band (compare.bands, ``python -m compare band``),
the figure that draws it and the config key that sizes it."""

from __future__ import annotations

import copy
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from figure_helpers import is_png
from records import analysed_case, continuum_run, write_run_folder
from tiers import slow
from workflow_helpers import TINY, copy_workflow, planned_jobs, snakemake

from analysis import laws
from analysis.fits import fit_rheology
from analysis.plots import plt
from compare.__main__ import main
from compare.band_files import Band
from compare.bands import (
    QUANTILES,
    QUANTITIES,
    Z95,
    band_frame,
    covariance_factor,
    draw_scenes,
    make_band,
    plan_band,
)
from compare.plots import match_bands, match_cases, plot_compare
from continuum.laws import LAWS
from continuum.references import exact_steady
from continuum.scene import validate_scene

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow" / "lib"))

import config_checks  # noqa: E402  (workflow/lib/config_checks.py)

LINEAR = {"tan_theta_r": 0.29, "b": 0.76}  # the paper's Fig. 3a law (e_n = 0.5)


def quiet(_: str) -> None:
    pass


# --- the fit's covariance (analysis/fits.py) -------------------------------------------------

def _paper_like_points(seed: int) -> pd.DataFrame:
    """Six angles of the paper's e_n = 0.5 laws with noise and absolute sigmas."""
    inertial = np.array([0.08, 0.15, 0.25, 0.4, 0.6, 0.9])
    rng = np.random.default_rng(seed)
    frame = pd.DataFrame({
        "theta_deg": [20.0, 23, 26, 32, 36, 40],
        "I_bulk": inertial,
        "mu_bulk": laws.mu_mk(inertial, 0.24, 0.68, 0.22, 0.39) + rng.normal(0, 2e-3, 6),
        "phi_bulk": laws.phi_dilatancy(inertial, 0.82, 0.31, 1.0) + rng.normal(0, 1e-3, 6),
        "N1_over_P_bulk": laws.n1_over_p(inertial, 0.1, 0.43, -0.1, -0.06)
        + rng.normal(0, 2e-3, 6),
    })
    frame["mu_bulk_err"], frame["phi_bulk_err"], frame["N1_over_P_bulk_err"] = 2e-3, 1e-3, 2e-3
    return frame


def test_fit_covariance_has_the_one_sigma_squared_on_its_diagonal_and_is_psd():
    out = fit_rheology(_paper_like_points(1), "0.5", partial=True)
    assert set(out["covariance"]) == set(out["rheology"]) and out["covariance"]
    for law, by_e_n in out["covariance"].items():
        entry = by_e_n["0.5"]
        assert entry["parameters"] == list(LAWS[law].parameters)
        cov = np.array(entry["matrix"])
        np.testing.assert_array_equal(cov, cov.T)
        assert np.linalg.eigvalsh(cov).min() >= -1e-9 * np.abs(cov).max(), law
        sigma = np.array([out["uncertainty"][law]["0.5"][p] for p in entry["parameters"]])
        # the 1-sigma are written to 6 decimals, the covariance to 8 significant digits
        np.testing.assert_allclose(np.sqrt(np.diag(cov)), sigma, rtol=1e-6, atol=6e-7,
                                   err_msg=law)
        covariance_factor(cov, law)  # accepted by the band's sampler


def _linear_points(rng: np.random.Generator, sigma: float) -> tuple[pd.DataFrame, np.ndarray]:
    """Three angles <= 28 deg on the linear law: only the linear law can be fitted."""
    inertial = np.array([0.05, 0.12, 0.2])
    mu = LINEAR["tan_theta_r"] + LINEAR["b"] * inertial + rng.normal(0, sigma, 3)
    frame = pd.DataFrame({"theta_deg": [20.0, 24, 28], "I_bulk": inertial, "mu_bulk": mu,
                          "phi_bulk": 0.8, "N1_over_P_bulk": 0.0, "mu_bulk_err": sigma})
    return frame, inertial


def test_linear_fit_covariance_is_the_least_squares_one_and_the_spread_of_refits():
    sigma = 4e-3
    rng = np.random.default_rng(3)
    frame, inertial = _linear_points(rng, sigma)
    out = fit_rheology(frame, "0.5", partial=True)
    assert set(out["rheology"]) == {"linear"}
    cov = np.array(out["covariance"]["linear"]["0.5"]["matrix"])
    design = np.column_stack([np.ones(3), inertial])
    exact = np.linalg.inv(design.T @ design) * sigma**2  # absolute sigmas: (A^T W A)^-1
    np.testing.assert_allclose(cov, exact, rtol=1e-6)
    # refits of fresh noise scatter as the covariance says (variance to ~3 sigma of its
    # sampling error sqrt(2 / n), the correlation to ~3 / sqrt(n))
    fits = []
    for _ in range(300):
        again = fit_rheology(_linear_points(rng, sigma)[0], "0.5", partial=True)
        fits.append([again["rheology"]["linear"]["0.5"][p] for p in ("tan_theta_r", "b")])
    spread = np.cov(np.array(fits).T)
    np.testing.assert_allclose(np.diag(spread), np.diag(exact), rtol=0.25)
    corr = spread[0, 1] / np.sqrt(spread[0, 0] * spread[1, 1])
    assert corr == pytest.approx(exact[0, 1] / np.sqrt(exact[0, 0] * exact[1, 1]), abs=0.05)


def test_covariance_factor_refuses_asymmetric_and_indefinite_matrices():
    factor = covariance_factor(np.array([[4.0, 2.0], [2.0, 2.0]]), "ok")
    np.testing.assert_allclose(factor @ factor.T, [[4.0, 2.0], [2.0, 2.0]])
    np.testing.assert_array_equal(covariance_factor(np.zeros((2, 2)), "zero"), 0.0)
    with pytest.raises(ValueError, match="where: covariance is not symmetric"):
        covariance_factor(np.array([[1.0, 0.5], [0.0, 1.0]]), "where")
    with pytest.raises(ValueError, match="not positive semi-definite"):
        covariance_factor(np.array([[1.0, 2.0], [2.0, 1.0]]), "where")


# --- the band (compare/bands.py) --------------------------------------------------------------

def linear_scene(path: Path, slip: object = "none", angle: float = 24.0) -> Path:
    """The linear law on a thin layer at constant phi: steady by t ~ 300 in ~100 steps."""
    raw = {"name": f"linear_band_{angle:g}", "angle": angle, "e_n": 0.5, "parameters": "paper",
           "effects": {"rheology": "linear", "n1": False, "dilatancy": False,
                       "dilation": False, "slip": slip},
           "bed": {"h_min": 10.0, "phi": 0.6},
           "numerics": {"elements": 20, "t_final": 600.0, "report_times": [50.0, 200.0, 600.0]},
           "outputs": {"profiles": False, "progress": False}}
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def fit_with(path: Path, matrix, law: str = "linear", e_n: str = "0.5",
             parameters: list[str] | None = None) -> Path:
    """A fit file holding one law (the paper's values) and the given covariance."""
    values = LINEAR if law == "linear" else {}
    path.write_text(yaml.safe_dump({
        "rheology": {law: {e_n: values}},
        "uncertainty": {law: {e_n: {k: float(np.sqrt(matrix[i][i]))
                                    for i, k in enumerate(values)}}},
        "covariance": {law: {e_n: {"parameters": parameters or list(LAWS[law].parameters),
                                   "matrix": [list(map(float, row)) for row in matrix]}}},
        "fit_info": {"e_n": e_n},
    }, sort_keys=False))
    return path


def write_steady(path: Path, v_ss: float, t_s: float, v_ss_err: float, t_s_err: float,
                 scatter: float, corr: float | None = None) -> Path:
    frame = pd.DataFrame({"theta_deg": [24.0], "e_n": [0.5], "v_ss": [v_ss], "t_s": [t_s],
                          "v_ss_err": [v_ss_err], "t_s_err": [t_s_err],
                          "slip_scatter": [scatter], "slip_fit_ok": [1]})
    if corr is not None:
        frame["v_ss_t_s_corr"] = corr
    frame.to_csv(path, index=False)
    return path


def steady_v_avg(scene) -> float:
    state, reason = exact_steady(scene)
    assert state is not None, reason
    return state.v_avg


def test_linear_band_is_the_exact_steady_state_of_each_draw_and_the_propagated_variance(
        tmp_path):
    """On the paper's linear law (scene parameters: paper) with a fit's covariance: each
    run ends at the exact steady state of its own draw, and the sampled quantiles of the
    steady v_avg match the linearised (propagated) variance within sampling error."""
    cov = np.array([[2.0e-5, -4.0e-5], [-4.0e-5, 1.6e-4]])  # 1-sigma 0.0045 and 0.0126
    scene_path = linear_scene(tmp_path / "scene.yaml")
    fit = fit_with(tmp_path / "fit.yaml", cov)
    n = 64
    table, summary = make_band(scene_path, fit, None, n, seed=5, say=quiet)
    assert summary["samples_used"] == n and summary["rejected"] == {}
    assert summary["sampled"]["linear"].startswith("sampled: covariance of")
    assert "centred on the scene's values (paper)" in summary["sampled"]["linear"]
    final = table[table["t"] == 600.0].iloc[0]
    assert final["n_samples"] == n

    # the same seed draws the same parameters: their exact steady states (an independent
    # path: closed-form Bagnold profile) give the band's quantiles to the solver's accuracy
    plan = plan_band(scene_path, fit, None)
    scenes, _, _ = draw_scenes(plan, n, np.random.default_rng(5))
    exact = np.array([steady_v_avg(s) for s in scenes])
    for suffix, p in QUANTILES.items():
        assert final[f"v_avg_{suffix}"] == pytest.approx(np.quantile(exact, p), rel=2e-3)

    # linearisation: d v_avg / d(tan_theta_r, b) by central differences of the exact steady
    # state, variance g^T C g; the sampled 16-84 % half width estimates 1 sigma with a
    # standard error of about 1.1 sigma / sqrt(n)
    centre = validate_scene(yaml.safe_load(scene_path.read_text()), "c")
    v0 = steady_v_avg(centre)
    step = 1e-5
    grad = np.array([
        (steady_v_avg(replace(centre, laws={"linear": {**LINEAR, key: LINEAR[key] + step}}))
         - steady_v_avg(replace(centre, laws={"linear": {**LINEAR, key: LINEAR[key] - step}})))
        / (2 * step) for key in ("tan_theta_r", "b")])
    sd = float(np.sqrt(grad @ cov @ grad))
    assert sd / v0 > 0.01  # a band worth resolving
    assert final["v_avg_q50"] == pytest.approx(v0, abs=3 * 1.25 * sd / math.sqrt(n) + 1e-3 * v0)
    half = (final["v_avg_q84"] - final["v_avg_q16"]) / 2
    assert half == pytest.approx(sd, abs=3 * 1.1 * sd / math.sqrt(n))
    # the quantities the linear scene holds fixed have a zero-width band
    for q in ("phi_bulk", "h", "v_slip"):
        assert final[f"{q}_q975"] - final[f"{q}_q025"] == pytest.approx(0.0, abs=1e-12)


def test_zero_covariance_gives_a_zero_width_band_on_the_central_run(tmp_path):
    from continuum.outputs import timeseries_frame
    from continuum.stepping import Integrator

    scene_path = linear_scene(tmp_path / "scene.yaml")
    fit = fit_with(tmp_path / "fit.yaml", np.zeros((2, 2)))
    table, summary = make_band(scene_path, fit, None, 16, seed=0, say=quiet)
    central = timeseries_frame(Integrator(validate_scene(
        yaml.safe_load(scene_path.read_text()), "c")).run(progress=False))
    assert list(table["t"]) == list(central["t"])
    for q in QUANTITIES:
        for suffix in QUANTILES:
            np.testing.assert_allclose(table[f"{q}_{suffix}"], central[q], rtol=1e-12,
                                       atol=1e-15, err_msg=f"{q}_{suffix}")


def test_slip_band_follows_the_fit_errors_and_the_measured_scatter(tmp_path):
    """Zero rheology covariance, exponential slip: at t >> t_s the band of v_slip is the
    distribution of v_ss (1 + u), v_ss ~ N(v_ss, err), u ~ N(0, (scatter / 1.96)^2)."""
    v_ss, t_s, v_err, t_err, scatter = 0.5, 20.0, 0.02, 3.0, 0.1
    scene_path = linear_scene(tmp_path / "scene.yaml",
                              slip={"exponential": {"v_ss": v_ss, "t_s": t_s}})
    fit = fit_with(tmp_path / "fit.yaml", np.zeros((2, 2)))
    steady = write_steady(tmp_path / "steady.csv", v_ss, t_s, v_err, t_err, scatter)
    table, summary = make_band(scene_path, fit, steady, 32, seed=2, say=quiet)
    assert summary["sampled"]["slip"].startswith("sampled: v_ss = 0.5 +- 0.02")
    assert "independently (no v_ss_t_s_corr in steady.csv)" in summary["sampled"]["slip"]
    plan = plan_band(scene_path, fit, steady)
    drawn = np.array([s.slip.v_ss for s in draw_scenes(plan, 32, np.random.default_rng(2))[0]])
    final = table[table["t"] == 600.0].iloc[0]
    for suffix, p in QUANTILES.items():  # exp(-t / t_s) < 1e-5 by the steady stop
        assert final[f"v_slip_{suffix}"] == pytest.approx(np.quantile(drawn, p), rel=1e-4)
    # the draws' spread: sd of a product of independent normals (400 more draws)
    many = np.array([s.slip.v_ss for s in draw_scenes(plan, 400, np.random.default_rng(9))[0]])
    s_u = scatter / Z95
    sd = math.sqrt((v_err**2 + v_ss**2) * (1 + s_u**2) - v_ss**2)
    assert many.std(ddof=1) == pytest.approx(sd, rel=3 * math.sqrt(1 / (2 * 400)) + 0.02)
    assert many.mean() == pytest.approx(v_ss, abs=3 * sd / math.sqrt(400))
    # with steady.csv's correlation of (v_ss, t_s), scatter off: t_s follows v_ss
    joint = write_steady(tmp_path / "joint.csv", v_ss, t_s, v_err, t_err, 0.0, corr=0.9)
    drawn = draw_scenes(plan_band(scene_path, fit, joint), 400, np.random.default_rng(3))[0]
    pairs = np.array([[s.slip.v_ss, s.slip.t_s] for s in drawn])
    assert np.corrcoef(pairs.T)[0, 1] == pytest.approx(0.9, abs=3 * (1 - 0.81) / 20)
    np.testing.assert_allclose(pairs.std(axis=0, ddof=1), [v_err, t_err], rtol=0.11)
    # the rheology is held: v_avg = the fixed Bagnold part + v_slip, so the same band width
    for low, high in (("q16", "q84"), ("q025", "q975")):
        assert final[f"v_avg_{high}"] - final[f"v_avg_{low}"] == pytest.approx(
            final[f"v_slip_{high}"] - final[f"v_slip_{low}"], rel=1e-3)


def test_a_draw_outside_the_laws_domain_is_rejected_counted_and_redrawn(tmp_path):
    scene_path = linear_scene(tmp_path / "scene.yaml")
    b_sd = LINEAR["b"]  # 1-sigma as large as b: about 16 % of draws have b <= 0
    fit = fit_with(tmp_path / "fit.yaml", [[1e-6, 0.0], [0.0, b_sd**2]])
    plan = plan_band(scene_path, fit, None)
    scenes, rejected, draws = draw_scenes(plan, 40, np.random.default_rng(4))
    assert len(scenes) == 40 and draws == 40 + sum(rejected.values())
    assert set(rejected) == {"linear: b outside the domain"} and rejected[
        "linear: b outside the domain"] > 0
    assert all(s.laws["linear"]["b"] > 0 for s in scenes)
    # through the whole band: the summary counts them, nothing crashes, no NaN is written
    code = main(["band", str(scene_path), "--fit", str(fit), "--samples", "16", "--seed", "4",
                 "--out", str(tmp_path / "band" / "band.csv")])
    assert code == 0
    summary = json.loads((tmp_path / "band" / "band.json").read_text())
    assert summary["rejected"]["linear: b outside the domain"] > 0
    assert summary["samples_used"] == 16
    assert not pd.read_csv(tmp_path / "band" / "band.csv").isna().any().any()


def _bad(tmp_path: Path, problem: str) -> tuple[list[str], str]:
    scene = linear_scene(tmp_path / "scene.yaml")
    good_fit = fit_with(tmp_path / "fit.yaml", np.zeros((2, 2)))
    args = [str(scene), "--fit", str(good_fit)]
    if problem == "no scene":
        return [str(tmp_path / "nope.yaml"), "--fit", str(good_fit)], "nope.yaml: scene file"
    if problem == "no fit":
        return [str(scene), "--fit", str(tmp_path / "nofit.yaml")], "nofit.yaml: fit file not"
    if problem == "other e_n":
        fit = fit_with(tmp_path / "fit01.yaml", np.zeros((2, 2)), e_n="0.1")
        return [str(scene), "--fit", str(fit)], "fit_info.e_n = 0.1 but the scene has e_n = 0.5"
    if problem == "indefinite":
        fit = fit_with(tmp_path / "bad.yaml", [[1.0, 2.0], [2.0, 1.0]])
        return [str(scene), "--fit", str(fit)], "covariance.linear: covariance is not positive"
    if problem == "wrong parameters":
        fit = fit_with(tmp_path / "bad.yaml", np.zeros((2, 2)), parameters=["a", "b"])
        return [str(scene), "--fit", str(fit)], "parameters ['a', 'b'], expected"
    if problem == "no samples":
        return [*args, "--samples", "0"], "--samples = 0: must be >= 1"
    slip_scene = linear_scene(tmp_path / "slip.yaml",
                              slip={"exponential": {"v_ss": 0.5, "t_s": 20.0}})
    if problem == "slip without steady":
        return [str(slip_scene), "--fit", str(good_fit)], "give its --steady STEADY.csv"
    if problem == "steady of another case":
        steady = write_steady(tmp_path / "steady.csv", 0.7, 20.0, 0.01, 1.0, 0.1)
        return ([str(slip_scene), "--fit", str(good_fit), "--steady", str(steady)],
                "v_ss = 0.7 but the scene has v_ss = 0.5")
    if problem == "bad correlation":
        steady = write_steady(tmp_path / "steady.csv", 0.5, 20.0, 0.01, 1.0, 0.1, corr=1.5)
        return ([str(slip_scene), "--fit", str(good_fit), "--steady", str(steady)],
                "v_ss_t_s_corr = 1.5: must be a number in [-1, 1]")
    raise AssertionError(problem)


@pytest.mark.parametrize("problem", ["no scene", "no fit", "other e_n", "indefinite",
                                     "wrong parameters", "no samples", "slip without steady",
                                     "steady of another case", "bad correlation"])
def test_bad_input_exits_2_naming_the_problem_and_writes_nothing(tmp_path, capsys, problem):
    args, message = _bad(tmp_path, problem)
    out = tmp_path / "out" / "band.csv"
    assert main(["band", *args, "--samples", "16", "--out", str(out)]
                if "--samples" not in args else ["band", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err, err
    assert not out.exists() and not out.with_suffix(".json").exists()


def test_a_fit_without_the_scenes_law_gives_a_rheology_free_band_and_says_so(tmp_path):
    scene_path = linear_scene(tmp_path / "scene.yaml")
    fit = tmp_path / "fit.yaml"
    fit.write_text(yaml.safe_dump({"rheology": {}, "uncertainty": {}, "covariance": {},
                                   "fit_info": {"e_n": "0.5", "linear": {
                                       "skipped": "needs more than 2 points (angles)"}}}))
    plan = plan_band(scene_path, fit, None)
    assert plan.laws == []
    assert plan.notes["linear"] == ("not sampled: the fit left it out (needs more than 2 "
                                    "points (angles))")
    loose = fit_with(tmp_path / "loose.yaml", [[1.0, 0.0], [0.0, 1.0]])
    data = yaml.safe_load(loose.read_text())
    data["fit_info"]["linear"] = {"n_points": 3, "poorly_determined": ["tan_theta_r", "b"]}
    loose.write_text(yaml.safe_dump(data))
    plan = plan_band(scene_path, loose, None)
    assert plan.laws == [] and plan.notes["linear"].startswith(
        "not sampled: the fit does not determine tan_theta_r, b")
    table, summary = make_band(scene_path, loose, None, 16, seed=0, say=quiet)
    assert summary["what"] == "rheology held (no usable fit covariance); slip none, held"
    assert (table["v_avg_q975"] - table["v_avg_q025"]).abs().max() < 1e-12


# --- the figure (compare/plots.py) ----------------------------------------------------------

def _dem():
    t = np.array([100.0, 200.0, 300.0])
    layer = pd.DataFrame({"t": t, "v_avg": [1.0, 2.0, 2.5], "I_bulk": [0.1, 0.2, 0.25],
                          "phi_bulk": [0.8, 0.75, 0.74], "h_bulk": [25.0, 26, 26.5],
                          "h_max": [27.0, 28, 28.5], "v_slip": [0.1, 0.2, 0.3]})
    return analysed_case(28.0, 0.5, "dem28", layer=layer)


def _run(scene: str = "mk_n1_dem_en0.5_theta28"):
    t = np.linspace(3.0, 300.0, 12)
    ts = pd.DataFrame({"t": t, "v_avg": np.sqrt(t) / 6, "I_bulk": 0.3 * (1 - np.exp(-t / 80)),
                       "phi_bulk": 0.82 - 0.08 * t / 300, "h": 24 + 2 * t / 300,
                       "v_slip": 0.3 * (1 - np.exp(-t / 60))})
    return continuum_run(28.0, 0.5, scene, ts)


def _band_table(run) -> pd.DataFrame:
    table = pd.DataFrame({"t": run.timeseries["t"], "n_samples": 64})
    widths = {"q025": -2.0, "q16": -1.0, "q50": 0.0, "q84": 1.0, "q975": 2.0}
    for q in QUANTITIES:
        for suffix, k in widths.items():
            table[f"{q}_{suffix}"] = run.timeseries[q] * (1 + 0.05 * k)
    return table


def write_band_files(folder: Path, run) -> Path:
    folder.mkdir(parents=True)
    _band_table(run).to_csv(folder / "band.csv", index=False)
    (folder / "band.json").write_text(json.dumps({
        "angle": run.theta, "e_n": run.e_n, "scene": run.scene, "samples_used": 64,
        "what": "fit covariance of MK, N1, dilatancy on paper; slip errors + scatter 8 %"}))
    return folder / "band.csv"


def _collection(fig, gid):
    found = [c for ax in fig.axes for c in ax.collections if c.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


def test_figure_shades_each_band_around_its_run_and_its_legend_says_what_it_is():
    run = _run()
    pairs, _ = match_cases([_dem()], [run, _run("jfp_dem_en0.5_theta28")])
    band = Band(source="b", theta=28.0, e_n=0.5, scene=run.scene, table=_band_table(run),
                label="fit covariance of MK; slip none, held", runs=64)
    lonely = Band(source="c", theta=32.0, e_n=0.5, scene=run.scene, table=band.table,
                  label="x", runs=64)
    bands, unmatched = match_bands(pairs, [band, lonely])
    assert list(bands.values()) == [band] and unmatched == [lonely]
    fig = plot_compare(pairs, bands)
    for column in QUANTITIES:
        for low, high in (("q16", "q84"), ("q025", "q975")):
            gid = f"band:{low}-{high}:{column}:theta28:en0.5:{run.scene}"
            ys = _collection(fig, gid).get_paths()[0].vertices[:, 1]
            for suffix in (low, high):  # both edges of the shaded area are the band's
                assert np.all(np.isin(np.round(band.table[f"{column}_{suffix}"], 12),
                                      np.round(ys, 12))), (gid, suffix)
    assert not [c for ax in fig.axes for c in ax.collections
                if "jfp" in str(c.get_gid())]  # no band for the run without one
    texts = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    assert "28 deg, e_n 0.5 (64 runs): fit covariance of MK; slip none, held" in texts
    legend = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert "band: 16-84 % of sampled runs" in legend
    assert "band: 2.5-97.5 % of sampled runs" in legend
    plt.close(fig)
    fig = plot_compare(pairs)
    assert not [c for ax in fig.axes for c in ax.collections if c.get_gid()]
    assert "no uncertainty band given" in " ".join(t.get_text() for t in fig.axes[5].texts)
    plt.close(fig)


def test_figure_command_draws_with_and_without_band_files(tmp_path, capsys):
    dem, run = _dem(), _run()
    dem_dir = tmp_path / "dem"
    dem_dir.mkdir()
    dem.layer.to_csv(dem_dir / "layer.csv", index=False)
    pd.DataFrame({"theta_deg": [28.0], "e_n": [0.5]}).to_csv(dem_dir / "steady.csv", index=False)
    run_dir = write_run_folder(tmp_path / "run", run)
    band = write_band_files(tmp_path / "band", run)
    base = ["figure", "--dem", str(dem_dir), "--continuum", str(run_dir)]
    assert main([*base, "--band", str(band), "--out", str(tmp_path / "with.png")]) == 0
    assert main([*base, "--out", str(tmp_path / "without.png")]) == 0
    assert is_png(tmp_path / "with.png") and is_png(tmp_path / "without.png")
    # several bands after one --band (as the rule passes them): each reaches the figure
    other = _run("jfp_dem_en0.5_theta28")
    other_dir = write_run_folder(tmp_path / "other", other)
    second = write_band_files(tmp_path / "band2", other)
    from chuteflow.figures import draw_figure
    from compare.__main__ import build_parser

    args = build_parser().parse_args(["figure", "compare", "--dem", str(dem_dir), "--continuum",
                                      str(run_dir), str(other_dir), "--band", str(band),
                                      str(second), "--out", str(tmp_path / "two.png")])
    fig = draw_figure(args)
    shaded = {c.get_gid() for ax in fig.axes for c in ax.collections}
    assert {f"band:q16-q84:v_avg:theta28:en0.5:{r.scene}" for r in (run, other)} <= shaded
    plt.close(fig)
    (tmp_path / "band" / "band.json").unlink()
    assert main([*base, "--band", str(band), "--out", str(tmp_path / "broken.png")]) == 2
    assert "band.json" in capsys.readouterr().err
    assert not (tmp_path / "broken.png").exists()


# --- the config key (workflow/lib/config_checks.py) -----------------------------------------

def test_band_samples_config_key():
    assert config_checks.band_samples({"scene": "mk_n1", "parameters": "paper"}) == 0
    assert config_checks.band_samples({"band_samples": 0}) == 0
    assert config_checks.band_samples({"band_samples": 64}) == 64
    for bad, message in ((5, "too few runs"), (-1, "integer >= 0"), (True, "integer >= 0"),
                         (16.5, "integer >= 0")):
        with pytest.raises(config_checks.ConfigError, match=f"compare.band_samples = .*{message}"):
            config_checks.band_samples({"band_samples": bad})


def test_band_frame_counts_only_the_report_times_a_run_reached():
    full = pd.DataFrame({"t": [1.0, 2.0, 3.0], **{q: [1.0, 2.0, 3.0] for q in QUANTITIES}})
    short = pd.DataFrame({"t": [1.0, 2.0, 2.5], **{q: [3.0, 4.0, 9.0] for q in QUANTITIES}})
    table = band_frame([full, short], [1.0, 2.0, 3.0])
    assert list(table["n_samples"]) == [2, 2, 1]
    assert list(table["v_avg_q50"]) == [2.0, 3.0, 3.0]
    assert not table.isna().any().any()


# --- the workflow (workflow/rules/compare.smk) -----------------------------------------------

@slow
@pytest.mark.timeout(900)
def test_workflow_makes_a_band_per_case_and_the_figure_draws_them_all(tiny_workflow, tmp_path):
    """The finished tiny DAG given compare.band_samples = 16: one band per case from the
    scene, this workflow's fit and steady.csv; the figure gets every band; the key at 0 drops
    the band jobs and redraws the figure without them."""
    work = copy_workflow(tiny_workflow, tmp_path)
    config = copy.deepcopy(TINY)
    config["compare"]["band_samples"] = 16
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    angles = config["dem"]["cases"][0]["angles"]
    assert planned_jobs(work) == {"compare_band": len(angles), "compare_figure": 1,
                                  "report_config": 1}
    run = snakemake(work)
    assert run.returncode == 0, run.stderr[-4000:]
    root = work / "results" / "compare" / "mk_n1" / "en0.5" / "tiny"
    for theta in angles:
        table = pd.read_csv(root / f"theta{theta}" / "band" / "band.csv")
        summary = json.loads((root / f"theta{theta}" / "band" / "band.json").read_text())
        assert summary["angle"] == theta and summary["samples_requested"] == 16
        assert summary["fit"] == "results/analysis/en0.5/tiny/fit.yaml"
        assert not table.isna().any().any() and (table["n_samples"] > 0).all()
    log = (work / "results" / "logs" / "figures" / "compare_mk_n1_en0.5_tiny.log").read_text()
    n = len(angles)
    assert f"uncertainty bands drawn: {n} of {n} continuum runs" in log
    assert run.stderr.count("compare_band -> ") == n
    config["compare"]["band_samples"] = 0
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    assert planned_jobs(work) == {"compare_figure": 1, "report_config": 1}
