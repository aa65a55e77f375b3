"""The compiled stage kernel against the numpy reference assembly and scipy's banded solver.

Two independent paths of the same equations: ``fem.assemble`` + ``Closure.evaluate`` (numpy,
per-call checked laws) and ``kernel.assemble_stage`` (one compiled loop). They must agree to
round-off on every law and effect, including gdot < 0, gdot = 0, the N1 branch switch, the
free surface (sigma_yy = 0) and the uncapped/capped inertial number without N1.
"""

# ruff: noqa: E741
from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_banded

from continuum import stepping
from continuum.closure import Closure
from continuum.dilation import LayerGeometry
from continuum.fem import P1Layer, assemble
from continuum.kernel import (
    E_GDOT,
    J_DCON,
    J_DIAG,
    J_DQ,
    J_LOW,
    J_RES,
    J_UP,
    StageKernel,
    converged,
    solve_bordered,
)
from continuum.scene import load_scene
from continuum.stepping import Integrator

EFFECTS = [
    dict(rheology="mk", n1=True, dilatancy=True, dilation=True),
    dict(rheology="mk", n1=True, n1_continuous=False, dilatancy=True, dilation=True),
    dict(rheology="mk", n1=True, dilatancy=True, dilation=False),
    dict(rheology="mk", n1=False, dilatancy=True, dilation=True),
    dict(rheology="jfp", n1=False, dilatancy=True, dilation=True),
    dict(rheology="jfp", n1=True, dilatancy=False, dilation=False),
    dict(rheology="linear", n1=False, dilatancy=False, dilation=False),
]


def _scene(effects, e_n=0.5, angle=33.0):
    return load_scene({"angle": angle, "e_n": e_n, "bed": {"h_min": 10.0},
                       "effects": effects, "outputs": {"progress": False}})


def _state(n, rng, scale):
    v = np.cumsum(rng.uniform(0.0, scale, n + 1))
    v[3] = v[2] - 0.3  # one element with gdot < 0
    v[6] = v[5]  # one at rest
    return v


@pytest.mark.parametrize("effects", EFFECTS)
@pytest.mark.parametrize("scale", [0.05, 3.0, 300.0])  # below I_c, around it, capped I
def test_kernel_assembly_matches_numpy(effects, scale):
    sc = _scene(effects)
    n = 16
    layer = P1Layer(n)
    theta = np.radians(sc.angle)
    geo = LayerGeometry(sc.h_min, sc.phi_max, np.cos(theta), sc.dilation)
    closure = Closure(sc)
    kernel = StageKernel(sc, layer, closure.delta, np.sin(theta), np.cos(theta), geo.mass)
    rng = np.random.default_rng(7)
    v = _state(n, rng, scale)
    known = rng.normal(size=n + 1)
    q = 0.62 if sc.dilatancy else sc.phi_constant
    c0 = 4.0
    ref = assemble(layer, closure, geo, np.sin(theta), v, q, c0 * v + known, c0, sc.dilatancy)
    constraint, dcon_dq, h = kernel.assemble(v, q, c0, known)
    J, E = kernel.J, kernel.E

    def close(a, b):  # the kernel is compiled fast-math (FMA, reassociation): 1e-10, not 1e-12
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10 * (1 + np.max(np.abs(b))))

    close(E[E_GDOT], ref.gdot)
    for row, name in enumerate(("I", "dI_dabs", "mu", "dmu_dI", "P", "dP_dI", "phi", "dphi_dI",
                                "S", "dS", "tau")):
        close(E[row], getattr(ref.state, name))
    close(J[J_RES], ref.residual)
    close(J[J_DIAG], ref.bands[1])
    close(J[J_UP, :-1], ref.bands[0, 1:])
    close(J[J_LOW, :-1], ref.bands[2, :-1])
    assert h == ref.h
    if sc.dilatancy:
        close(J[J_DQ], ref.dres_dq)
        close(J[J_DCON], ref.dcon_dv)
        assert constraint == pytest.approx(ref.constraint, rel=1e-12, abs=1e-14)
        assert dcon_dq == pytest.approx(ref.dcon_dq, rel=1e-12)


