"""One attempted BDF step in one compiled call: predictor, Newton stage, local error estimate.

``Integrator.run`` called ``bdf.stage_inputs``, ``kernel.newton_stage`` and ``bdf.local_error``
one after another from Python, with the slip value, the Newton tolerances and the new height
worked out in between: about a quarter of a step's Python time on 400 elements. This is the
same sequence, the same arithmetic, in one call.
"""

from __future__ import annotations

from numba import njit

from .bdf import local_error, max_abs, stage_inputs
from .kernel import OK, newton_stage

#: what ``attempt_step`` leaves in ``out``
OUT_Q, OUT_MERIT, OUT_ITERATIONS, OUT_ASSEMBLIES, OUT_CON, OUT_DCQ, OUT_H, OUT_ERR = range(8)


@njit(cache=True)
def attempt_step(pt, PV, pq, ph, count, k, t_new, v_slip, q_now, with_q, q_fixed, dilation,
                 mass, h_min, newton_tol, max_newton, extra, known, v, nodes, weights, dd,
                 p, L, E, J, W, v_try, dv, err_atol, err_rtol, out):
    """The BDF-k step to t_new from the past in (pt, PV, pq, ph): Newton's start extrapolated
    into ``v`` (v[0] = v_slip) and solved there in place; returns the Newton status and fills
    ``out`` (q, merit, iterations, assemblies, constraint, dcon_dq, h and, when the stage
    converged, the scaled local error; ``Integrator.run`` has the rules around it)."""
    c0, q = stage_inputs(pt, PV, pq, count, k, t_new, known, v, nodes, weights, extra)
    if not with_q:
        q = q_fixed
    elif not 0.0 < q <= 1.0:
        q = q_now
    v[0] = v_slip
    tol_v = newton_tol * max(max_abs(v), 1.0)
    status, q, merit, iterations, assemblies, con, dcq, h = newton_stage(
        v, q, c0, known, p, L, E, J, W, v_try, dv, tol_v, newton_tol, max_newton, False)
    out[OUT_Q] = q
    out[OUT_MERIT] = merit
    out[OUT_ITERATIONS] = iterations
    out[OUT_ASSEMBLIES] = assemblies
    out[OUT_CON] = con
    out[OUT_DCQ] = dcq
    out[OUT_H] = h
    out[OUT_ERR] = 0.0
    if status == OK:
        h_new = mass / q if dilation else h_min
        out[OUT_ERR] = local_error(pt, PV, ph, count, k, t_new, v, h_new, c0, err_atol,
                                   err_rtol, nodes, dd)
    return status
