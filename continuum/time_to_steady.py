"""Time to (practical) steady state of a case, from its continuum twin, and the DEM run plan
that follows from it (``dem.t_final: auto``).

"Steady" is the practical criterion the DEM's steady test can see: the time ``t_2%`` after
which the layer-mean velocity v_avg(t) stays within ``tol`` (2 %) of the model's exact steady
v_avg (Sec. III; the kinetic energy, ~v_avg^2, then stays within ~4 %, inside the DEM
analysis' 5 % block test). A scene with no steady state (tan(theta) beyond the law's
maximum friction), a run that stops at a model limit, or one still outside the band at its
end predicts none: the plan then takes the cap.

The plan: ``t_final = clamp(factor * t_2%, t_min, cap)`` rounded up to the DEM's time grid,
and one report time per fraction of t_final, each on the snapshot grid and ending a dump
window of ``n_snap`` snapshots that starts after the previous window (the chute runner's
``check_report_times``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .references import exact_steady
from .scene import Scene


class PlanError(ValueError):
    """Plan settings (factor, bounds, fractions, grids) that give no valid DEM run."""


@dataclass(frozen=True)
class SteadyPrediction:
    """``t_steady``: first time after which v_avg stays within ``tol`` of ``v_steady``
    (None: no steady state predicted, ``reason`` says why)."""

    t_steady: float | None
    v_steady: float | None
    tol: float
    reason: str
    t_end: float


def time_within(t: np.ndarray, v: np.ndarray, v_ref: float, tol: float) -> float | None:
    """First time after which ``abs(v - v_ref) <= tol * abs(v_ref)`` holds for good: the
    crossing of the band edge after the last sample outside it, by linear interpolation;
    0 if no sample is outside, None if the last one is."""
    band = tol * abs(v_ref)
    outside = np.flatnonzero(np.abs(v - v_ref) > band)
    if outside.size == 0:
        return 0.0
    i = int(outside[-1])
    if i == len(t) - 1:
        return None
    d0, d1 = abs(v[i] - v_ref) - band, abs(v[i + 1] - v_ref) - band  # d0 > 0 >= d1
    return float(t[i] + (t[i + 1] - t[i]) * d0 / (d0 - d1))


def predict_time_to_steady(scene: Scene, tol: float = 0.02) -> SteadyPrediction:
    """Integrate the scene from rest (every accepted step) and find ``t_2%`` against its
    exact steady v_avg."""
    from .stepping import Integrator  # lazy: the solver; the workflow imports plan_run as it parses

    if not 0.0 < tol < 1.0:
        raise PlanError(f"tol = {tol}: must be in (0, 1)")
    state, reason = exact_steady(scene)
    if state is None:
        return SteadyPrediction(None, None, tol, f"no steady state: {reason}", 0.0)
    result = Integrator(scene).run(progress=False)
    t = np.array([0.0, *result.history["t"]])
    v = np.array([0.0, *result.history["v_avg"]])  # from rest
    if result.limit is not None:
        return SteadyPrediction(None, state.v_avg, tol, "model limit at t = "
                                f"{result.limit.t:.6g}: {result.limit.detail}", result.t_end)
    if abs(state.v_avg) == 0.0:
        return SteadyPrediction(0.0, 0.0, tol, "no flow: the layer stays at rest", result.t_end)
    t_steady = time_within(t, v, state.v_avg, tol)
    if t_steady is None:
        return SteadyPrediction(None, state.v_avg, tol, f"v_avg not within {tol:.0%} of "
                                f"steady by the run's end t = {result.t_end:.6g}", result.t_end)
    return SteadyPrediction(t_steady, state.v_avg, tol, f"v_avg within {tol:.0%} of the "
                            "exact steady value from then on", result.t_end)


@dataclass(frozen=True)
class RunPlan:
    """The DEM run: its end, its report times and why that end."""

    t_final: float
    report_times: tuple[float, ...]
    reason: str


def _grid_ceil(x: float, unit: float) -> float:
    return round(math.ceil(x / unit - 1e-9) * unit, 10)


def _plan_ceil(x: float, unit: float) -> float:
    """``x`` rounded up to two significant figures (and to the grid ``unit``): a prediction
    that moves by a fraction of a per cent (another solver tolerance or order) keeps its plan,
    so the DEM case does not rerun for it."""
    if x <= unit:
        return _grid_ceil(x, unit)
    step = _grid_ceil(10.0 ** (math.floor(math.log10(x)) - 1), unit)
    return _grid_ceil(math.ceil(x / step - 1e-9) * step, unit)


def _is_multiple(value: float, unit: float) -> bool:
    ratio = value / unit
    return abs(ratio - round(ratio)) <= 1e-9 * max(1.0, abs(ratio))


def report_times_for(t_final: float, fractions: Sequence[float], n_snap: int,
                     snap_dt: float) -> tuple[float, ...]:
    """One report time per fraction of ``t_final`` on the snapshot grid, each ending a
    window of ``n_snap`` snapshots inside [0, t_final] after the previous window."""
    window = (n_snap - 1) * snap_dt
    times, previous = [], -math.inf
    for f in fractions:
        if not 0.0 < f <= 1.0:
            raise PlanError(f"report fraction {f}: must be in (0, 1]")
        t = min(round(round(f * t_final / snap_dt) * snap_dt, 10), t_final)
        if t < window * (1 - 1e-12) or t - window < previous - 1e-9 * max(1.0, t):
            before = "t = 0" if previous < 0 else f"the previous one ends ({previous:g})"
            raise PlanError(f"report fraction {f} of t_final = {t_final:g} gives T = {t:g}: "
                            f"its {window:g}-long dump window starts before {before}")
        times.append(t)
        previous = t
    return tuple(times)


def plan_run(t_steady: float | None, factor: float, t_min: float, cap: float,
             fractions: Sequence[float], n_snap: int, snap_dt: float,
             series_dt: float) -> RunPlan:
    """``t_final = clamp(factor * t_steady, t_min, cap)``, rounded up to two significant
    figures on the grid (the cap when no steady state is predicted), and its report times
    (:func:`report_times_for`)."""
    unit = max(snap_dt, series_dt)
    if not (_is_multiple(unit, snap_dt) and _is_multiple(unit, series_dt)):
        raise PlanError(f"snap_dt = {snap_dt:g} and series_dt = {series_dt:g}: one must be a "
                        "multiple of the other")
    if not factor > 0:
        raise PlanError(f"factor = {factor}: must be > 0")
    for name, value in (("t_min", t_min), ("cap", cap)):
        if not (value > 0 and _is_multiple(value, unit)):
            raise PlanError(f"{name} = {value:g}: must be a positive multiple of {unit:g}")
    if t_min > cap:
        raise PlanError(f"t_min = {t_min:g} exceeds cap = {cap:g}")
    if t_steady is None:
        t_final, reason = cap, "no steady state predicted: the cap"
    else:
        wanted = factor * t_steady
        t_final = min(max(_plan_ceil(wanted, unit), t_min), cap)
        reason = (f"{factor:g} x predicted {t_steady:.4g} = {wanted:.4g}"
                  + (", raised to t_min" if wanted < t_min else "")
                  + (", capped" if wanted > cap else ""))
    return RunPlan(t_final, report_times_for(t_final, fractions, n_snap, snap_dt), reason)
