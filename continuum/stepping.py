"""Implicit adaptive time stepping of the P1 system: variable-step, variable-order BDF + Newton.

Each step solves one BDF stage of order k <= ``numerics.order`` (default 5; backward Euler for
the first step, the order rises by one every three accepted steps and drops after a rejection)
by damped Newton with the exact tridiagonal-plus-border Jacobian (``scipy.linalg.solve_banded``
with two right-hand sides and a Schur complement for q = phi_avg). The BDF weights come from
the derivative of the interpolant through the last k + 1 (unequally spaced) solutions. The mass
constraint q = average phi is one of the Newton equations, so h phi_avg = h_min phi_max holds to
round-off after every step. The local error (from the (k+1)-th divided difference, see
``bdf.local_error``) is kept within atol + rtol max|v| and rtol h; dt grows by up to 2x
(order <= 2) or 1.5x (order 3) per step for zero-stability, as the flow approaches steady.
The first step, which has no past to estimate its error from, is checked by the second
step's estimate, and the run restarts from rest with a smaller one when it was over the
tolerance. Steps land on report times (only a jump across the literal N1 switch passes
them, reporting from the interpolant). Newton failure halves dt; if dt collapses a
``SolverError`` names t, dt and the residual (no NaN ever leaves).
Model domain: with dilatancy every Newton iterate keeps phi > 0 in every element (the line
search backtracks otherwise), so no accepted state has a negative solids fraction, and Newton
converges on the full, undamped correction (a step the line search shortened is no proof of
convergence). A run that reaches the edge of the model (``limits.py``: phi -> 0 where the flow
keeps accelerating, or the fold of the constant-height mass constraint) stops there cleanly
with the last state recorded as a final snapshot and ``RunResult.limit`` saying which edge.
Steady state: the change still to come, estimated as |dv/dt| T with the relaxation time T
from the decay of |dv/dt| between consecutive steps (exact for an exponential approach), is
below steady_tol max|v| (and steady_tol h for h) on two consecutive accepted steps.
"""

from __future__ import annotations

import math
import sys
import time
from collections import deque
from dataclasses import dataclass, field, fields

import numpy as np
from scipy.linalg import solve_banded

from chuteflow.definitions import CONTINUUM_BULK_BAND

from .attempt import OUT_ERR, attempt_step
from .bdf import PastSolutions, accept_step, local_error, max_abs, push, stage_inputs
from .closure import Closure, ElementState
from .dilation import LayerGeometry
from .fem import Assembled, P1Layer, assemble
from .kernel import (
    E_GDOT,
    J_DCON,
    J_DIAG,
    J_DQ,
    J_LOW,
    J_RES,
    J_UP,
    N_STATE,
    OK,
    StageKernel,
    converged,
    supports,
)
from .limits import ModelLimit, limit_thresholds, reached_limit
from .scene import MIN_DT, Scene
from .slip import slip_velocity

BULK_REGION = CONTINUUM_BULK_BAND  # paper_values.yaml continuum.bulk_region
GROWTH = {1: 2.0, 2: 2.0, 3: 1.5}  # largest dt ratio by BDF order (1.2 above)
RATE_WINDOW = 4  # steps whose largest rate the steady-state test compares the present one with
LITERAL_SWITCH_ORDER = 3  # order cap across the literal N1 switch: at 5 the steps stall at
# the jump (30 deg: 20000 steps by t = 10, dt = 1e-7; at 3 it crosses in a few)
NEWTON_REPEAT = 0.9  # a Newton failure at >= 0.9 x the last failed dt is a repeated one ...
NEWTON_REGROWTH = 1.25  # ... after which dt stays below half of it, a cap relaxed by 1.25x
# per accepted step
ESCAPE = 0.1  # across the literal N1 switch: a Newton failure below this x the recent
# largest step tries that step once more (``_StartUp._reject_newton_failure``)
ESCAPE_WINDOW = 20  # accepted steps the recent largest step is taken over
MAX_RESTARTS = 20  # restarts from rest with a smaller first step (``Integrator.run``)

#: one attempted step: (v, q, element rows in the ``kernel.E`` layout, mass constraint,
#: its slope dC/dq, h, scaled local error estimate)
Trial = tuple[np.ndarray, float, np.ndarray, float, float, float, float]
#: the per-step history of a run (``RunResult.history``), in the order of a logged row
HISTORY = ("t", "dt", "h", "mass", "v_avg", "v_surface", "newton")


class SolverError(RuntimeError):
    """The solver could not continue (dt collapsed, too many steps)."""


class NewtonFailure(RuntimeError):
    """Newton did not converge in one stage (the step is retried with dt / 2)."""

    def __init__(self, message: str, residual: float) -> None:
        super().__init__(message)
        self.residual = residual


@dataclass
class Snapshot:
    """Solution at one report time."""

    t: float
    v: np.ndarray
    q: float
    h: float
    state: ElementState
    gdot: np.ndarray
    steps: int
    newton_iterations: int


@dataclass
class RunResult:
    """Everything a run produced: report snapshots, per-step history, counters."""

    scene: Scene
    layer: P1Layer
    snapshots: list[Snapshot]
    steady: bool
    t_steady: float | None
    t_end: float
    steps: int
    rejected: int
    newton_iterations: int
    wall_time: float
    history: dict[str, list[float]] = field(default_factory=dict)
    calls: dict[str, int] = field(default_factory=dict)
    ill_posed: dict = field(default_factory=dict)
    delta: float = 0.0
    limit: ModelLimit | None = None  # the model's edge where the run stopped (limits.py)


