# ruff: noqa: E741  (I is the inertial number throughout, as in the paper)
"""Constitutive closure per element: I, mu, P, phi, tau = mu(I) P sign(gdot) and derivatives.

Composes the plain laws of ``continuum.rheology`` / ``continuum.inertial`` (Eqs. 8-15) for the
effects a scene switches on; nothing else is evaluated (with N1 off ``n1=None`` reaches the
inertial-number functions and f(I) is never called; with dilatancy off phi is the constant).

Yield at gdot = 0 is regularised: sign(gdot) -> S(gdot) = gdot / sqrt(gdot^2 + delta^2), so the
stress changes sign with the shear rate and is smooth at rest (Newton needs that); below
|gdot| ~ delta the layer behaves as a very viscous fluid with viscosity mu_s P / delta.
Tests show results independent of delta (two values agree to the stated tolerance).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from . import inertial, rheology
from .laws import get_law
from .scene import Scene


def scene_laws(scene: Scene):
    """(mu, dmu, f, phi) callables of I for the switched-on effects (f, phi None when off)."""
    law = get_law(scene.rheology)
    params = scene.mu_params

    def mu(I):
        return law.function(I, **params)

    def dmu(I):
        return law.derivative(I, **params)

    f = None
    if scene.n1:
        n1 = scene.n1_params

        def f(I):
            return rheology.n1_ratio(I, **n1)

    phi = None
    if scene.dilatancy:
        dil = scene.laws["dilatancy"]

        def phi(I):
            return rheology.phi_dilatancy(I, **dil)

    return mu, dmu, f, phi


@dataclass
class ElementState:
    """Per-element constitutive state and its derivatives (arrays over elements)."""

    I: np.ndarray
    dI_dabs: np.ndarray  # dI / d|gdot| at fixed sigma_yy
    mu: np.ndarray
    dmu_dI: np.ndarray
    P: np.ndarray
    dP_dI: np.ndarray  # at fixed sigma_yy
    phi: np.ndarray
    dphi_dI: np.ndarray
    S: np.ndarray  # regularised sign(gdot)
    dS: np.ndarray  # dS / dgdot
    tau: np.ndarray

    @property
    def dtau_dgdot_physical(self) -> np.ndarray:
        """d tau / d gdot at fixed depth without the regulariser: (mu' P + mu P') dI/dgdot."""
        return (self.dmu_dI * self.P + self.mu * self.dP_dI) * self.dI_dabs


class Closure:
    """The constitutive laws of one scene, with a counter of what was evaluated."""

    def __init__(self, scene: Scene, delta: float | None = None) -> None:
        self.scene = scene
        self.delta = float(scene.numerics["regularisation"] if delta is None else delta)
        self.mu, self.dmu, _, _ = scene_laws(scene)
        self.n1 = scene.n1_params
        self.dilatancy = scene.laws.get("dilatancy") if scene.dilatancy else None
        self.calls: Counter[str] = Counter()

    def evaluate(self, gdot: np.ndarray, hydrostatic: np.ndarray) -> ElementState:
        """State at signed shear rate ``gdot`` and sigma_yy ``hydrostatic`` (Eqs. 5, 11-15)."""
        self.calls["evaluate"] += 1
        abs_g = np.abs(gdot)
        I, dI = inertial.inertial_number(abs_g, hydrostatic, self.n1)
        mu = self.mu(I)
        dmu = self.dmu(I)
        if self.n1 is None:
            P = np.asarray(hydrostatic, dtype=float) + 0.0 * I
            dP = np.zeros_like(I)
        else:
            self.calls["n1"] += 1
            f = rheology.n1_ratio(I, **self.n1)
            df = rheology.dn1_ratio_dI(I, **self.n1)
            P = 2.0 * hydrostatic / (2.0 - f)
            dP = 2.0 * hydrostatic * df / (2.0 - f) ** 2
        if self.dilatancy is None:
            phi = np.full_like(I, self.scene.phi_constant)
            dphi = np.zeros_like(I)
        else:
            self.calls["dilatancy"] += 1
            phi = rheology.phi_dilatancy(I, **self.dilatancy)
            dphi = rheology.dphi_dilatancy_dI(I, **self.dilatancy)
        root = np.sqrt(gdot * gdot + self.delta**2)
        S = gdot / root
        dS = self.delta**2 / root**3
        return ElementState(I, dI, mu, dmu, P, dP, phi, dphi, S, dS, mu * P * S)
