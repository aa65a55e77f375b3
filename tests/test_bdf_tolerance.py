"""What the tolerance buys: the achieved error of v_avg(t) at rtol r against a run converged in
time on the same grid, and the local error estimate against the true local error of a step."""

from __future__ import annotations

import numpy as np
import pytest

from continuum.attempt import OUT_ERR
from continuum.bdf import PastSolutions, stage_inputs
from continuum.kernel import OK
from continuum.scene import load_scene
from continuum.stepping import Integrator, layer_average

REPORTS = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000]
SCENES = [(24.0, 0.5), (36.0, 0.5), (42.0, 0.1)]  # the accuracy study's (continuum/accuracy.py)


def _scene(angle, e_n, rtol, elements=8, order=None, reports=REPORTS):
    numerics = {"elements": elements, "rtol": rtol, "atol": rtol * 1e-2,
                "t_final": reports[-1], "report_times": reports, "stop_at_steady": False}
    if order is not None:
        numerics["order"] = order
    return load_scene({
        "name": "tolerance", "angle": angle, "e_n": e_n, "bed": {"h_min": 25},
        "effects": {"rheology": "mk", "n1": True, "dilatancy": True, "dilation": True,
                    "slip": {"exponential": {"v_ss": 10.0, "t_s": 50.0}}},
        "numerics": numerics, "outputs": {"progress": False}})


def _v_avg(scene):
    result = Integrator(scene).run()
    return np.array([layer_average(result.layer, s.v) for s in result.snapshots])


@pytest.mark.parametrize(("angle", "e_n"), SCENES)
def test_achieved_error_is_within_a_few_tolerances_and_falls_with_it(angle, e_n):
    """With the default order cap 5 the largest relative error of v_avg over the report times
    stays below 2 rtol at rtol 1e-4 and 4 rtol at 1e-5 (measured 0.14 / 1.28 / 0.64 and 1.43 /
    2.28 / 2.37 at 24 / 36 / 42 deg). The old default, order <= 3, reached 1.28 / 3.91 / 3.61
    and 3.57 / 8.82 / 8.93: the errors of ~20 steps add up on the slow way to steady, and
    order 3 needs more of them."""
    reference = _v_avg(_scene(angle, e_n, 1e-10))
    errors = {}
    for rtol in (1e-4, 1e-5, 1e-6):
        curve = _v_avg(_scene(angle, e_n, rtol))
        errors[rtol] = float(np.max(np.abs(curve - reference) / np.abs(reference)))
    assert errors[1e-4] < 2 * 1e-4
    assert errors[1e-5] < 4 * 1e-5
    # per-step error control: the error falls slower than rtol (rtol^(k / (k + 1)) at a fixed
    # order k), and not at all while another error dominates (24 deg, 1e-4 to 1e-5)
    assert errors[1e-6] < errors[1e-5] and errors[1e-6] < errors[1e-4] / 2

def test_local_error_estimate_matches_the_true_local_error():
    """Each accepted step of a run at rtol 1e-5, redone from the exact past (a run at rtol 1e-11
    reporting at the run's step times): the error it makes against the exact solution, in the
    estimate's units, is within the tolerance and not far below what the estimate said (median
    ratio measured 0.77 at 50 elements; here, 8 elements, 0.32 with Newton started from the
    degree k - 1 extrapolation and 0.29 from the degree k one, the steps differing)."""
    import continuum.stepping as stepping

    sc = _scene(36.0, 0.5, 1e-5, reports=[200])
    estimates = {}
    original = stepping.attempt_step

    def recording(pt, PV, pq, ph, count, k, t_new, *rest):
        status = original(pt, PV, pq, ph, count, k, t_new, *rest)
        err = rest[-1][OUT_ERR]
        if status == OK and err <= 1.0:
            estimates[t_new] = (k, err)
        return status

    stepping.attempt_step = recording
    try:
        run = Integrator(sc).run()
    finally:
        stepping.attempt_step = original
    times = [0.0, *run.history["t"]]
    exact_scene = _scene(36.0, 0.5, 1e-11, order=5, reports=times)
    exact = {s.t: s for s in Integrator(exact_scene).run().snapshots}
    n = sc.numerics["elements"] + 1
    ratios, true_errors = [], []
    for i in range(3, len(times)):
        k, estimate = estimates[times[i]]
        if times[i] < 1.0 or estimate < 1e-3:  # the start-up, and steps no error limited
            continue
        past = PastSolutions(6, n)
        for j in range(i - k - 1, i):
            s = exact[times[j]]
            past.push(s.t, s.v, s.q, s.h)
        known, guess = np.empty(n), np.empty(n)
        c0, q_guess = stage_inputs(past.t, past.V, past.q, past.count, k, times[i], known,
                                   guess, past.nodes_buf, past.weights_buf, 1)
        v, _, _ = Integrator(sc)._stage_kernel(c0, known, times[i], guess, q_guess, full=False)
        want = exact[times[i]].v
        scale = sc.numerics["atol"] + sc.numerics["rtol"] * max(
            np.abs(want).max(), np.abs(exact[times[i - 1]].v).max())
        true = float(np.sqrt(np.mean((v - want) ** 2)) / scale)  # the estimate's norm
        ratios.append(true / estimate)
        true_errors.append(true)
    assert len(ratios) > 20
    assert 0.2 < float(np.median(ratios)) < 2.0
    assert float(np.quantile(true_errors, 0.9)) < 1.5