def layer_average(layer: P1Layer, v: np.ndarray) -> float:
    """(1/h) integral v dy = integral_0^1 v dxi (exact for P1)."""
    return float(np.dot(layer.dxi, 0.5 * (v[:-1] + v[1:])))


def bulk_average(layer: P1Layer, values: np.ndarray, region=BULK_REGION) -> float:
    """Average of an element quantity over the bulk 0.2 h <= y <= 0.8 h (paper's definition)."""
    inside = (layer.xi_mid >= region[0]) & (layer.xi_mid <= region[1])
    return float(np.average(values[inside], weights=layer.dxi[inside]))


class Integrator:
    """Solve one scene from rest (v = 0, h = h_min, phi = phi_max) to t_final or steady state."""

    def __init__(
        self, scene: Scene, elements: int | None = None, delta: float | None = None,
        rtol: float | None = None, atol: float | None = None, order: int | None = None,
    ) -> None:
        self.scene = scene
        num = scene.numerics
        self.layer = P1Layer(elements or num["elements"])
        self.closure = Closure(scene, delta)
        theta = math.radians(scene.angle)
        self.sin = math.sin(theta)
        self.cos = math.cos(theta)
        self.geometry = LayerGeometry(scene.h_min, scene.phi_max, self.cos, scene.dilation)
        self.with_q = scene.dilatancy
        self.rtol = float(rtol if rtol is not None else num["rtol"])
        self.atol = float(atol if atol is not None else num["atol"])
        self.newton_tol = num["newton_tol"]
        self.max_newton = num["max_newton"]
        self.max_order = int(num["order"] if order is None else order)
        if scene.n1 and not scene.n1_continuous:  # the literal f(I) switch: a jump in I(gdot)
            self.max_order = min(self.max_order, LITERAL_SWITCH_ORDER)
        # Newton starts from the extrapolation through k + 1 past points (degree k): through
        # k points, after an order drop it started from an order-1 guess off by the whole
        # increment, 7-15 iterations per step at 24 deg near yield (NUMERICS.md). Not across
        # the literal N1 switch, where the higher degree throws the guess across the jump of
        # I(gdot) (20000 steps by t = 10 at 30 deg).
        self.predictor_extra = 0 if scene.n1 and not scene.n1_continuous else 1
        self.newton_iterations = 0
        self._loop_assemblies = 0  # the run loop's, added to closure.calls when it ends
        # the compiled stage (kernel.py) for the laws it implements, else the numpy assembly
        self.kernel = (StageKernel(scene, self.layer, self.closure.delta, self.sin, self.cos,
                                   self.geometry.mass) if supports(scene) else None)
        self._zero = np.zeros(self.layer.elements + 1)

    # ------------------------------------------------------------------ one implicit stage
    def _assemble(self, v, q, c0, known) -> Assembled:
        """Stage residual with the discrete rate dv/dt = c0 v + known (BDF form)."""
        return assemble(
            self.layer, self.closure, self.geometry, self.sin, v, q,
            c0 * v + known, c0, self.with_q,
        )

    def _admissible(self, a: Assembled) -> bool:
        return not self.scene.dilatancy or bool(np.all(a.state.phi > 0.0))

    def _merit(self, a: Assembled) -> float:
        scale = self.sin * self.geometry.mass
        return float(np.max(np.abs(a.residual)) / scale + abs(a.constraint))

    def _count(self, assemblies: int) -> None:
        """Count the closure evaluations the kernel did (what ``Closure.evaluate`` counts)."""
        calls = self.closure.calls
        calls["evaluate"] += assemblies
        if self.scene.n1:
            calls["n1"] += assemblies
        if self.scene.dilatancy:
            calls["dilatancy"] += assemblies

    def _kernel_assembled(self, constraint: float, dcon_dq: float, h: float,
                          full: bool = True) -> Assembled:
        """An ``Assembled`` holding copies of the kernel's last assembly (state always;
        residual, bands and border only with ``full``)."""
        E = self.kernel.E.copy()
        state = ElementState(*E[:N_STATE])
        if not full:
            return Assembled(None, None, None, constraint, None, dcon_dq, state, h, E[E_GDOT])
        J = self.kernel.J
        n = J.shape[1]
        bands = np.zeros((3, n))
        bands[1] = J[J_DIAG]
        bands[0, 1:] = J[J_UP, :-1]
        bands[2, :-1] = J[J_LOW, :-1]
        with_q = self.with_q
        return Assembled(J[J_RES].copy(), bands, J[J_DQ].copy() if with_q else None,
                         constraint, J[J_DCON].copy() if with_q else None, dcon_dq, state, h,
                         E[E_GDOT])

    def _newton_tolerances(self, v: np.ndarray, q: float) -> tuple[float, float]:
        """Largest full Newton correction of a converged stage, in v and in q: newton_tol
        relative to max(|v|, 1), and newton_tol. Not looser with the error tolerance: at
        24 deg near yield, stages converged to 1e-3 of it (1e-7 relative at rtol 1e-4) left
        the next stages without a Newton root, 660 failures before t = 1 at 200 elements."""
        return self.newton_tol * max(max_abs(v), 1.0), self.newton_tol

    def _stage_kernel(self, c0, known, t_new, v_guess, q_guess, full: bool):
        """One stage by the compiled Newton: (v, q, the ``Assembled``), or with ``full`` false
        (v, q, (constraint, dcon_dq, h)) and the state left in ``kernel.E``."""
        v = v_guess.copy()
        v[0] = slip_velocity(self.scene.slip, t_new)
        q = q_guess if self.with_q else self.scene.phi_constant
        tol_v, tol_q = self._newton_tolerances(v, q)
        status, q, merit, iters, assemblies, con, dcq, h = self.kernel.newton(
            v, float(q), float(c0), known, tol_v, tol_q, self.max_newton, full)
        self.newton_iterations += iters
        self._count(assemblies)
        if status != OK:
            raise NewtonFailure(self._newton_message(status), merit)
        if not full:  # the state stays in kernel.E (``run`` copies it once accepted)
            return v, q, (con, dcq, h)
        return v, q, self._kernel_assembled(con, dcq, h)

    def _interpolated(self, past: PastSolutions, k: int, t_report: float):
        """(v, q) at t_report inside the last step, from the interpolant through the last
        k + 1 accepted solutions (the degree of the step's own formula)."""
        rows = range(past.count - 1, past.count - 2 - k, -1)
        weights = _extrapolation_weights([past.t[r] for r in rows], t_report)
        v = sum(w * past.V[r] for w, r in zip(weights, rows, strict=True))
        v[0] = slip_velocity(self.scene.slip, t_report)
        if not self.with_q:
            return v, self.scene.phi_constant
        return v, float(sum(w * past.q[r] for w, r in zip(weights, rows, strict=True)))

    def _newton_message(self, status: int) -> str:
        return {1: "non-finite Newton update", 2: "line search failed"}.get(
            status, f"Newton did not converge in {self.max_newton} iterations")

    def _assemble_now(self, v, q) -> Assembled:
        """The state at (v, q) with zero rate (for the initial record)."""
        if self.kernel is None:
            return self._assemble(v, q, 0.0, self._zero)
        con, dcq, h = self.kernel.assemble(v, float(q), 0.0, self._zero)
        self._count(1)
        return self._kernel_assembled(con, dcq, h)

    def solve_stage(self, c0, known, t_new, v_guess, q_guess):
        """Solve one implicit stage by damped Newton; returns (v, q, assembled)."""
        if self.kernel is not None:
            return self._stage_kernel(c0, known, t_new, v_guess, q_guess, full=True)
        v = v_guess.copy()
        v[0] = slip_velocity(self.scene.slip, t_new)
        q = q_guess if self.with_q else self.scene.phi_constant
        a = self._assemble(v, q, c0, known)
        merit = self._merit(a)
        tol_v, tol_q = self._newton_tolerances(v, q)
        last = math.inf
        for _ in range(self.max_newton):
            self.newton_iterations += 1
            if self.with_q:
                sol = solve_banded((1, 1), a.bands, np.column_stack([a.residual, a.dres_dq]),
                                  check_finite=False)
                dq = (a.constraint - a.dcon_dv @ sol[:, 0]) / (a.dcon_dq - a.dcon_dv @ sol[:, 1])
                dv = sol[:, 0] - sol[:, 1] * dq
            else:
                dv = solve_banded((1, 1), a.bands, a.residual, check_finite=False)
                dq = 0.0
            if not (np.all(np.isfinite(dv)) and math.isfinite(dq)):
                raise NewtonFailure("non-finite Newton update", merit)
            lam = 1.0
            a_try = None
            for _ls in range(8):
                v_try = v.copy()
                v_try[1:] -= lam * dv
                q_try = q - lam * dq
                if not self.with_q or 0.0 < q_try <= 1.0:
                    a_try = self._assemble(v_try, q_try, c0, known)
                    m_try = self._merit(a_try)
                    if (math.isfinite(m_try) and self._admissible(a_try)
                            and (m_try < merit or m_try < 1e-13 or lam < 0.02)):
                        break
                lam *= 0.5
            else:
                raise NewtonFailure("line search failed", merit)
            v, q, a, merit = v_try, q_try, a_try, m_try
            # converged when the full (undamped) Newton correction is small: a step shortened
            # by the line search says nothing about the distance to the root
            full = float(np.max(np.abs(dv), initial=0.0))
            size = max(full / tol_v, abs(dq) / tol_q)
            if converged(size, last):
                return v, q, a
            if merit < 1e-14:
                return v, q, a
            last = size if lam == 1.0 else math.inf
        raise NewtonFailure(f"Newton did not converge in {self.max_newton} iterations", merit)

    def project_q(self, v: np.ndarray, q0: float) -> float:
        """q solving q = average phi(I(v, q)) for given v (mass constraint), by scalar Newton."""
        if not self.with_q:
            return self.scene.phi_constant
        q = q0
        zero = np.zeros_like(v)
        for _ in range(50):
            if self.kernel is not None:
                constraint, dcon_dq, _h = self.kernel.assemble(v, float(q), 0.0, self._zero)
                self._count(1)
            else:
                a = assemble(self.layer, self.closure, self.geometry, self.sin, v, q, zero, 1.0,
                             True)
                constraint, dcon_dq = a.constraint, a.dcon_dq
            dq = constraint / dcon_dq
            q_new = q - dq
            if not 0.0 < q_new <= 1.0:  # stay admissible: bisect towards the bound
                q_new = 0.5 * (q + 1.0) if q_new > 1.0 else 0.5 * q
            q = q_new
            if abs(dq) <= 1e-15 * max(1.0, abs(q)):
                return q
        raise SolverError(f"mass constraint projection did not converge (q = {q})")

    # ------------------------------------------------------------------ the run
    def run(self, progress: bool | None = None) -> RunResult:
        """Integrate from rest by variable-step, variable-order BDF (backward Euler first).

        The first step has no past to estimate its error from; the second step's estimate
        (the same second divided difference) measures it afterwards, and when it was over the
        tolerance the run starts again from rest with the first step that estimate allows. An
        unchecked first step from rest at the default dt_initial put an error of 8e-6 into
        v_avg at t = 1 (36 deg, 800 elements) that no rtol removed.
        """
        progress = self.scene.outputs["progress"] if progress is None else progress
        start = time.perf_counter()
        dt_first = self.scene.numerics["dt_initial"]
        discarded_attempts = discarded_newton = 0  # of the starts thrown away
        restarts = 0
        while True:
            try:
                result = _StartUp(self, progress, dt_first, discarded_attempts).run()
            except _FirstStepTooLarge as over:
                discarded_attempts += over.attempts
                discarded_newton += self.newton_iterations
                if restarts == MAX_RESTARTS:
                    raise SolverError(
                        f"the first step stayed over the tolerance after {MAX_RESTARTS} "
                        f"restarts from rest (the last one with dt {dt_first:.3g})") from None
                if progress:
                    print(f"[continuum {self.scene.name}] first step {dt_first:.3g} over the "
                          f"tolerance: from rest again with {over.dt_next:.3g}",
                          file=sys.stderr, flush=True)
                if over.dt_next < MIN_DT:
                    raise SolverError(f"time step collapsed at t = 0: the first step's error "
                                      f"asks for dt = {over.dt_next:.3g}") from None
                restarts += 1
                dt_first = over.dt_next
                continue
            finally:
                self._count(self._loop_assemblies)
                self._loop_assemblies = 0
            # the kept run's snapshots and history count its own Newton iterations; the
            # result's totals also hold the work of the discarded starts
            result.calls = dict(self.closure.calls)
            result.rejected += discarded_attempts
            result.newton_iterations += discarded_newton
            self.newton_iterations = result.newton_iterations
            result.wall_time = time.perf_counter() - start
            return result