@pytest.mark.parametrize("effects", EFFECTS)
@pytest.mark.parametrize("scale", [0.05, 3.0, 300.0])
def test_assembly_without_jacobian_gives_the_same_residual_state_and_constraint(effects, scale):
    """The last assembly of a converged Newton stage skips the Jacobian (kernel.newton_stage);
    everything else it leaves must be the full assembly's, bit for bit."""
    from continuum.kernel import assemble_stage

    sc = _scene(effects)
    n = 16
    layer = P1Layer(n)
    theta = np.radians(sc.angle)
    geo = LayerGeometry(sc.h_min, sc.phi_max, np.cos(theta), sc.dilation)
    kernel = StageKernel(sc, layer, Closure(sc).delta, np.sin(theta), np.cos(theta), geo.mass)
    rng = np.random.default_rng(11)
    v = _state(n, rng, scale)
    known = rng.normal(size=n + 1)
    q = 0.62 if sc.dilatancy else sc.phi_constant
    out = []
    for jac in (True, False):
        J = np.full_like(kernel.J, np.nan)  # what a skipped row would leave behind
        E = np.zeros_like(kernel.E)
        scalars = assemble_stage(v, q, 4.0, known, kernel.p, kernel.L, E, J, jac)
        out.append((scalars, E, J))
    (full, E_full, J_full), (part, E_part, J_part) = out
    assert part == full
    np.testing.assert_array_equal(E_part, E_full)
    np.testing.assert_array_equal(J_part[J_RES], J_full[J_RES])
    assert np.isfinite(J_full[J_DIAG]).all() and np.isnan(J_part[J_DIAG]).all()  # skipped


@pytest.mark.parametrize("pivot", [False, True])
def test_bordered_solve_matches_scipy(pivot):
    """The pivoting tridiagonal solve + Schur complement against solve_banded + the same border;
    ``pivot`` makes sub-diagonals dominate so that every row interchange path is taken."""
    rng = np.random.default_rng(3)
    n = 40
    J = np.zeros((6, n))
    J[J_DIAG] = rng.normal(size=n) + (0.0 if pivot else 6.0)
    J[J_LOW, :-1] = rng.normal(size=n - 1) * (5.0 if pivot else 1.0)
    J[J_UP, :-1] = rng.normal(size=n - 1)
    J[J_RES] = rng.normal(size=n)
    J[J_DQ] = rng.normal(size=n)
    J[J_DCON] = rng.normal(size=n)
    constraint, dcon_dq = 0.3, 1.7
    bands = np.zeros((3, n))
    bands[1] = J[J_DIAG]
    bands[0, 1:] = J[J_UP, :-1]
    bands[2, :-1] = J[J_LOW, :-1]
    sol = solve_banded((1, 1), bands, np.column_stack([J[J_RES], J[J_DQ]]))
    dq_ref = (constraint - J[J_DCON] @ sol[:, 0]) / (dcon_dq - J[J_DCON] @ sol[:, 1])
    dv_ref = sol[:, 0] - sol[:, 1] * dq_ref
    W = np.zeros((6, n))
    dv = np.zeros(n)
    ok, dq = solve_bordered(J, constraint, dcon_dq, True, W, dv)
    assert ok
    dense = np.diag(J[J_DIAG]) + np.diag(J[J_LOW, :-1], -1) + np.diag(J[J_UP, :-1], 1)
    # the pivoting case is ill-conditioned (cond ~1.6e10): two correct solvers that round
    # differently agree only to about cond x eps; the backward error is small in both
    tol = 1e-9 if not pivot else 1e-14 * np.linalg.cond(dense)
    assert dq == pytest.approx(dq_ref, rel=max(1e-10, tol))
    np.testing.assert_allclose(dv, dv_ref, rtol=tol, atol=1e-12)
    def residual(x, y):  # the bordered system's first rows
        return np.abs(dense @ x + J[J_DQ] * y - J[J_RES]).max()

    scale = 1e-13 * np.abs(dense).max() * np.abs(dv).max()
    assert residual(dv, dq) <= 10.0 * residual(dv_ref, dq_ref) + scale


