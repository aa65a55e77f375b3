"""Solver against exact references: steady states, convergence order, Parez, mass, grids, delta.

Small beds (h_min = 10) relax fast (the start-up time scales as h^1.5), so every run here is a
full start from rest to the steady state in a fraction of a second.
"""

# ruff: noqa: E741
from __future__ import annotations

import numpy as np
import pytest

from continuum.closure import Closure
from continuum.dilation import LayerGeometry
from continuum.fem import P1Layer, assemble
from continuum.parez import parez_time_scales, parez_v_avg, parez_velocity
from continuum.references import exact_steady
from continuum.scene import load_scene
from continuum.stepping import Integrator, bulk_average, layer_average

pytestmark = pytest.mark.timeout(120)


def scene(angle, e_n=0.5, rheology="mk", n1=True, dilatancy=True, dilation=None, h_min=10.0,
          elements=50, t_final=10000.0, report_times=None, slip="none", **numerics):
    raw = {
        "angle": angle, "e_n": e_n, "bed": {"h_min": h_min},
        "effects": {"rheology": rheology, "n1": n1, "dilatancy": dilatancy,
                    "dilation": dilatancy if dilation is None else dilation, "slip": slip},
        "numerics": {"elements": elements, "t_final": t_final,
                     "report_times": report_times or [t_final], **numerics},
        "outputs": {"progress": False},
    }
    return load_scene(raw)


def final_bulk(result):
    snap = result.snapshots[-1]
    return {
        "I": bulk_average(result.layer, snap.state.I),
        "phi": bulk_average(result.layer, snap.state.phi),
        "h": snap.h,
        "v_avg": layer_average(result.layer, snap.v),
    }


# ----------------------------------------------------------------------------- Jacobian


@pytest.mark.parametrize(
    "effects",
    [
        dict(rheology="mk", n1=True, dilatancy=True, dilation=True),
        dict(rheology="mk", n1=True, dilatancy=True, dilation=False),
        dict(rheology="jfp", n1=False, dilatancy=True, dilation=True),
        dict(rheology="linear", n1=False, dilatancy=False, dilation=False),
    ],
)
def test_exact_jacobian_matches_finite_differences(effects):
    """The Newton Jacobian (tridiagonal in v + border in q) is the derivative of the residual."""
    sc = scene(30, **effects, elements=12)
    layer = P1Layer(12)
    closure = Closure(sc)
    geo = LayerGeometry(sc.h_min, sc.phi_max, np.cos(np.radians(30)), sc.dilation)
    rng = np.random.default_rng(1)
    v = np.cumsum(rng.uniform(0.5, 3.0, 13)) - 1.0  # increasing: gdot > 0 (one sign)
    v[3] = v[2] - 0.2  # and one element with gdot < 0
    q = 0.7 if sc.dilatancy else sc.phi_constant
    rate_known = rng.normal(size=13)
    c0 = 3.0

    def res(vv, qq):
        a = assemble(layer, closure, geo, 0.5, vv, qq, c0 * vv + rate_known, c0, sc.dilatancy)
        return a.residual, a.constraint

    a = assemble(layer, closure, geo, 0.5, v, q, c0 * v + rate_known, c0, sc.dilatancy)
    dense = np.zeros((12, 12))
    for k in range(12):
        dense[k, k] = a.bands[1, k]
        if k + 1 < 12:
            dense[k, k + 1] = a.bands[0, k + 1]
            dense[k + 1, k] = a.bands[2, k]
    eps = 1e-6
    for j in range(12):
        vp, vm = v.copy(), v.copy()
        vp[j + 1] += eps
        vm[j + 1] -= eps
        (rp, cp), (rm, cm) = res(vp, q), res(vm, q)
        np.testing.assert_allclose(dense[:, j], (rp - rm) / (2 * eps), rtol=1e-5, atol=1e-6)
        if sc.dilatancy:
            assert a.dcon_dv[j] == pytest.approx((cp - cm) / (2 * eps), rel=1e-5, abs=1e-9)
    if sc.dilatancy:
        (rp, cp), (rm, cm) = res(v, q + eps), res(v, q - eps)
        np.testing.assert_allclose(a.dres_dq, (rp - rm) / (2 * eps), rtol=1e-5, atol=1e-6)
        assert a.dcon_dq == pytest.approx((cp - cm) / (2 * eps), rel=1e-6)


# ----------------------------------------------------------------------------- steady states