class _StartUp:
    """One integration from rest whose first step is ``dt_first`` (see ``Integrator.run``),
    after ``attempts_before`` step attempts of discarded starts (they count towards
    max_steps). It holds the run's state, set up by the ``_start_*`` methods; ``run`` steps
    it, one method per phase of a step: the next time (``_next_time``), one attempt
    (``_attempt_compiled`` or ``_attempt_numpy``), the first step's check, the rejections
    (``_reject_*``), the acceptance (``_accept``) with the steady-state test, the reports,
    the model limits and the next step, and the snapshots with their progress line."""

    # one attribute per piece of state (slots: an instance dict of this many keys is not
    # shared and slows every attribute access of the step loop)
    __slots__ = (
        # the run
        "integrator", "scene", "layer", "geometry", "progress", "started", "t_final",
        "max_steps", "step_budget",
        # the state and its past
        "t", "dt", "v", "q", "h_now", "past", "ring", "capacity", "at_rest", "accepted",
        "accepted_E", "steps", "rejected",
        # order and step-size control
        "max_order", "order_cap", "accepted_since", "cap_newton", "dt_newton", "dt_failed",
        "recent_dt", "escaping", "jump", "jumping",
        # the steady-state test and the error tolerances it tightens
        "steady", "t_steady", "steady_count", "steady_tol", "stop_at_steady", "recent_rates",
        "rate_count", "rtol", "atol", "err_rtol", "err_atol", "settle_rtol",
        # records
        "reports", "snapshots", "log", "ill", "limit", "phi_stop", "fold_stop",
        # work arrays, and what the compiled calls are passed unchanged on every step
        "known", "guess", "v_pair", "attempt_out", "step_out", "slip", "moving_base",
        "accept_buffers", "stage_settings", "stage_buffers",
    )

    def __init__(self, integrator: Integrator, progress: bool, dt_first: float,
                 attempts_before: int) -> None:
        self.started = time.perf_counter()
        self.integrator, self.progress = integrator, progress
        self.scene, self.layer = integrator.scene, integrator.layer
        self.geometry = integrator.geometry
        num = self.scene.numerics
        self.t_final, self.max_steps = num["t_final"], num["max_steps"]
        self.step_budget = self.max_steps - attempts_before  # attempts left for this start
        self.reports = list(num["report_times"])
        self.snapshots: list[Snapshot] = []
        self.log: list[tuple] = []  # one row of HISTORY per accepted step
        self.steps = self.rejected = 0
        self.limit: ModelLimit | None = None
        self.ill = {"first_t": None, "max_fraction": 0.0, "lowest_xi": None,
                    "min_dtau_dgdot": None, "min_mu": math.inf, "mu_negative_first_t": None}
        self.phi_stop, self.fold_stop = limit_thresholds(self.scene)
        integrator.newton_iterations = 0
        self._start_at_rest(dt_first)
        self._start_step_control()
        self._start_steady_test()
        self._start_buffers()

    # ------------------------------------------------------------------ start
    def _start_at_rest(self, dt_first: float) -> None:
        """v = 0 with the base at its slip velocity, q on the mass constraint (phi_max at
        rest), the first point of the past, and its state (reported at report times <= 0)."""
        integrator, scene = self.integrator, self.scene
        n = self.layer.elements + 1
        self.t, self.dt = 0.0, dt_first
        self.v = np.zeros(n)
        self.v[0] = slip_velocity(scene.slip, 0.0)
        self.q = (integrator.project_q(self.v, scene.phi_max) if integrator.with_q
                  else scene.phi_constant)
        self.past = PastSolutions(integrator.max_order + 1, n)  # (t, v, q, h) of accepted steps
        self.past.push(self.t, self.v, self.q, self.geometry.h(self.q))
        self.h_now = self.geometry.h(self.q)
        self.at_rest = _Ready(integrator._assemble_now(self.v, self.q))

    def _start_step_control(self) -> None:
        """Order and step-size control: the order cap (it drops after a rejection), the cap
        after repeated Newton failures, and the escape across the literal N1 switch."""
        scene = self.scene
        self.max_order = self.integrator.max_order
        self.order_cap, self.accepted_since = self.max_order, 0
        # When Newton fails again at a step size where it failed before, later steps stay below
        # half of it and grow back slowly: the error estimate alone grows dt straight back to
        # the size Newton cannot converge at (24 deg with rtol 1e-5: 9261 of 9397 steps were
        # such fail-halve-double cycles near yield; with the cap 25 of 188). Not for the
        # literal N1 switch, where no root exists inside its jump at small dt and only a large
        # step crosses it.
        self.cap_newton = not (scene.n1 and not scene.n1_continuous)
        self.dt_newton = self.dt_failed = math.inf
        self.recent_dt: deque[float] = deque(maxlen=ESCAPE_WINDOW)  # the last accepted steps
        self.escaping = self.jump = self.jumping = False

    def _start_steady_test(self) -> None:
        """The steady-state test's rates and counters, and the error tolerances it tightens."""
        num, integrator = self.scene.numerics, self.integrator
        self.steady, self.t_steady, self.steady_count = False, None, 0
        self.steady_tol, self.stop_at_steady = num["steady_tol"], num["stop_at_steady"]
        self.recent_rates, self.rate_count = np.zeros((RATE_WINDOW, 3)), 0  # the last rates
        # The last approach to steady state runs at the steady test's tolerance: once the
        # estimated remaining change is within rtol, steps allowed errors of rtol |v| wobble by
        # more than the test's steady_tol (it then never passed: 36 deg, 50 elements, rtol
        # 2e-4), so the test would measure the integrator's noise instead of the flow.
        self.rtol, self.atol = integrator.rtol, integrator.atol
        self.err_rtol, self.err_atol = self.rtol, self.atol
        self.settle_rtol = min(self.rtol, num["steady_tol"])

    def _start_buffers(self) -> None:
        """Work arrays allocated once, and what every step passes on unchanged to the
        compiled calls, looked up once (in the order of their arguments)."""
        integrator, scene, layer, past = self.integrator, self.scene, self.layer, self.past
        n = layer.elements + 1
        self.known, self.guess = np.empty(n), np.empty(n)
        self.v_pair = (np.empty(n), np.empty(n))  # the compiled attempt solves into the one not v
        self.attempt_out = np.zeros(OUT_ERR + 1)
        self.accepted_E = np.zeros((E_GDOT + 1, layer.elements))  # the last accepted state
        self.accepted: tuple[float, float, float] = (0.0, 0.0, 0.0)  # its constraint, dC/dq, h
        self.step_out = np.zeros(10)  # what accept_step computes
        self.slip, self.moving_base = scene.slip, scene.slip.kind != "none"
        self.ring, self.capacity = (past.t, past.V, past.q, past.h), past.t.shape[0]
        self.accept_buffers = (self.accepted_E, layer.dxi, layer.xi_mid, integrator.closure.delta,
                               self.step_out)
        kernel, geometry = integrator.kernel, self.geometry
        if kernel is None:
            return
        self.stage_settings = (integrator.with_q, scene.phi_constant, geometry.dilation,
                               geometry.mass, geometry.h_min, integrator.newton_tol,
                               integrator.max_newton, integrator.predictor_extra, self.known)
        self.stage_buffers = (past.nodes_buf, past.weights_buf, past.dd_buf, kernel.p, kernel.L,
                              kernel.E, kernel.J, kernel.W, kernel.v_try, kernel.dv)

    # ------------------------------------------------------------------ the run
    def run(self) -> RunResult:
        """Step from rest to t_final, or to steady state when the scene stops there."""
        while self.reports and self.reports[0] <= 0.0:
            self._record(self.at_rest, self.reports.pop(0))
        t_end, budget, stop = self.t_final * (1 - 1e-14), self.step_budget, self.stop_at_steady
        attempt = (self._attempt_compiled if self.integrator.kernel is not None
                   else self._attempt_numpy)
        while self.t < t_end and not (self.steady and stop):
            if self.steps + self.rejected >= budget:
                self._stop_at_step_budget()
            t_new, hit = self._next_time()
            # variable-step BDF of order k: one point more is kept than the formula needs,
            # so that every step but the first has an error estimate
            k = min(self.order_cap, max(1, self.past.count - 1))
            try:
                trial = attempt(k, t_new)
            except NewtonFailure as failure:
                self._reject_newton_failure(failure)
                continue
            err = trial[-1]
            if self.steps == 1 and k == 1:
                self._check_first_step(t_new, err)
            if err > 1.0:
                self._reject_error(k, err)
                continue
            if self._accept(k, t_new, hit, trial):
                break
        return self._result()

    def _stop_at_step_budget(self) -> None:
        """numerics.max_steps attempts (with the discarded starts') are made: SolverError."""
        scene, hint = self.scene, ""
        if scene.n1 and not scene.n1_continuous:
            hint = (" (effects.n1_continuous = false is the paper's literal f(I) switch:"
                    " I(gdot) jumps at I* and stalls implicit steps near it; the"
                    " default continuous switch does not)")
        raise SolverError(f"numerics.max_steps = {self.max_steps} reached at "
                          f"t = {self.t:g}, dt = {self.dt:.3g}{hint}")

    def _next_time(self) -> tuple[float, bool]:
        """The time of the next attempt and whether it lands on the target (the next report
        time, else t_final): a step that would nearly reach it goes there, one that would
        leave a sliver stops half way, and the first step leaves room for a second."""
        # a jump over the literal switch is not cut short by a report time (it then stalls
        # there); the reports it passes come from the interpolant through the steps
        jumping = self.jumping = self.jump
        self.jump = False
        reports, t = self.reports, self.t
        target = reports[0] if reports and not jumping else self.t_final
        remaining = target - t
        dt, hit = self.dt, False
        if self.steps == 0:  # a second step must follow: its estimate is the first one's check
            dt = min(dt, 0.5 * remaining)
        if dt >= remaining * (1 - 1e-12):
            dt, hit = remaining, True
        elif 2.0 * dt > remaining:
            dt = 0.5 * remaining  # two equal steps land on the report time
        self.dt = dt
        return (target if hit else t + dt), hit

    # ------------------------------------------------------------------ attempt
    def _attempt_compiled(self, k: int, t_new: float) -> Trial:
        """The BDF-k step to t_new by the compiled predictor, Newton and error estimate
        (attempt.py), solved into the buffer that is not ``v``; NewtonFailure when Newton
        fails."""
        integrator, out, v_pair = self.integrator, self.attempt_out, self.v_pair
        v_new = v_pair[1] if self.v is v_pair[0] else v_pair[0]
        v_slip = slip_velocity(self.slip, t_new) if self.moving_base else 0.0
        status = attempt_step(*self.ring, self.past.count, k, t_new, v_slip, self.q,
                              *self.stage_settings, v_new, *self.stage_buffers, self.err_atol,
                              self.err_rtol, out)
        q_new, merit, iterations, assemblies, con, dcq, h_new, err = out.tolist()
        integrator.newton_iterations += int(iterations)
        integrator._loop_assemblies += int(assemblies)
        if status != OK:
            raise NewtonFailure(integrator._newton_message(status), merit)
        return v_new, q_new, integrator.kernel.E, con, dcq, h_new, err

    def _attempt_numpy(self, k: int, t_new: float) -> Trial:
        """``_attempt_compiled`` by the numpy assembly (laws the kernel does not implement)."""
        integrator, past, known, guess = self.integrator, self.past, self.known, self.guess
        c0, q_guess = stage_inputs(past.t, past.V, past.q, past.count, k, t_new, known, guess,
                                   past.nodes_buf, past.weights_buf, integrator.predictor_extra)
        if integrator.with_q and not 0.0 < q_guess <= 1.0:
            q_guess = self.q
        v_new, q_new, a_new = integrator.solve_stage(c0, known, t_new, guess, q_guess)
        err = local_error(past.t, past.V, past.h, past.count, k, t_new, v_new,
                          self.geometry.h(q_new), c0, self.err_atol, self.err_rtol,
                          past.nodes_buf, past.dd_buf)
        return v_new, q_new, _state_rows(a_new), a_new.constraint, a_new.dcon_dq, a_new.h, err

    def _check_first_step(self, t_new: float, err: float) -> None:
        """The first step's error, from the second step's (order 1, the same second divided
        difference): over the tolerance, ``_FirstStepTooLarge`` restarts the run from rest."""
        dt_one = self.past.t[1] - self.past.t[0]
        err_first = err * (dt_one / (t_new - self.t)) ** 2
        if err_first > 1.0:  # shrunk as if the error were ~dt, not dt^2: from rest the
            # regularised friction switches on within ~delta h / (g sin theta) ~ 4e-5; a dt^2
            # rule took five restarts to get below it (42 deg, rtol 7e-7)
            raise _FirstStepTooLarge(dt_one * max(1e-3, 0.9 / err_first),
                                     self.steps + self.rejected + 1)

    # ------------------------------------------------------------------ reject
    def _reject_newton_failure(self, failure: NewtonFailure) -> None:
        """Newton failed: order 1 and half the step, capped where Newton failed before;
        across the literal N1 switch, one large step over it instead of ever smaller ones."""
        self.rejected += 1
        self.order_cap, self.accepted_since = 1, 0
        if self.cap_newton and self.dt >= NEWTON_REPEAT * self.dt_failed:  # failing again
            self.dt_newton = 0.5 * self.dt
        self.dt_failed = self.dt
        self.dt *= 0.5
        # Across the literal switch halving reaches steps that have no root inside the jump,
        # and the fail-halve-double cycle then crept on at dt ~ 1e-6 until max_steps (30 deg
        # from 3 of 5 dt_initial): one step as large as the largest of the last 20 jumps over
        # it instead (30-32 deg from all 5, 28 deg too).
        recent = self.recent_dt
        if (not self.cap_newton and not self.escaping and recent
                and self.dt < ESCAPE * max(recent)):
            self.dt, self.escaping, self.jump = max(recent), True, True
        if self.dt < MIN_DT * max(1.0, self.t):
            raise SolverError(
                f"time step collapsed at t = {self.t:.6g}: dt = {self.dt:.3g}, Newton merit "
                f"(scaled residual) = {failure.residual:.3g} ({failure})"
            ) from None

    def _reject_error(self, k: int, err: float) -> None:
        """The local error is over the tolerance: one order lower, a step the estimate allows."""
        self.rejected += 1
        self.order_cap, self.accepted_since = max(1, k - 1), 0
        self.dt *= max(0.2, 0.9 * err ** (-1.0 / (k + 1)))
        self.jump = self.jumping  # a jump too large for the tolerance: its retry is one too
        if self.dt < MIN_DT * max(1.0, self.t):
            raise SolverError(f"time step collapsed at t = {self.t:.6g}: dt = {self.dt:.3g}, "
                              f"error estimate {err:.3g}")

    # ------------------------------------------------------------------ accept
    def _accept(self, k: int, t_new: float, hit: bool, trial: Trial) -> bool:
        """Take the attempted step to t_new: the state, its past, the history row and the
        ill-posedness record, the steady-state test and the reports; True when it reached a
        model limit (the run stops there), else the next step is set."""
        v_new, q_new, E_new, con, dcq, h_new, err = trial
        t_old = self.t
        dt_used = t_new - t_old
        h_geometry = self.geometry.h(q_new)
        self.rate_count = accept_step(self.v, v_new, t_old, t_new, self.h_now, h_geometry,
                                      self.atol, self.recent_rates, self.rate_count, E_new,
                                      *self.accept_buffers)
        remaining_v, remaining_h, v_norm, phi_dxi, v_avg, min_phi, *scan = self.step_out.tolist()
        self.v, self.q, self.t, self.h_now = v_new, q_new, t_new, h_geometry
        self.accepted = (con, dcq, h_new)
        past = self.past
        push(*self.ring, past.count, t_new, v_new, q_new, h_geometry)
        if past.count < self.capacity:  # else the oldest row was dropped
            past.count += 1
        self.steps += 1
        self.log.append((t_new, dt_used, h_new, h_new * phi_dxi, v_avg, float(v_new[-1]),
                         self.integrator.newton_iterations))
        ill = self.ill
        if scan[0] < ill["min_mu"] or math.isfinite(scan[2]):  # ``bdf.ill_posed_scan``
            _track_ill_posed(scan, t_new, ill)
        self._test_steady(remaining_v, remaining_h, v_norm, h_geometry)
        if hit or self.jumping:
            self._report(k, hit)
        if (min_phi <= self.phi_stop or dcq <= self.fold_stop) and self._reached_limit():
            return True
        self._next_step(k, dt_used, err)
        return False

    def _test_steady(self, remaining_v: float, remaining_h: float, v_norm: float,
                     h: float) -> None:
        """Steady once the change still to come (|dv/dt| T, ``bdf.accept_step``) is within
        steady_tol on two consecutive steps; within rtol, the error tolerance tightens."""
        rtol, steady_tol = self.rtol, self.steady_tol
        if (self.err_rtol > self.settle_rtol and remaining_v <= rtol * v_norm
                and remaining_h <= rtol * h):
            self.err_rtol = self.settle_rtol
            self.err_atol = self.atol * self.settle_rtol / rtol
        if not (remaining_v <= steady_tol * v_norm and remaining_h <= steady_tol * h):
            self.steady_count = 0
            return
        self.steady_count += 1
        if self.steady_count >= 2 and not self.steady:
            self.steady, self.t_steady = True, self.t

    def _next_step(self, k: int, dt_used: float, err: float) -> None:
        """Order and size of the next step after an accepted one: the order rises by one every
        three accepted steps; dt from the error estimate, within the growth zero-stability
        allows and below the cap after repeated Newton failures (relaxed by 1.25x a step).
        The step joins the recent ones the escape across the literal switch takes its size
        from."""
        self.escaping = False
        self.recent_dt.append(dt_used)
        since = self.accepted_since + 1
        if since >= 3 and self.order_cap < self.max_order:
            self.order_cap, since = self.order_cap + 1, 0
        self.accepted_since = since
        factor = 0.9 * max(err, 1e-9) ** (-1.0 / (k + 1))
        # zero-stability of variable-step BDF: ratios below 1 + sqrt(2) for order 2,
        # kept below 1.5 for order 3 and 1.2 above, for the order used and the next
        dt = dt_used * min(GROWTH.get(k, 1.2), max(0.2, factor))
        dt_newton = self.dt_newton
        self.dt = dt_newton if dt > dt_newton else dt
        self.dt_newton = dt_newton * NEWTON_REGROWTH

    # ------------------------------------------------------------------ report
    def _accepted_state(self) -> _StateOf:
        """The last accepted state, built into an ``Assembled`` only when a record needs it."""
        return _StateOf(self.accepted_E, *self.accepted)

    def _report(self, k: int, hit: bool) -> None:
        """Snapshots at the report times the step reached (from the interpolant through the
        last k + 1 accepted solutions for the ones a jump over the literal switch passed)."""
        integrator, reports = self.integrator, self.reports
        while self.jumping and reports and reports[0] < self.t:
            v_at, q_at = integrator._interpolated(self.past, k, reports[0])
            self._record(_Ready(integrator._assemble_now(v_at, q_at)), reports.pop(0),
                         (v_at, q_at))
        if hit and reports:
            self._record(self._accepted_state(), reports.pop(0))

    def _reached_limit(self) -> bool:
        """Whether the accepted state, whose smallest phi or dC/dq is at a threshold
        (``limits.limit_possible``), is at an edge of the model (limits.py), then recorded as
        the last state the model describes."""
        now = self._accepted_state()
        self.limit = reached_limit(self.scene, self.layer, now.assembled(), self.t)
        if self.limit is None:
            return False
        if not self.snapshots or self.snapshots[-1].t != self.t:
            self._record(now, self.t)
        return True

    def _record(self, now: _Ready | _StateOf, time_now: float, at: tuple | None = None) -> None:
        """Snapshot of the state ``now`` (of v and q, or of the interpolated ``at``)."""
        v_at, q_at = (self.v, self.q) if at is None else at
        state_a = now.assembled()
        newton = self.integrator.newton_iterations
        self.snapshots.append(Snapshot(time_now, v_at.copy(), q_at, self.geometry.h(q_at),
                                       state_a.state, state_a.gdot.copy(), self.steps, newton))
        if self.progress:
            print(f"[continuum {self.scene.name}] t = {time_now:.6g}  h = "
                  f"{self.geometry.h(q_at):.5g}  v_avg = {layer_average(self.layer, v_at):.6g}"
                  f"  steps = {self.steps}  newton = {newton}", file=sys.stderr, flush=True)

    def _result(self) -> RunResult:
        """The run's result; a run stopped at steady state reports that state at every report
        time left (it no longer changes)."""
        if self.steady and self.stop_at_steady and self.limit is None:
            now = self._accepted_state()
            for t_report in self.reports:
                self._record(now, t_report)
        columns = zip(*self.log, strict=True) if self.log else [()] * len(HISTORY)
        history = {key: list(column) for key, column in zip(HISTORY, columns, strict=True)}
        integrator = self.integrator
        return RunResult(
            scene=self.scene, layer=self.layer, snapshots=self.snapshots, steady=self.steady,
            t_steady=self.t_steady, t_end=self.t, steps=self.steps, rejected=self.rejected,
            newton_iterations=integrator.newton_iterations,
            wall_time=time.perf_counter() - self.started, history=history,
            calls=dict(integrator.closure.calls), ill_posed=self.ill,
            delta=integrator.closure.delta, limit=self.limit,
        )


