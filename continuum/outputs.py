"""Run outputs: timeseries.csv, profiles.csv (atomic, never NaN) and summary.json.

summary.json says how the run ended: ``verdict`` (steady state reached | no steady state |
not steady by t_final | model limit before the steady state), ``stop`` (steady state | t_final |
model limit) and ``model_limit`` (kind, t, detail; limits.py) with ``exact_steady_reason`` from
steady.py. A run stopped at a model limit has its last state as the last row (t = t_end).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.atomic_io import write_csv_atomic, write_text_atomic

from .references import exact_steady, ill_posed_at, nan_to_none, steady_dict, steady_errors
from .run_files import PROFILE_COLUMNS, TIMESERIES_COLUMNS
from .stepping import RunResult, bulk_average, layer_average

ILL_POSED_ACTION = (
    "the solver keeps the exact Jacobian and integrates on; where d tau/d gdot <= 0 the "
    "linearised problem is backward-parabolic, the time-step control limits the growth of "
    "grid-scale modes but results there depend on the grid (no physical meaning)"
)


def timeseries_frame(result: RunResult) -> pd.DataFrame:
    """One row per report time (dimensionless: lengths d, times sqrt(d/g), speeds sqrt(g d))."""
    layer = result.layer
    rows = []
    for snap in result.snapshots:
        rows.append({
            "t": snap.t, "h": snap.h, "v_avg": layer_average(layer, snap.v),
            "v_surface": float(snap.v[-1]), "v_slip": float(snap.v[0]),
            "I_bulk": bulk_average(layer, snap.state.I),
            "phi_bulk": bulk_average(layer, snap.state.phi),
            "steps": snap.steps, "newton_iterations": snap.newton_iterations,
        })
    return pd.DataFrame(rows, columns=list(TIMESERIES_COLUMNS))


def profiles_frame(result: RunResult) -> pd.DataFrame:
    """Element-midpoint profiles at the report times; eta = tau / gdot (regularised at rest)."""
    layer = result.layer
    frames = []
    for snap in result.snapshots:
        st = snap.state
        eta = st.mu * st.P / np.sqrt(snap.gdot**2 + result.delta**2)
        frames.append(pd.DataFrame({
            "t": snap.t, "y": layer.xi_mid * snap.h, "v": 0.5 * (snap.v[:-1] + snap.v[1:]),
            "gdot": snap.gdot, "I": st.I, "phi": st.phi, "tau": st.tau, "P": st.P, "eta": eta,
        }))
    if not frames:
        return pd.DataFrame(columns=list(PROFILE_COLUMNS))
    return pd.concat(frames, ignore_index=True)[list(PROFILE_COLUMNS)]


def summary_dict(result: RunResult) -> dict:
    """Steady reached or not, the exact steady state and errors, cost, well-posedness."""
    scene = result.scene
    layer = result.layer
    exact, reason = exact_steady(scene)
    last = result.snapshots[-1] if result.snapshots else None
    errors = None
    if exact is not None and last is not None:
        errors = steady_errors(exact, layer, last.v, last.h, bulk_average(layer, last.state.I),
                               bulk_average(layer, last.state.phi), layer_average(layer, last.v))
    mass = np.asarray(result.history.get("mass", []), dtype=float)
    ref_mass = scene.h_min * scene.phi_max
    ill = dict(result.ill_posed)
    ill["flagged"] = ill.get("first_t") is not None
    ill["criterion"] = "d tau / d gdot <= 0 at fixed depth in a flowing element (|gdot| > delta)"
    ill["solver_action"] = ILL_POSED_ACTION if ill["flagged"] else "none needed (well-posed)"
    if last is not None:
        hyd = last.q * layer_geometry_cos(scene) * last.h * (1 - layer.xi_mid)
        ill["final_profile"] = ill_posed_at(scene, last.state, hyd, layer.xi_mid * last.h)
    return {
        "scene": scene.name, "angle": scene.angle, "e_n": scene.e_n,
        "parameters": scene.parameters,
        "effects": {"rheology": scene.rheology, "n1": scene.n1,
                    "n1_continuous": scene.n1_continuous, "dilatancy": scene.dilatancy,
                    "dilation": scene.dilation, "slip": scene.slip.kind},
        "elements": layer.elements, "rtol": scene.numerics["rtol"],
        "atol": scene.numerics["atol"], "regularisation_delta": result.delta,
        "steady_reached": result.steady, "t_steady": result.t_steady, "t_end": result.t_end,
        "reports_after_steady": [snap.t for snap in result.snapshots if snap.t > result.t_end],
        "reports_after_steady_note": "the steady state, reported unchanged (integration stops"
                                     " at steady state when numerics.stop_at_steady is true)",
        "verdict": verdict(result, exact is not None),
        "stop": stop_reason(result),
        "model_limit": (None if result.limit is None else
                        {"kind": result.limit.kind, "t": result.limit.t,
                         "detail": result.limit.detail}),
        "exact_steady_state": steady_dict(exact), "exact_steady_reason": reason,
        "errors_vs_exact_steady": errors,
        "max_relative_mass_error": (float(np.max(np.abs(mass - ref_mass))) / ref_mass
                                    if mass.size and scene.dilation else None),
        "wall_time_s": result.wall_time, "steps": result.steps, "rejected_steps": result.rejected,
        "newton_iterations": result.newton_iterations, "evaluations": result.calls,
        "well_posedness": {k: nan_to_none(v) if isinstance(v, float) else v
                           for k, v in ill.items()},
    }


def verdict(result: RunResult, exact_exists: bool) -> str:
    """steady state reached | no steady state | model limit before the steady state |
    not steady by t_final (the exact steady state exists but was not reached)."""
    if result.steady and result.limit is None:
        return "steady state reached"
    if not exact_exists:
        return "no steady state"
    if result.limit is not None:
        return "model limit before the steady state"
    return "not steady by t_final"


def stop_reason(result: RunResult) -> str:
    """Why the integration ended: steady state | model limit (limits.py) | t_final."""
    if result.limit is not None:
        return "model limit"
    if result.steady and result.scene.numerics["stop_at_steady"]:
        return "steady state"
    return "t_final"


def layer_geometry_cos(scene) -> float:
    return float(np.cos(np.radians(scene.angle)))


def write_outputs(result: RunResult, out_dir: str | Path) -> dict:
    """Write timeseries.csv, profiles.csv (if asked) and summary.json into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(timeseries_frame(result), out / "timeseries.csv")
    if result.scene.outputs["profiles"]:
        write_csv_atomic(profiles_frame(result), out / "profiles.csv")
    summary = summary_dict(result)
    write_text_atomic(out / "summary.json", summary_json(summary))
    return summary


def _plain(value):
    """``value`` with numpy scalars as Python numbers and every NaN or infinity as None, in
    nested dicts and lists too."""
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def summary_json(summary: dict) -> str:
    """summary.json's text: strict JSON, an undefined number null (never NaN, which JSON
    does not have and strict readers refuse)."""
    return json.dumps(_plain(summary), indent=2, allow_nan=False) + "\n"