def test_singular_system_is_reported_not_solved():
    n = 5
    J = np.zeros((6, n))
    J[J_RES] = 1.0
    ok, _ = solve_bordered(J, 0.0, 1.0, False, np.zeros((6, n)), np.zeros(n))
    assert not ok


# ----------------------------------------------------------------------------- BDF bookkeeping


def test_compiled_bdf_weights_and_predictor_match_the_python_formulas():
    from continuum.bdf import PastSolutions, stage_inputs
    from continuum.stepping import _derivative_weights, _extrapolation_weights

    rng = np.random.default_rng(5)
    past = PastSolutions(6, 4)
    times = np.cumsum(rng.uniform(0.1, 1.0, 8))
    for t in times[:-1]:  # 7 pushes into a ring of 6: the oldest is dropped
        past.push(float(t), rng.normal(size=4), float(rng.uniform(0.5, 0.9)), 1.0)
    assert past.count == 6 and past.t[0] == times[1]
    t_new = float(times[-1])
    for k, extra in [(k, extra) for k in range(1, 6) for extra in (0, 1)]:
        known, guess = np.empty(4), np.empty(4)
        c0, q_guess = stage_inputs(past.t, past.V, past.q, past.count, k, t_new, known, guess,
                                   past.nodes_buf, past.weights_buf, extra)
        nodes = [t_new] + [past.t[past.count - 1 - j] for j in range(k)]
        alpha = _derivative_weights(nodes)
        # the predictor goes through k + extra past points (degree k - 1 + extra)
        m = min(k + extra, past.count)
        lagrange = _extrapolation_weights([past.t[past.count - 1 - j] for j in range(m)], t_new)
        rows = [past.V[past.count - 1 - j] for j in range(m)]
        assert c0 == alpha[0]
        want_known = sum(a * r for a, r in zip(alpha[1:], rows[:k], strict=True))
        want_guess = sum(w * r for w, r in zip(lagrange, rows, strict=True))
        np.testing.assert_array_equal(known, want_known)
        np.testing.assert_array_equal(guess, want_guess)
        assert q_guess == pytest.approx(
            sum(w * past.q[past.count - 1 - j] for j, w in enumerate(lagrange)), rel=1e-14)


@pytest.mark.parametrize("k", [1, 2, 3, 5])
def test_local_error_is_exact_for_a_polynomial_of_degree_k_plus_1(k):
    """For y = c t^(k+1) + lower terms the (k+1)-th divided difference is c exactly, so the
    estimate is rms(c) |prod_j (t_new - t_j) / alpha_0| / (atol + rtol max|y|), the root mean
    square over the nodes."""
    from continuum.bdf import PastSolutions, derivative_weights, local_error

    rng = np.random.default_rng(k)
    times = np.cumsum(rng.uniform(0.2, 1.0, k + 2))
    coeff = np.array([2.0, -0.5, 0.0])

    def y(t):
        return coeff * t ** (k + 1) + 3.0 * t + 1.0

    past = PastSolutions(k + 1, 3)
    for t in times[:-1]:
        past.push(float(t), y(t), 0.7, 10.0)  # constant h: no height error
    t_new = float(times[-1])
    nodes = np.array([t_new] + [times[-2 - j] for j in range(k)])
    alpha = np.zeros(k + 1)
    derivative_weights(nodes, k + 1, alpha)
    atol, rtol = 1e-6, 1e-4
    err = local_error(past.t, past.V, past.h, past.count, k, t_new, y(t_new), 10.0, alpha[0],
                      atol, rtol, past.nodes_buf, past.dd_buf)
    factor = np.prod(t_new - nodes[1:]) / alpha[0]
    scale = atol + rtol * max(np.abs(y(t_new)).max(), np.abs(y(times[-2])).max())
    rms_coeff = np.sqrt(np.mean(coeff**2))  # the root mean square over the nodes
    assert err == pytest.approx(abs(factor) * rms_coeff / scale, rel=1e-8)


