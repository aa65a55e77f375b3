"""A scene's exact references: steady state (steady.py) and well-posedness (wellposedness.py)."""

from __future__ import annotations

import math

import numpy as np

from .closure import scene_laws
from .scene import Scene
from .slip import steady_slip_velocity
from .steady import NoSteadyState, SteadyState, steady_state
from .wellposedness import ill_posed_region


def exact_steady(scene: Scene) -> tuple[SteadyState | None, str]:
    """The exact steady state of the scene's model, or (None, the reason there is none)."""
    mu, _, f, phi = scene_laws(scene)
    try:
        state = steady_state(
            scene.angle, mu, f=f, phi=phi, h_min=scene.h_min, phi_max=scene.phi_max,
            v_slip=steady_slip_velocity(scene.slip), dilation=scene.dilation,
        )
    except NoSteadyState as err:
        return None, str(err)
    return state, "exists"


def steady_dict(state: SteadyState | None) -> dict | None:
    if state is None:
        return None
    return {
        "I": state.I, "phi": state.phi, "h": state.h, "v_avg": state.v_avg,
        "v_surface": state.v_surface, "v_slip": state.v_slip, "mu": state.mu, "f": state.f,
        "other_roots": list(state.other_roots),
    }


def steady_errors(state: SteadyState, layer, v: np.ndarray, h: float, I_bulk: float,
                  phi_bulk: float, v_avg: float) -> dict:
    """Relative errors of a numerical state against the exact steady state."""
    y = layer.nodes * h
    y_exact = np.clip(layer.nodes * state.h, 0.0, state.h)
    v_exact = state.velocity(y_exact)
    del y
    scale = max(abs(state.v_surface), 1e-300)
    return {
        "I_bulk": abs(I_bulk - state.I) / state.I,
        "phi_bulk": abs(phi_bulk - state.phi) / state.phi,
        "h": abs(h - state.h) / state.h,
        "v_avg": abs(v_avg - state.v_avg) / max(abs(state.v_avg), 1e-300),
        "v_profile_max": float(np.max(np.abs(v - v_exact))) / scale,
    }


def nan_to_none(value: float | None) -> float | None:
    if value is None or not math.isfinite(value):
        return None
    return value


def ill_posed_at(scene: Scene, state, hydrostatic: np.ndarray, y: np.ndarray) -> dict:
    """``wellposedness.ill_posed_region`` on one solver profile (element values)."""
    mu, dmu, _, _ = scene_laws(scene)
    region = ill_posed_region(state.I, state.dI_dabs, hydrostatic, mu, dmu, scene.n1_params, y)
    return {"flagged": region.any, "fraction": region.fraction,
            "intervals_y": [list(iv) for iv in region.intervals]}