@pytest.mark.parametrize(("angle", "e_n"), SCENES[1:])
def test_first_step_is_held_to_the_tolerance_whatever_dt_initial(angle, e_n):
    """The first step from rest has no past for an error estimate; the second step's estimate
    checks it afterwards and the run restarts with a smaller one. Unchecked, a first step of
    1e-2 left v_avg at t = 1 off by 1.7e-5 / 1.2e-5 at rtol 1e-7 (25 elements, 36 / 42 deg;
    0.8e-5 at 800 elements), which no tolerance removed; checked, 2e-8 / 3e-9."""
    values, results = [], []
    for dt_initial in (1e-2, 1e-8):
        scene = _scene(angle, e_n, 1e-7, elements=25, reports=[1.0])
        scene.numerics["dt_initial"] = dt_initial
        result = Integrator(scene).run()
        values.append(layer_average(result.layer, result.snapshots[-1].v))
        results.append(result)
    assert values[0] == pytest.approx(values[1], rel=1e-6)
    restarted = results[0]
    assert restarted.history["dt"][0] < 1e-4  # the run kept is the one that started smaller
    assert len(restarted.history["t"]) == restarted.steps  # and only its steps are recorded
    assert restarted.rejected >= 2  # the discarded start's two attempts count as rejected


def test_a_run_that_one_step_would_finish_still_checks_its_first_step():
    """The first step leaves room for a second, whose estimate checks it: with t_final =
    dt_initial the first step used to be the whole run, unchecked (1.4 % off in v_avg at rtol
    1e-6 against a run started at 1e-10; now 2e-6)."""
    values = []
    for dt_initial in (1e-4, 1e-10):
        scene = _scene(36.0, 0.5, 1e-6, elements=25, reports=[1e-4])
        scene.numerics["dt_initial"] = dt_initial
        scene.numerics["atol"] = 1e-10
        result = Integrator(scene).run()
        assert result.steps >= 2
        values.append(layer_average(result.layer, result.snapshots[-1].v))
    assert values[0] == pytest.approx(values[1], rel=1e-4)


def test_discarded_starts_count_in_the_totals_not_in_the_kept_run():
    """After a restart the snapshots and history count the kept run's own Newton iterations
    (the t = 0 report: none), the result's total also the discarded starts'; and the
    discarded attempts count towards max_steps."""
    import continuum.stepping as stepping
    from continuum.stepping import SolverError

    scene = _scene(36.0, 0.5, 1e-6, elements=20, reports=[0.0, 1e-3, 1.0])
    scene.numerics["dt_initial"] = 1e-2
    result = Integrator(scene).run()
    assert result.snapshots[0].steps == 0 and result.snapshots[0].newton_iterations == 0
    assert result.history["newton"][-1] == result.snapshots[-1].newton_iterations
    assert result.newton_iterations > result.snapshots[-1].newton_iterations  # + discarded

    attempts = []
    original = stepping.attempt_step

    def counting(*args):
        attempts.append(1)
        return original(*args)

    scene.numerics["max_steps"] = 30
    stepping.attempt_step = counting
    try:
        with pytest.raises(SolverError, match="max_steps = 30"):
            Integrator(scene).run()
    finally:
        stepping.attempt_step = original
    assert len(attempts) <= 30
