"""The compiled per-step bookkeeping of ``stepping.Integrator`` against plain-Python references.

``bdf.accept_step`` does in one pass what the integrator did step by step in numpy and Python:
the steady-state test (``stepping._remaining_change`` on a list of the last rates), the layer
mass and average, the smallest solids fraction and the ill-posedness scan. Each is checked
against its reference here, and a whole run of the compiled kernel against the numpy assembly.
"""

# ruff: noqa: E741
from __future__ import annotations

import math

import numpy as np
import pytest

from continuum.bdf import accept_step, ill_posed_scan, max_abs, remaining_change
from continuum.closure import Closure
from continuum.dilation import LayerGeometry, mass_integral
from continuum.fem import P1Layer, assemble
from continuum.kernel import E_GDOT, StageKernel
from continuum.limits import limit_possible, reached_limit
from continuum.scene import load_scene
from continuum.stepping import (
    RATE_WINDOW,
    Integrator,
    _remaining_change,
    _state_rows,
    layer_average,
)


def _scene(n1: bool = True, **numerics):
    return load_scene({"angle": 30.0, "e_n": 0.5, "bed": {"h_min": 10.0},
                       "effects": {"rheology": "mk", "n1": n1, "dilatancy": True,
                                   "dilation": True},
                       "numerics": {"elements": 12, "t_final": 200.0, **numerics},
                       "outputs": {"progress": False}})


def _rates(rng, steps):
    """Rates that decay, wobble, repeat exactly (ties) and vanish, at rising mid times."""
    rv = np.exp(-0.1 * np.arange(steps)) * rng.uniform(0.5, 1.5, steps)
    rh = np.exp(-0.05 * np.arange(steps)) * rng.uniform(0.8, 1.2, steps)
    rv[10:13] = rv[9]  # equal largest rates: the first must be taken
    rh[20] = 0.0
    rv[30] = 0.0
    return rv, rh, np.cumsum(rng.uniform(0.1, 2.0, steps))


def test_remaining_change_ring_matches_the_list_reference():
    rng = np.random.default_rng(11)
    rv, rh, tm = _rates(rng, 60)
    recent, count = np.zeros((RATE_WINDOW, 3)), 0
    reference: list[tuple[float, float, float]] = []
    finite = 0
    for k in range(60):
        current = (rv[k], rh[k], tm[k])
        for index in (0, 1):
            want = _remaining_change(reference, current, index)
            got = remaining_change(recent, count, current[index], tm[k], index)
            assert got == want or (math.isinf(got) and math.isinf(want))
            finite += math.isfinite(want) and want > 0
        reference = [*reference[1 - RATE_WINDOW:], current]
        if count == RATE_WINDOW:
            recent[:-1] = recent[1:].copy()
            count -= 1
        recent[count] = current
        count += 1
    assert finite > 30  # the test saw real relaxation times, not only the inf / 0 branches


