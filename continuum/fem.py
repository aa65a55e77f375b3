"""P1 finite elements for the weak form of Eq. 17 in the reference coordinate xi = y / h.

For test functions w with w(0) = 0 (v(0) = v_slip essential, tau(h) = 0 natural):

    h integral phi dv/dt w dxi + integral tau(gdot) dw/dxi dxi = h sin(theta) integral phi w dxi

scikit-fem (``MeshLine``, ``ElementLineP1``, ``BilinearForm``/``LinearForm``) builds the mesh and
the element matrices once: the unit mass matrix, the load vector and the integrals of dw/dxi.
P1 makes gdot = (dv/dxi) / h constant per element, so the constitutive laws are evaluated once
per element at its midpoint (one-point rule for the flux, exact for the element-constant phi
in mass and load), vectorised in numpy; the nonlinear residual and its exact Jacobian
(tridiagonal in v, plus one border row/column for q = phi_avg) are gathered from the element
arrays without re-running scikit-fem's assembler in the Newton loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import Basis, BilinearForm, ElementLineP1, LinearForm, MeshLine

from .closure import Closure, ElementState
from .dilation import LayerGeometry


@BilinearForm
def _unit_mass(u, w, _):
    return u * w


@LinearForm
def _unit_load(w, _):
    return w


@LinearForm
def _slope(w, _):
    return w.grad[0]


class P1Layer:
    """Uniform P1 mesh of [0, 1] in xi with the element arrays of the weak form."""

    def __init__(self, elements: int) -> None:
        self.elements = int(elements)
        self.mesh = MeshLine(np.linspace(0.0, 1.0, self.elements + 1))
        self.basis = Basis(self.mesh, ElementLineP1())
        self.nodes = self.mesh.p[0].copy()
        t = self.basis.element_dofs  # (2, nel)
        if not (np.all(t[0] == np.arange(self.elements)) and np.all(t[1] == t[0] + 1)):
            raise RuntimeError("expected consecutive node numbering of MeshLine")
        self.mass_local = _unit_mass.elemental(self.basis).tolocal()  # (nel, 2, 2)
        self.load_local = _unit_load.elemental(self.basis).tolocal()  # (nel, 2)
        self.slope_local = _slope.elemental(self.basis).tolocal()  # (nel, 2): +-1
        self.dxi = np.diff(self.nodes)
        self.xi_mid = 0.5 * (self.nodes[:-1] + self.nodes[1:])
        self.unit_mass = _unit_mass.assemble(self.basis)  # for norms / checks
        # element entries as flat arrays (the Newton loop gathers from these)
        self.m00, self.m01 = self.mass_local[:, 0, 0], self.mass_local[:, 0, 1]
        self.m10, self.m11 = self.mass_local[:, 1, 0], self.mass_local[:, 1, 1]
        self.ds_dv = np.stack([-1.0 / self.dxi, 1.0 / self.dxi], axis=1)  # (nel, 2)

    def slopes(self, v: np.ndarray) -> np.ndarray:
        """dv/dxi per element."""
        return np.diff(v) / self.dxi


@dataclass
class Assembled:
    """Residual and Jacobian of one implicit stage on the free nodes 1..N (and q)."""

    residual: np.ndarray  # (N,)
    bands: np.ndarray  # (3, N) banded d residual / d v for scipy.linalg.solve_banded
    dres_dq: np.ndarray | None  # (N,)
    constraint: float  # q - sum(phi_e dxi_e)
    dcon_dv: np.ndarray | None  # (N,)
    dcon_dq: float
    state: ElementState
    h: float
    gdot: np.ndarray


def assemble(
    layer: P1Layer,
    closure: Closure,
    geometry: LayerGeometry,
    sin_theta: float,
    v: np.ndarray,
    q: float,
    rate: np.ndarray,
    drate_dv: float,
    with_q: bool,
) -> Assembled:
    """Residual h M(phi) rate + F(tau) - h sin b(phi) on nodes 1..N and its exact Jacobian.

    ``v`` holds all N + 1 nodal values (v[0] = the slip BC), ``rate`` the discrete dv/dt
    (e.g. (v - v_old) / dt) and ``drate_dv`` its derivative in v (1 / dt for backward Euler).
    """
    h = geometry.h(q)
    dh = geometry.dh_dq(q)
    s = layer.slopes(v)
    gdot = s / h
    hyd = geometry.hydrostatic(q, layer.xi_mid)
    st = closure.evaluate(gdot, hyd)
    sign = np.sign(gdot)
    mloc = layer.mass_local
    lloc = layer.load_local
    gloc = layer.slope_local
    # element products
    r0, r1 = rate[:-1], rate[1:]
    m_rate = np.empty((layer.elements, 2))
    m_rate[:, 0] = layer.m00 * r0 + layer.m01 * r1
    m_rate[:, 1] = layer.m10 * r0 + layer.m11 * r1
    r_loc = (
        h * st.phi[:, None] * m_rate
        + st.tau[:, None] * gloc
        - h * sin_theta * st.phi[:, None] * lloc
    )
    # derivatives of element quantities in the slope s and in q
    dI_ds = st.dI_dabs * sign / h
    dphi_ds = st.dphi_dI * dI_ds
    dtau_ds = ((st.dmu_dI * st.P + st.mu * st.dP_dI) * st.dI_dabs * np.abs(st.S)
               + st.mu * st.P * st.dS) / h
    # local Jacobian d r_{e,a} / d v_{e,b}
    ds_dv = layer.ds_dv
    coeff = h * dphi_ds[:, None] * m_rate + dtau_ds[:, None] * gloc \
        - h * sin_theta * dphi_ds[:, None] * lloc  # (nel, 2): d r_a / d s
    j_loc = h * st.phi[:, None, None] * mloc * drate_dv + coeff[:, :, None] * ds_dv[:, None, :]
    n = layer.elements + 1
    res_full = np.zeros(n)
    res_full[:-1] += r_loc[:, 0]
    res_full[1:] += r_loc[:, 1]
    diag = np.zeros(n)
    diag[:-1] += j_loc[:, 0, 0]
    diag[1:] += j_loc[:, 1, 1]
    upper = j_loc[:, 0, 1]  # d r_e / d v_{e+1}
    lower = j_loc[:, 1, 0]  # d r_{e+1} / d v_e
    bands = np.zeros((3, n - 1))
    bands[1] = diag[1:]
    bands[0, 1:] = upper[1:]
    bands[2, :-1] = lower[1:]

    dres_dq = None
    dcon_dv = None
    constraint = 0.0
    dcon_dq = 1.0
    if with_q:
        dgdot_dq = -gdot * dh / h
        dhyd_dq = geometry.dhydrostatic_dq(q, layer.xi_mid)
        safe_hyd = np.where(hyd > 0, hyd, 1.0)
        dI_dhyd = np.where(hyd > 0, -st.dI_dabs * np.abs(gdot) / (2.0 * safe_hyd), 0.0)
        dI_dq = st.dI_dabs * sign * dgdot_dq + dI_dhyd * dhyd_dq
        dP_dq = st.dP_dI * dI_dq + np.where(hyd > 0, st.P / safe_hyd, 0.0) * dhyd_dq
        dtau_dq = (st.dmu_dI * st.P * dI_dq + st.mu * dP_dq) * st.S \
            + st.mu * st.P * st.dS * dgdot_dq
        dphi_dq = st.dphi_dI * dI_dq
        d_loc = (
            (dh * st.phi + h * dphi_dq)[:, None] * m_rate
            + dtau_dq[:, None] * gloc
            - sin_theta * (dh * st.phi + h * dphi_dq)[:, None] * lloc
        )
        dq_full = np.zeros(n)
        dq_full[:-1] += d_loc[:, 0]
        dq_full[1:] += d_loc[:, 1]
        dres_dq = dq_full[1:]
        w = layer.dxi
        constraint = q - float(np.dot(st.phi, w))
        dcon_full = np.zeros(n)
        g_s = -w * dphi_ds
        dcon_full[:-1] += g_s * ds_dv[:, 0]
        dcon_full[1:] += g_s * ds_dv[:, 1]
        dcon_dv = dcon_full[1:]
        dcon_dq = 1.0 - float(np.dot(w, dphi_dq))
    return Assembled(res_full[1:], bands, dres_dq, constraint, dcon_dv, dcon_dq, st, h, gdot)
