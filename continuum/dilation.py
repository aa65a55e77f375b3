"""Layer dilation by the integral mass balance (the paper's Algorithm 1).

The extra scalar unknown is q = phi_avg, the layer average of the solids fraction, which sets
sigma_yy = q cos(theta) (h - y) (Eq. 5). With dilation on, h = h_min phi_max / q, so the mass
h q = integral of phi over the layer stays h_min phi_max exactly, and in the reference
coordinate xi = y / h the overburden sigma_yy = h_min phi_max cos(theta) (1 - xi) does not move.
With dilation off, h = h_min for ever (nothing is remapped) and q only enters sigma_yy.

Moving coordinate: the velocity is carried at fixed xi (the paper's remap
``v(y) = v_next(y_next)`` with the same nodes on the stretched layer), i.e. d/dt at fixed xi.
For a uniformly dilating layer a material point keeps its xi, so this is the material
derivative of a grain that rises with the dilation; the Eulerian mesh-velocity term
-xi (h'/h) dv/dxi is *not* added. Steady states do not depend on this choice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LayerGeometry:
    """h(q), sigma_yy(q, xi) and their q-derivatives for one scene."""

    h_min: float
    phi_max: float
    cos_theta: float
    dilation: bool

    @property
    def mass(self) -> float:
        """Mass per unit width (per rho_p), the invariant of Algorithm 1: h_min phi_max."""
        return self.h_min * self.phi_max

    def h(self, q: float) -> float:
        return self.mass / q if self.dilation else self.h_min

    def dh_dq(self, q: float) -> float:
        return -self.mass / q**2 if self.dilation else 0.0

    def hydrostatic(self, q: float, xi: np.ndarray) -> np.ndarray:
        """sigma_yy = phi_avg cos(theta) (h - y) at reference positions xi (Eq. 5)."""
        return q * self.cos_theta * self.h(q) * (1.0 - xi)

    def dhydrostatic_dq(self, q: float, xi: np.ndarray) -> np.ndarray:
        if self.dilation:
            return np.zeros_like(xi)  # q h(q) = h_min phi_max is constant
        return self.cos_theta * self.h_min * (1.0 - xi)


def mass_integral(h: float, phi_elements: np.ndarray, dxi: np.ndarray) -> float:
    """integral_0^h phi dy with element-constant phi on the reference mesh."""
    return float(h * np.dot(phi_elements, dxi))