def test_accept_step_matches_the_numpy_bookkeeping():
    """Rates, ring, mass, average, min phi and the ill-posedness scan of one accepted step (MK
    without N1, ill-posed where mu falls with I, Sec. III.C)."""
    sc = _scene(n1=False)
    n = 12
    layer = P1Layer(n)
    theta = math.radians(sc.angle)
    geo = LayerGeometry(sc.h_min, sc.phi_max, math.cos(theta), sc.dilation)
    closure = Closure(sc)
    kernel = StageKernel(sc, layer, closure.delta, math.sin(theta), math.cos(theta), geo.mass)
    rng = np.random.default_rng(5)
    v_old = np.cumsum(rng.uniform(0.0, 2.0, n + 1))
    v_old[8:] += np.cumsum(rng.uniform(5.0, 20.0, n - 7))  # large I near the surface
    v_new = v_old + rng.normal(0.0, 0.1, n + 1)
    v_new[4] = v_new[3] - 0.5  # gdot < 0 in one element
    q_old, q_new, t_old, t_new = 0.60, 0.59, 3.0, 3.25
    _, _, h_kernel = kernel.assemble(v_new, q_new, 0.0, np.zeros(n + 1))
    recent = np.array([[2.0, 0.3, 1.0], [1.5, 0.2, 2.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    E_acc = np.zeros_like(kernel.E)
    out = np.zeros(10)
    count = accept_step(v_old, v_new, t_old, t_new, geo.h(q_old), geo.h(q_new), 1e-6, recent,
                        2, kernel.E, E_acc, layer.dxi, layer.xi_mid, closure.delta, out)
    rates = (float(np.max(np.abs((v_new - v_old) / (t_new - t_old)))),
             abs(geo.h(q_new) - geo.h(q_old)) / (t_new - t_old), 0.5 * (t_old + t_new))
    before = [(2.0, 0.3, 1.0), (1.5, 0.2, 2.0)]
    assert count == 3
    np.testing.assert_array_equal(recent[2], rates)
    assert out[0] == _remaining_change(before, rates, 0)
    assert out[1] == _remaining_change(before, rates, 1)
    assert out[2] == max(float(np.max(np.abs(v_new))), 1e-6)
    np.testing.assert_array_equal(E_acc, kernel.E)
    assert h_kernel * out[3] == pytest.approx(mass_integral(h_kernel, kernel.E[6], layer.dxi),
                                              rel=1e-14)
    assert out[4] == pytest.approx(layer_average(layer, v_new), rel=1e-14)
    assert out[5] == kernel.E[6].min()
    assert tuple(out[6:]) == ill_posed_scan(kernel.E, layer.dxi, layer.xi_mid, closure.delta)
    # the scan against its numpy formula (numpy assembly: an independent path)
    ref = assemble(layer, closure, geo, math.sin(theta), v_new, q_new, np.zeros(n + 1), 0.0,
                   True)
    d = ref.state.dtau_dgdot_physical
    bad = (np.abs(ref.gdot) > closure.delta) & (d <= 0)
    assert out[6] == pytest.approx(ref.state.mu.min(), rel=1e-10)
    assert bad.any()  # an ill-posed element exists, so the checks below are not vacuous
    assert out[7] == pytest.approx(float(np.dot(layer.dxi, bad)), rel=1e-12)
    assert out[8] == layer.xi_mid[bad].min()
    # the numpy state in the kernel's rows is the kernel's state
    np.testing.assert_allclose(_state_rows(ref), kernel.E, rtol=1e-10, atol=1e-12)
    assert _state_rows(ref).shape == (E_GDOT + 1, n)


def test_ring_drops_the_oldest_when_full():
    recent = np.arange(RATE_WINDOW * 3, dtype=float).reshape(RATE_WINDOW, 3) + 1.0
    old = recent.copy()
    v = np.zeros(3)
    E = np.ones((E_GDOT + 1, 2))
    count = accept_step(v, v + 1.0, 0.0, 1.0, 1.0, 1.0, 1e-9, recent, RATE_WINDOW, E,
                        np.zeros_like(E), np.full(2, 0.5), np.array([0.25, 0.75]), 1e-9,
                        np.zeros(10))
    assert count == RATE_WINDOW
    np.testing.assert_array_equal(recent[:-1], old[1:])
    np.testing.assert_array_equal(recent[-1], [1.0, 0.0, 0.5])


def test_max_abs():
    x = np.array([0.5, -3.0, 2.0])
    assert max_abs(x) == 3.0
    assert max_abs(np.zeros(0)) == 0.0


def test_limit_possible_is_reached_limits_test():
    """The scalar pre-test says yes exactly where ``reached_limit`` finds an edge."""
    from types import SimpleNamespace

    for dilation in (True, False):
        sc = load_scene({"angle": 30.0, "e_n": 0.5, "bed": {"h_min": 10.0},
                         "effects": {"rheology": "mk", "n1": True, "dilatancy": True,
                                     "dilation": dilation}, "outputs": {"progress": False}})
        layer = P1Layer(4)
        phi_max = sc.laws["dilatancy"]["phi_max"]
        for min_phi in (0.5 * phi_max, 1e-3 * phi_max, 0.9e-3 * phi_max, 0.0):
            for dcq in (1.0, 1e-3, 1e-4):
                phi = np.array([0.5, min_phi, 0.6, 0.4])
                a = SimpleNamespace(state=SimpleNamespace(phi=phi, I=np.ones(4)), h=10.0,
                                    dcon_dq=dcq)
                found = reached_limit(sc, layer, a, 1.0) is not None
                assert limit_possible(sc, float(phi.min()), dcq) == found


def test_compiled_run_matches_the_numpy_run():
    """Same steps, same history and ill-posedness record whether the stages are solved by the
    compiled kernel or the numpy assembly (the bookkeeping takes the same path for both)."""
    sc = _scene(rtol=1e-4)
    fast = Integrator(sc).run()
    slow_integrator = Integrator(sc)
    slow_integrator.kernel = None
    slow = slow_integrator.run()
    assert fast.steps > 50
    assert abs(fast.steps - slow.steps) <= 2
    for key in ("v_avg", "mass", "h"):
        a, b = fast.history[key][-1], slow.history[key][-1]
        assert a == pytest.approx(b, rel=1e-6)
    mass = np.array(fast.history["mass"])
    np.testing.assert_allclose(mass, sc.h_min * sc.phi_max, rtol=1e-12)
    assert fast.ill_posed["min_mu"] == pytest.approx(slow.ill_posed["min_mu"], rel=1e-6)
    assert (fast.ill_posed["first_t"] is None) == (slow.ill_posed["first_t"] is None)
    last = fast.snapshots[-1]
    assert not np.shares_memory(last.state.phi, fast.snapshots[-2].state.phi)
