# ruff: noqa: E741  (I is the paper's inertial number)
"""The law registry (continuum/laws.py) is the one place a law is declared: a throwaway law,
added in this test alone, goes through the scene validation, a continuum run to its exact
steady state, a fit on synthetic points and the rheology figure, with nothing else edited."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import yaml
from figure_helpers import xy

from analysis import laws
from analysis.fits import check_admissible, fit_rheology
from analysis.plots_rheology import plot_rheology
from chuteflow.paper import paper_values
from continuum import rheology
from continuum.laws import LAWS, Law, law_names
from continuum.references import exact_steady
from continuum.scene import SceneError, load_scene
from continuum.stepping import Integrator, bulk_average, layer_average

TANH = {"mu_s": 0.25, "mu_m": 0.75, "I0": 0.4}


def mu_tanh(I, mu_s, mu_m, I0):
    """A made-up friction law: mu = mu_s + (mu_m - mu_s) tanh(I / I0)."""
    return mu_s + (mu_m - mu_s) * np.tanh(np.asarray(I, dtype=float) / I0)


def dmu_tanh_dI(I, mu_s, mu_m, I0):
    return (mu_m - mu_s) / I0 / np.cosh(np.asarray(I, dtype=float) / I0) ** 2


@pytest.fixture
def tanh_law(monkeypatch) -> Law:
    law = Law(name="tanh", kind="mu", title="tanh mu(I) (a test's law)", short="TANH",
              function=mu_tanh, derivative=dmu_tanh_dI, parameters=("mu_s", "mu_m", "I0"),
              domain=(("mu_s", lambda p: p["mu_s"] >= 0, "mu_s >= 0"),
                      ("mu_m", lambda p: p["mu_m"] > p["mu_s"], "mu_m > mu_s"),
                      ("I0", lambda p: p["I0"] > 0, "I0 > 0")),
              fit_start=lambda x, y: [float(y.min()), float(y.max()), 0.3],
              fit_bounds=lambda x, y: ([0.0, 0.0, 1e-6], [np.inf, np.inf, np.inf]),
              fit_label="tanh", colour="tab:purple")
    monkeypatch.setitem(LAWS, "tanh", law)
    return law


def parameter_file(tmp_path, row: dict) -> str:
    """The paper's table plus a tanh row for e_n = 0.5."""
    table = paper_values()
    table["rheology"]["tanh"] = {"0.5": row}
    path = tmp_path / "tanh.yaml"
    path.write_text(yaml.safe_dump(table))
    return str(path)


def tanh_scene(parameters: str, **numerics):
    raw = {"angle": 30, "e_n": 0.5, "parameters": parameters, "bed": {"h_min": 10.0},
           "effects": {"rheology": "tanh", "n1": True, "dilatancy": True, "dilation": True},
           "numerics": {"elements": 30, "t_final": 10000.0, "report_times": [10000.0],
                        **numerics},
           "outputs": {"progress": False}}
    return load_scene(raw)


def test_an_unregistered_law_is_refused_by_the_scene(tmp_path):
    with pytest.raises(SceneError, match="effects.rheology = 'tanh': allowed linear, jfp, mk"):
        tanh_scene(parameter_file(tmp_path, TANH))


def test_the_scene_validates_a_registered_law_and_its_domain(tmp_path, tanh_law):
    assert law_names("mu") == ("linear", "jfp", "mk", "tanh")
    scene = tanh_scene(parameter_file(tmp_path, TANH))
    assert scene.rheology == "tanh" and scene.mu_params == TANH
    bad = parameter_file(tmp_path, {**TANH, "mu_m": 0.1})
    with pytest.raises(SceneError, match=r'rheology\.tanh\."0\.5"\.mu_m = 0\.1: outside the '
                                         r"tanh law's domain \(needs mu_m > mu_s\)"):
        tanh_scene(bad)
    with pytest.raises(SceneError, match="lacks parameter 'I0'"):
        tanh_scene(parameter_file(tmp_path, {"mu_s": 0.25, "mu_m": 0.75}))


@pytest.mark.timeout(120)
def test_a_continuum_run_of_the_law_reaches_its_exact_steady_state(tmp_path, tanh_law):
    scene = tanh_scene(parameter_file(tmp_path, TANH))
    exact, reason = exact_steady(scene)
    assert exact is not None, reason
    # steady balance with N1 (Eqs. 5, 11-13): tau / sigma_yy = mu(I) 2 / (2 - f(I)) = tan(theta)
    f = rheology.n1_ratio(exact.I, **scene.n1_params)
    assert mu_tanh(exact.I, **TANH) * 2.0 / (2.0 - f) == pytest.approx(
        math.tan(math.radians(30)), rel=1e-9)
    result = Integrator(scene).run()
    assert result.steady
    snap = result.snapshots[-1]
    assert bulk_average(result.layer, snap.state.I) == pytest.approx(exact.I, rel=1e-3)
    assert layer_average(result.layer, snap.v) == pytest.approx(exact.v_avg, rel=2e-3)


def synthetic_steady(seed: int = 3) -> pd.DataFrame:
    """Steady bulk rows on the tanh law and the paper's phi and N1/P laws (e_n = 0.5)."""
    rng = np.random.default_rng(seed)
    inertial = np.linspace(0.05, 0.9, 9)
    return pd.DataFrame({
        "theta_deg": np.linspace(20, 42, 9), "I_bulk": inertial,
        "mu_bulk": mu_tanh(inertial, **TANH) + rng.normal(0, 1e-4, 9),
        "phi_bulk": laws.phi_dilatancy(inertial, 0.82, 0.31, 1.0),
        "N1_over_P_bulk": laws.n1_over_p(inertial, 0.1, 0.43, -0.1, -0.06),
        "is_steady": 1, "e_n": 0.5,
    })


def test_the_fit_and_the_figure_take_the_law_from_the_registry(tanh_law):
    steady = synthetic_steady()
    result = fit_rheology(steady, "0.5", partial=True)
    fitted = result["rheology"]["tanh"]["0.5"]
    for key, value in TANH.items():
        assert fitted[key] == pytest.approx(value, rel=2e-2), key
    assert result["fit_info"]["tanh"]["n_points"] == 9
    check_admissible("tanh", fitted)
    with pytest.raises(ValueError, match="fitted TANH parameters .* the law's domain: I0 > 0"):
        check_admissible("tanh", {**fitted, "I0": -1.0})
    fig = plot_rheology(steady, 0.5, fit=result["rheology"], paper=None)
    x, y = xy(fig, "fit:tanh")
    np.testing.assert_allclose(y, mu_tanh(x, **fitted))
    line = [a for a in fig.axes[0].lines if a.get_gid() == "fit:tanh"][0]
    assert line.get_color() == "tab:purple"