@pytest.mark.parametrize(
    "angle, e_n, effects",
    [
        (24, 0.5, dict(rheology="jfp", n1=False)),
        (28, 0.5, dict(rheology="jfp", n1=False)),
        (30, 0.5, dict(rheology="mk", n1=True)),
        (36, 0.5, dict(rheology="mk", n1=True)),
        (28, 0.5, dict(rheology="mk", n1=False)),
        (30, 0.5, dict(rheology="mk", n1=True, dilation=False)),
        (30, 0.5, dict(rheology="mk", n1=True, dilatancy=False)),
        (34, 0.1, dict(rheology="mk", n1=True)),
    ],
)
def test_long_time_solution_is_the_exact_steady_state(angle, e_n, effects):
    """Bulk I, phi, h and v_avg at 50 elements within 1e-3 of the exact steady state."""
    sc = scene(angle, e_n, **effects)
    result = Integrator(sc).run()
    exact, reason = exact_steady(sc)
    assert exact is not None, reason
    assert result.steady, "steady state not detected"
    got = final_bulk(result)
    for key, ref in (("I", exact.I), ("phi", exact.phi), ("h", exact.h),
                     ("v_avg", exact.v_avg)):
        assert got[key] == pytest.approx(ref, rel=1e-3), key
    if not sc.dilation:
        assert got["h"] == sc.h_min


@pytest.mark.parametrize("angle, elements, rtol", [
    (36, 50, 2e-4), (36, 60, 2e-4),  # never steady when the last approach ran at rtol
    (34, 40, 1e-4), (38, 50, 2e-4),  # ... and these with the RMS error norm
])
def test_steady_state_is_detected_above_the_steady_tolerance(angle, elements, rtol):
    """At rtol above steady_tol (1e-5) the steps near steady state were allowed errors of
    rtol |v| and v_avg wobbled by more than steady_tol: the steady test never passed and the
    run went on to t_final. The last approach now runs at steady_tol."""
    sc = scene(angle, 0.5, elements=elements, rtol=rtol, atol=rtol * 1e-2)
    result = Integrator(sc).run()
    assert result.steady and result.t_end < sc.numerics["t_final"]
    exact, reason = exact_steady(sc)
    assert exact is not None, reason
    assert final_bulk(result)["v_avg"] == pytest.approx(exact.v_avg, rel=1e-3)


def test_steady_error_falls_with_refinement_at_measured_order():
    """v_avg error vs the exact Bagnold state falls at second order (measured 1.96-1.98 over
    8-64 elements: 2.2e-3, 5.7e-4, 1.5e-4, 3.7e-5); the one-point flux rule makes the discrete
    steady stress exact at the element midpoints, so bulk I is exact to solver tolerance."""
    errors = []
    grids = (8, 16, 32, 64)
    for n in grids:
        sc = scene(28, rheology="jfp", n1=False, elements=n, rtol=1e-6, atol=1e-9,
                   steady_tol=1e-8)
        result = Integrator(sc).run()
        exact, _ = exact_steady(sc)
        errors.append(abs(final_bulk(result)["v_avg"] / exact.v_avg - 1.0))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.8), (errors, orders)
    assert np.all(orders < 2.2), (errors, orders)


# ----------------------------------------------------------------------------- Parez


def test_parez_start_up_series_at_all_times():
    """Linear mu, constant phi and h, no N1, no slip: v_avg(t) and v(y, t) follow the series
    (200 terms: truncation far below the tolerance) within 1e-4 of the steady v_avg at every
    report time, early ones included (measured 1.8e-5 at 100 elements: the P1 error,
    O(N^-2), with rtol 1e-6); for comparison the paper's 3-term series is 3.8e-4 off the
    200-term one at t = 0.5, so it would not pass this test early on."""
    times = [0.5, 1, 2, 5, 10, 20, 50, 100, 200]
    sc = scene(24, rheology="linear", n1=False, dilatancy=False, elements=100, t_final=200,
               report_times=times, rtol=1e-6, atol=1e-9)
    params = sc.mu_params
    args = (24.0, params["tan_theta_r"], params["b"], sc.phi_constant, sc.h_min)
    result = Integrator(sc).run()
    v_steady = parez_v_avg(1e9, *args, n_terms=1)
    for snap in result.snapshots:
        ref = parez_v_avg(snap.t, *args, n_terms=200)
        assert layer_average(result.layer, snap.v) == pytest.approx(ref, abs=1e-4 * v_steady)
        y = result.layer.nodes * sc.h_min
        profile = parez_velocity(y, snap.t, *args, n_terms=200)
        assert np.max(np.abs(snap.v - profile)) < 5e-4 * v_steady, snap.t