class _FirstStepTooLarge(Exception):
    """The second step's error estimate shows the first step was over the tolerance."""

    def __init__(self, dt_next: float, attempts: int) -> None:
        super().__init__(f"first step too large; restart with dt {dt_next:.3g}")
        self.dt_next, self.attempts = dt_next, attempts


class _Ready:
    """An ``Assembled`` already built (the initial state)."""

    def __init__(self, a: Assembled) -> None:
        self.a = a

    def assembled(self) -> Assembled:
        return self.a


class _StateOf:
    """The accepted state held as element rows (``kernel.E`` layout), built into an
    ``Assembled`` (state and gdot copied, no residual or Jacobian) only when asked."""

    def __init__(self, E: np.ndarray, constraint: float, dcon_dq: float, h: float) -> None:
        self.E, self.constraint, self.dcon_dq, self.h = E, constraint, dcon_dq, h

    def assembled(self) -> Assembled:
        E = self.E.copy()
        return Assembled(None, None, None, self.constraint, None, self.dcon_dq,
                         ElementState(*E[:N_STATE]), self.h, E[E_GDOT])


def _state_rows(a: Assembled) -> np.ndarray:
    """The state of a numpy assembly in the kernel's element rows (``kernel.E`` layout)."""
    return np.vstack([*(getattr(a.state, f.name) for f in fields(a.state)), a.gdot])


