"""Hard places of the continuum model: rest, yield, no steady state, ill-posedness, extreme I,
extreme grids; and that switched-off effects are never computed."""

from __future__ import annotations

import numpy as np
import pytest
from test_continuum_solver import final_bulk, scene

from continuum import inertial, rheology
from continuum.outputs import profiles_frame, summary_dict, timeseries_frame
from continuum.references import exact_steady
from continuum.scene import load_scene
from continuum.stepping import Integrator, layer_average

pytestmark = pytest.mark.timeout(120)


def all_finite(result) -> bool:
    frames = (timeseries_frame(result), profiles_frame(result))
    return all(np.isfinite(f.select_dtypes("number").to_numpy()).all() for f in frames)


def test_start_from_rest_is_finite_and_accelerates_monotonically():
    """gdot = 0 everywhere at t = 0: the first steps are taken, v grows monotonically."""
    times = [1e-3, 1e-2, 0.1, 1.0, 10.0]
    sc = scene(30, t_final=10.0, report_times=times)
    result = Integrator(sc).run()
    v_avg = [layer_average(result.layer, s.v) for s in result.snapshots]
    assert all_finite(result)
    assert np.all(np.diff(v_avg) > 0) and v_avg[0] > 0
    # at t = 1e-3 the layer above the basal shear layer accelerates as a plug at about
    # g (sin - mu_s cos) (the yield stress gradient of the hydrostatic head)
    early = result.snapshots[0]
    plug = np.median(early.v[len(early.v) // 2:])
    mu_s = sc.mu_params["mu_s"]
    theta = np.radians(30.0)
    assert plug / 1e-3 == pytest.approx(np.sin(theta) - mu_s * np.cos(theta) * 2 / (2 - (-0.06)),
                                        rel=0.05)


@pytest.mark.parametrize("effects", [dict(rheology="mk", n1=True),
                                     dict(rheology="linear", n1=False, dilatancy=False)])
def test_below_static_friction_the_layer_stays_at_rest(effects):
    """tan(theta) below the yield ratio 2 mu(0) / (2 - f(0)): no flow. With the regularised
    yield the layer creeps at |gdot| ~ delta; v stays below 5 delta h and shrinks with delta."""
    peaks = []
    for delta in (1e-6, 1e-7):
        sc = scene(10, **effects, t_final=200, report_times=[1, 10, 200], regularisation=delta)
        result = Integrator(sc).run()
        exact, reason = exact_steady(sc)
        assert exact is None and "no flow" in reason
        peak = max(np.abs(s.v).max() for s in result.snapshots)
        assert peak < 5 * delta * sc.h_min
        assert result.snapshots[-1].h == pytest.approx(sc.h_min, rel=1e-6)
        peaks.append(peak)
    assert peaks[1] < 0.2 * peaks[0]


def test_jfp_above_mu_m_has_no_steady_state_and_keeps_integrating():
    """JFP at 38 deg: tan(theta) > mu_m; integrates to t_final, v_avg rising, never NaN."""
    times = [10, 50, 100, 200, 500, 1000, 2000]
    sc = scene(38, rheology="jfp", n1=False, t_final=2000, report_times=times)
    result = Integrator(sc).run()
    assert result.t_end == 2000 and not result.steady
    v_avg = timeseries_frame(result)["v_avg"].to_numpy()
    assert np.all(np.diff(v_avg) > 0)
    assert all_finite(result)
    summary = summary_dict(result)
    assert summary["verdict"] == "no steady state"
    assert summary["steady_reached"] is False and summary["exact_steady_state"] is None


def test_mk_without_n1_at_42_deg_is_flagged_ill_posed_and_stops_where_phi_vanishes():
    """mu_mk has its maximum below tan(42 deg): the flow accelerates, the stress-shear rate
    slope turns negative (backward-parabolic) and the diagnostic says where; the basal shear
    then drives I to the end of the dilatancy law (phi = 0 at I = 2.645), where the run stops
    with what it computed. (It used to integrate on to t = 40 with phi = -0.93 and mu < 0 in
    the basal element: a negative solids fraction, written as a result.)"""
    sc = scene(42, n1=False, elements=20, t_final=40, report_times=[10, 20, 40])
    result = Integrator(sc).run()
    assert 20 < result.t_end < 40
    assert result.limit is not None and result.limit.kind == "solids fraction"
    assert [s.t for s in result.snapshots] == [10, 20, result.t_end]
    assert all_finite(result)
    assert all(s.state.phi.min() > 0 for s in result.snapshots)
    assert result.snapshots[-1].state.phi.min() <= 1e-3 * sc.phi_max
    ill = result.ill_posed
    assert ill["first_t"] is not None and ill["max_fraction"] > 0
    summary = summary_dict(result)
    assert summary["well_posedness"]["flagged"] is True
    assert summary["verdict"] == "no steady state"
    assert summary["stop"] == "model limit" and summary["model_limit"]["t"] == result.t_end


def test_mk_with_n1_at_42_deg_for_e01_reaches_the_exact_steady_state_near_I_1_5():
    sc = scene(42, e_n=0.1, t_final=20000)
    result = Integrator(sc).run()
    exact, _ = exact_steady(sc)
    assert exact.I == pytest.approx(1.5, abs=0.15)
    assert result.steady
    got = final_bulk(result)
    for key in ("I", "phi", "h", "v_avg"):
        assert got[key] == pytest.approx(getattr(exact, key), rel=1e-3), key
    assert result.ill_posed["first_t"] is None


@pytest.mark.parametrize("elements, tol", [(2, 0.05), (800, 1e-3)])
def test_very_coarse_and_very_fine_grids(elements, tol):
    """2 and 800 elements: finite, steady, v_avg within the grid's error of the exact state."""
    sc = scene(28, rheology="jfp", n1=False, elements=elements, t_final=4000)
    result = Integrator(sc).run()
    exact, _ = exact_steady(sc)
    assert result.steady and all_finite(result)
    assert final_bulk(result)["v_avg"] == pytest.approx(exact.v_avg, rel=tol)
    assert final_bulk(result)["h"] == pytest.approx(exact.h, rel=tol)


# ----------------------------------------------------------------------------- only what is on


def _forbid(monkeypatch, module, name):
    def boom(*args, **kwargs):
        raise AssertionError(f"{module.__name__}.{name} evaluated although switched off")

    monkeypatch.setattr(module, name, boom)


def test_n1_off_never_evaluates_f(monkeypatch):
    for name in ("n1_ratio", "dn1_ratio_dI"):
        _forbid(monkeypatch, rheology, name)
    _forbid(monkeypatch, inertial, "n1_ratio")
    sc = scene(28, n1=False, t_final=50, report_times=[50])
    result = Integrator(sc).run()
    assert "n1" not in result.calls and result.calls["evaluate"] > 0
    assert layer_average(result.layer, result.snapshots[-1].v) > 0


def test_dilatancy_and_dilation_off_never_evaluate_phi_and_keep_h(monkeypatch):
    for name in ("phi_dilatancy", "dphi_dilatancy_dI"):
        _forbid(monkeypatch, rheology, name)
    sc = scene(28, dilatancy=False, t_final=50, report_times=[10, 50])
    result = Integrator(sc).run()
    assert "dilatancy" not in result.calls
    assert set(result.history["h"]) == {sc.h_min}


def test_dilation_off_keeps_h_exactly_with_dilatancy_on():
    sc = scene(36, dilation=False, t_final=200, report_times=[50, 200])
    result = Integrator(sc).run()
    assert result.calls["dilatancy"] > 0
    assert set(result.history["h"]) == {sc.h_min}
    assert result.snapshots[-1].state.phi.max() < 0.8  # phi did change, h did not


def _literal_switch_30deg(dt_initial, report_times):
    """MK + N1 with the paper's discontinuous f(I) switch at 30 deg, to t = 10000."""
    return load_scene({"angle": 30, "e_n": 0.5, "bed": {"h_min": 10.0},
                       "effects": {"rheology": "mk", "n1": True, "n1_continuous": False},
                       "numerics": {"t_final": 10000, "report_times": report_times,
                                    "dt_initial": dt_initial},
                       "outputs": {"progress": False}})


@pytest.mark.parametrize("dt_initial", [1e-3, 1e-4, 3e-5])
def test_literal_n1_switch_runs_where_the_bulk_avoids_the_jump(dt_initial):
    """The paper's discontinuous f(I) switch (n1_continuous: false) at 30 deg: the start-up
    crosses I* and the steady state (bulk I = 0.43 > I*) is the exact one, whatever the first
    step. Without the large step that jumps the switch after Newton fails below it, whether a
    run got across depended on the step sequence: before the first step was checked, 3e-5
    stalled at t ~ 10; after, 1e-3, 1e-4 and 3e-5 did."""
    sc = _literal_switch_30deg(dt_initial, [10000])
    result = Integrator(sc).run()
    exact, _ = exact_steady(sc)
    assert result.steady
    assert final_bulk(result)["I"] == pytest.approx(exact.I, rel=1e-3)


@pytest.mark.parametrize("dt_initial", [1e-3, 1e-4])
def test_a_report_time_just_past_the_literal_switch_does_not_stall_the_jump(dt_initial):
    """The crossing at 30 deg is at t ~ 9.96: a report at t = 10 used to cut the jumping step
    down to the 0.04 left before it, which has no Newton root, and the run stalled there until
    max_steps (from every dt_initial). Now the jump passes the report, which comes from the
    interpolant through the steps: between the accepted states around it."""
    sc = _literal_switch_30deg(dt_initial, [10, 10000])
    result = Integrator(sc).run()
    exact, _ = exact_steady(sc)
    assert result.steady
    assert final_bulk(result)["I"] == pytest.approx(exact.I, rel=1e-3)
    at_10 = result.snapshots[0]
    assert at_10.t == 10
    t = np.array(result.history["t"])
    v_avg = np.array(result.history["v_avg"])
    after = int(np.searchsorted(t, 10.0))
    assert v_avg[after - 1] < layer_average(result.layer, at_10.v) < v_avg[after]