def test_parez_one_term_form_at_late_times():
    """The one-term form (with the derived T_1) is a late-time oracle: the solver is within
    1e-3 v_steady of it *beyond the one-term form's own error* (one term vs 200 terms), which
    decays as exp(-t / T_1) (the first mode is not exactly the steady shape)."""
    sc = scene(24, rheology="linear", n1=False, dilatancy=False, elements=100, t_final=200)
    params = sc.mu_params
    args = (24.0, params["tan_theta_r"], params["b"], sc.phi_constant, sc.h_min)
    T = parez_time_scales(*args, n_terms=2)
    times = [2 * T[0], 3 * T[0], 5 * T[0]]
    sc = scene(24, rheology="linear", n1=False, dilatancy=False, elements=100,
               t_final=times[-1], report_times=times, rtol=1e-6, atol=1e-9)
    result = Integrator(sc).run()
    v_steady = parez_v_avg(1e9, *args, n_terms=1)
    from continuum.parez import parez_one_term_v_avg

    for snap in result.snapshots:
        one = parez_one_term_v_avg(snap.t, *args, t1=T[0])
        own_error = abs(parez_v_avg(snap.t, *args, n_terms=200) - one)
        assert own_error < 0.05 * np.exp(-snap.t / T[0]) * v_steady
        got = layer_average(result.layer, snap.v)
        assert abs(got - one) <= own_error + 1e-3 * v_steady


# ----------------------------------------------------------------------------- mass, grids


def test_mass_is_conserved_to_round_off_at_every_step_with_dilation():
    sc = scene(36, t_final=500, slip={"exponential": {"v_ss": 5.0, "t_s": 20.0}})
    result = Integrator(sc).run()
    mass = np.array(result.history["mass"])
    h = np.array(result.history["h"])
    assert len(mass) == result.steps > 20
    assert h.max() > 1.2 * sc.h_min  # the layer did dilate
    np.testing.assert_allclose(mass, sc.h_min * sc.phi_max, rtol=1e-12, atol=0)


def test_three_grids_agree_within_one_percent_in_v_avg():
    """The paper's check, for the well-posed full model at 32 deg, at every report time."""
    times = [2, 5, 10, 20, 50, 100, 200, 500]
    curves = []
    for n in (25, 50, 100):
        sc = scene(32, elements=n, t_final=500, report_times=times)
        result = Integrator(sc).run()
        assert result.ill_posed["first_t"] is None
        curves.append([layer_average(result.layer, s.v) for s in result.snapshots])
    curves = np.array(curves)
    spread = (curves.max(axis=0) - curves.min(axis=0)) / curves.max(axis=0)
    assert np.all(spread < 0.01), spread


def test_results_do_not_depend_on_the_regularisation():
    """sign(gdot) -> gdot / sqrt(gdot^2 + delta^2): the default delta = 1e-6 and 1e-7 give
    v_avg(t) within 1e-4 relative at every report time, start-up included (measured 5e-5 at
    t = 1, where the rigid plug above the basal shear layer is in the |gdot| < delta regime),
    and the difference shrinks with delta (first order)."""
    times = [1, 5, 20, 100, 500]
    curves = []
    for delta in (1e-5, 1e-6, 1e-7):
        sc = scene(30, t_final=500, report_times=times, regularisation=delta, rtol=1e-6)
        result = Integrator(sc).run()
        curves.append([layer_average(result.layer, s.v) for s in result.snapshots])
    curves = np.array(curves)
    np.testing.assert_allclose(curves[1], curves[2], rtol=1e-4)
    coarse = np.abs(curves[0] - curves[2])
    fine = np.abs(curves[1] - curves[2])
    assert fine[0] < 0.3 * coarse[0]


def test_exponential_slip_is_the_base_velocity_and_enters_the_steady_state():
    times = [10, 50, 3000]
    sc = scene(28, rheology="jfp", n1=False, t_final=3000, report_times=times,
               slip={"exponential": {"v_ss": 4.0, "t_s": 30.0}}, stop_at_steady=False)
    result = Integrator(sc).run()
    for snap in result.snapshots:
        assert snap.v[0] == pytest.approx(4.0 * (1 - np.exp(-snap.t / 30.0)), rel=1e-12)
    exact, _ = exact_steady(sc)
    assert exact.v_slip == 4.0
    assert final_bulk(result)["v_avg"] == pytest.approx(exact.v_avg, rel=1e-3)


def test_bdf_weights_are_the_textbook_coefficients_on_equal_steps():
    from continuum.stepping import _derivative_weights, _extrapolation_weights

    h = 0.3
    nodes = [3 * h, 2 * h, h, 0.0]
    np.testing.assert_allclose(np.array(_derivative_weights(nodes)) * h,
                               [11 / 6, -3, 1.5, -1 / 3], rtol=1e-12)
    np.testing.assert_allclose(np.array(_derivative_weights(nodes[:3])) * h, [1.5, -2, 0.5],
                               rtol=1e-12)
    np.testing.assert_allclose(_extrapolation_weights(nodes[1:], 3 * h), [3, -3, 1], rtol=1e-12)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_every_bdf_order_reaches_the_same_steady_state(order):
    sc = scene(30, order=order)
    result = Integrator(sc).run()
    exact, _ = exact_steady(sc)
    assert result.steady
    assert final_bulk(result)["v_avg"] == pytest.approx(exact.v_avg, rel=1e-3)