@pytest.mark.parametrize("size, last, expected", [
    (1.0, np.inf, True),        # within the tolerance: the plain test
    (0.5, 2.0, True),
    (10.0, np.inf, False),      # one correction only (or after a damped one): no rate yet
    (10.0, 1e6, True),          # rho = 1e-5: remaining error ~1e-4 of the tolerance
    (10.0, 20.0, False),        # rho = 0.5: remaining error ~10 tolerances
    (10.0, 10.0, False),        # not contracting
    (30.0, 10.0, False),        # diverging
])
def test_newton_stop_estimates_the_remaining_error_from_the_contraction(size, last, expected):
    assert converged(size, last) is expected


def test_newton_stop_saves_iterations_without_moving_the_solution(monkeypatch):
    """The rate test stops a quadratically converging stage one iteration early; the run takes
    the same steps and ends where the plain test's run ends, to well below the Newton
    tolerance (numpy path, where the stop test is looked up at run time)."""
    sc = load_scene({"name": "stop", "angle": 30, "e_n": 0.5,
                     "effects": {"rheology": "mk", "n1": True, "dilatancy": True},
                     "numerics": {"elements": 50, "rtol": 1e-4, "t_final": 50,
                                  "stop_at_steady": False},
                     "outputs": {"progress": False}})

    def run():
        integrator = Integrator(sc)
        integrator.kernel = None
        return integrator, integrator.run()

    rate, fast = run()
    monkeypatch.setattr(stepping, "converged", lambda size, last: size <= 1.0)
    plain, slow = run()
    assert fast.steps == slow.steps
    assert rate.newton_iterations < plain.newton_iterations
    np.testing.assert_allclose(fast.snapshots[-1].v, slow.snapshots[-1].v, rtol=1e-8,
                               atol=1e-10)


@pytest.mark.parametrize("alpha", [0.99, 0.85, 1.2])
@pytest.mark.parametrize("d", [0.0, 1e-9, -3e-7, 5e-4, -9.9e-4, 2e-3, -0.5, 3.0])
def test_power_from_the_last_assembly_is_the_power(alpha, d):
    """I^(alpha - 1) from the last assembly's pair (I, dphi) by the series for |d| < 1e-3
    and by the power beyond: both within 1e-15 of I ** (alpha - 1)."""
    from continuum.kernel import power_from_last

    a_d, i_last = 0.31, 0.37
    dphi_last = -a_d * alpha * i_last ** (alpha - 1.0)
    I = i_last * (1.0 + d)
    got = power_from_last(I, alpha, a_d, i_last, dphi_last)
    assert got == pytest.approx(I ** (alpha - 1.0), rel=1e-15)


def test_power_from_the_last_assembly_needs_a_usable_last_state():
    """No usable last state (I below 1e-12, no dilatancy coefficient, or a wrong pair): the
    plain power; alpha = 1: exactly 1."""
    from continuum.kernel import power_from_last

    assert power_from_last(0.2, 1.0, 0.31, 0.2, 123.0) == 1.0
    assert power_from_last(0.2, 0.9, 0.31, 1e-13, -5.0) == 0.2 ** -0.1
    assert power_from_last(0.2, 0.9, 0.0, 0.2, 0.0) == 0.2 ** -0.1
    # a pair that is not (I, -a alpha I^(alpha - 1)) gives a wrong value: the pair is the contract
    assert power_from_last(0.2, 0.9, 0.31, 0.2, -1.0) != pytest.approx(0.2 ** -0.1)