def _track_ill_posed(scan: list[float], t: float, ill: dict) -> None:
    """Where the 1D diffusion coefficient d tau / d gdot (unregularised) is <= 0, from
    ``bdf.ill_posed_scan``'s (min mu, fraction, lowest xi, smallest d tau / d gdot)."""
    min_mu, frac, low, m = scan
    ill["min_mu"] = min(ill["min_mu"], min_mu)
    if min_mu < 0 and ill["mu_negative_first_t"] is None:
        ill["mu_negative_first_t"] = t
    if math.isfinite(low):
        if ill["first_t"] is None:
            ill["first_t"] = t
        ill["max_fraction"] = max(ill["max_fraction"], frac)
        ill["lowest_xi"] = low if ill["lowest_xi"] is None else min(ill["lowest_xi"], low)
        ill["min_dtau_dgdot"] = m if ill["min_dtau_dgdot"] is None else min(
            ill["min_dtau_dgdot"], m)


def _remaining_change(recent, current, index: int) -> float:
    """|rate| T, T = (t_now - t_before) / ln(rate_before / rate_now): what an exponential
    approach has left, with the largest rate of the ``recent`` steps as the rate before (the
    rates of high-order steps near steady wobble at the error level about their decay, so the
    last one alone can be larger than the present one although the flow is settling)."""
    r_now = current[index]
    if r_now == 0.0:
        return 0.0
    if not recent:
        return math.inf
    before = max(recent, key=lambda r: r[index])
    r_before = before[index]
    if not r_before > r_now:
        return math.inf
    relax = (current[2] - before[2]) / math.log(r_before / r_now)
    return r_now * relax


def _derivative_weights(nodes: list[float]) -> list[float]:
    """Weights a_j with p'(nodes[0]) = sum_j a_j y_j for the interpolant through the nodes."""
    t0 = nodes[0]
    out = [sum(1.0 / (t0 - tm) for tm in nodes[1:])]
    for j in range(1, len(nodes)):
        num = 1.0
        for m in range(1, len(nodes)):
            if m != j:
                num *= t0 - nodes[m]
        den = 1.0
        for m in range(len(nodes)):
            if m != j:
                den *= nodes[j] - nodes[m]
        out.append(num / den)
    return out


def _extrapolation_weights(nodes: list[float], t: float) -> list[float]:
    """Lagrange weights of the interpolant through ``nodes`` evaluated at ``t``."""
    out = []
    for j, tj in enumerate(nodes):
        w = 1.0
        for m, tm in enumerate(nodes):
            if m != j:
                w *= (t - tm) / (tj - tm)
        out.append(w)
    return out
