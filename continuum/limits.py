"""Where the model of Sec. III ends: the terminal events at which a run stops cleanly.

A flow that keeps accelerating (no steady state, or one the dilatancy law cannot reach) drives
the inertial number up until the equations stop describing a granular layer. Two such edges are
reached from rest, both in finite time, each as a singular point of the implicit stage (the
time step would collapse there, so the run ends at the first accepted step past the threshold
and reports what it computed up to then):

* Solids fraction. phi(I) = phi_max - a I^alpha (Eq. 10) vanishes at I_0 = (phi_max / a)^(1/alpha)
  (2.645 for the paper's e_n = 0.5); an element there has no mass (h phi M -> 0) and beyond it a
  negative one. Measured at 89.9 deg (MK + N1, e_n = 0.5, h_min = 25): the smallest element phi
  falls from 4e-4 to 0 within 0.03 time units at t = 15.04. Stop: min phi <= PHI_STOP phi_max.
* Mass constraint at constant height (layer dilation off, dilatancy on). sigma_yy = q cos(theta)
  h_min (1 - xi) then falls with q = <phi>, so I rises and phi(I) falls, and the constraint
  C(q) = q - <phi(I(gdot, q))> can fold: dC/dq at fixed v (1 at rest) reaches 0 and past it no q
  fits the velocity profile (measured: 60 deg, MK + N1, at t = 135.88, dC/dq from 0.42 to 0
  within 9 time units). Stop: dC/dq <= FOLD_STOP. With dilation on dC/dq >= 1 always.

Thresholds of 1e-3: the Newton systems have lost three digits there, and the time to the
singular point is a small fraction of the run (above).

How far the time of the edge is a property of the model (t_end at 25 / 50 / 100 elements): the
constant-height fold is grid-converged (60 deg, MK + N1: 135.8 / 135.9 / 135.9). Where the
solids fraction vanishes in a shear layer at the base it is not: JFP at 89.9 deg, 0.49 / 0.25
/ 0.13, halving with the element (a free-falling layer over a no-slip base is a velocity jump
in the continuum limit); MK without N1 at 60 deg (ill-posed, wellposedness.py) 24.9 / 17.5 /
14.1; MK + N1 at 89.9 deg, where the bulk creeps up to I_0 and the first element to reach it
changes with the grid, 1.5 / 15 / 81. The verdict (no steady state) is the same on every grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fem import Assembled, P1Layer
from .rheology import dilatancy_zero_inertial_number
from .scene import Scene

PHI_STOP = 1e-3  # fraction of phi_max
FOLD_STOP = 1e-3  # dC/dq of the mass constraint (1 at rest)


@dataclass(frozen=True)
class ModelLimit:
    """The edge a run reached: which one (``kind``), when, and a sentence saying where."""

    kind: str  # "solids fraction" | "mass constraint"
    t: float
    detail: str


def limit_thresholds(scene: Scene) -> tuple[float, float]:
    """(smallest element phi, mass-constraint slope dC/dq) at or below which a state of the
    scene is at an edge of the model; -inf for an edge the scene cannot reach."""
    if not scene.dilatancy:
        return -np.inf, -np.inf
    fold = FOLD_STOP if not scene.dilation else -np.inf
    return PHI_STOP * scene.laws["dilatancy"]["phi_max"], fold


def limit_possible(scene: Scene, min_phi: float, dcon_dq: float) -> bool:
    """Whether a state with smallest element phi ``min_phi`` and mass-constraint slope
    ``dcon_dq`` is at an edge of the model (the tests of ``reached_limit``, from two scalars:
    the integrator asks this on every step, from ``limit_thresholds`` once per run, and builds
    the message only when it holds)."""
    phi_stop, fold_stop = limit_thresholds(scene)
    return bool(min_phi <= phi_stop or dcon_dq <= fold_stop)


def reached_limit(scene: Scene, layer: P1Layer, a: Assembled, t: float) -> ModelLimit | None:
    """The model limit the accepted state ``a`` at time ``t`` has reached, or None."""
    if not scene.dilatancy:
        return None
    law = scene.laws["dilatancy"]
    phi = a.state.phi
    k = int(np.argmin(phi))
    if phi[k] <= PHI_STOP * law["phi_max"]:
        i_zero = dilatancy_zero_inertial_number(**law)
        return ModelLimit("solids fraction", t, (
            f"solids fraction phi = {phi[k]:.3g} <= {PHI_STOP:g} phi_max at y = "
            f"{layer.xi_mid[k] * a.h:.4g} (I = {a.state.I[k]:.5g}; the dilatancy law, Eq. 10, "
            f"reaches phi = 0 at I_0 = {i_zero:.5g}): the model ends there"))
    if not scene.dilation and a.dcon_dq <= FOLD_STOP:
        return ModelLimit("mass constraint", t, (
            f"the constant-height mass constraint q = <phi> folds (dC/dq = {a.dcon_dq:.3g} <= "
            f"{FOLD_STOP:g} at q = {float(np.dot(phi, layer.dxi)):.4g}): no solids fraction "
            "fits the velocity profile past it"))
    return None
