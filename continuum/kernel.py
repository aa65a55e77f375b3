# ruff: noqa: E741  (I is the inertial number throughout, as in the paper)
"""Compiled stage kernel: the residual, Jacobian and damped Newton of ``fem.assemble`` in numba.

The same equations as ``fem.assemble`` + ``closure.Closure.evaluate`` (Eqs. 5, 8-15, 17 in the
P1 weak form), element by element in one loop, with every parameter checked once per scene
(``scene.validate_scene``) instead of once per call. Why compiled: a numpy pass over the 50
elements needs about 150 array operations per Newton iteration (laws, derivatives, assembly,
the q border) at 0.5-1 us each, so it cannot reach tens of microseconds; the loop below does the
same arithmetic in about 2 us (``benchmarks/kernel_speed.py``). The numpy path stays the
reference: ``tests/test_continuum_kernel.py`` checks both agree to round-off on every law.

Layouts (built once by :class:`StageKernel`):

* ``p``: the scene's scalars (indices ``P_*`` below),
* ``L``: the mesh arrays (rows dxi, xi_mid, m00, m01, m10, m11, load0, load1, slope0, slope1),
* ``E``: the element state written by each assembly (rows ``E_*``: I, dI/d|gdot|, mu, mu', P,
  P', phi, phi', S, S', tau, gdot),
* ``J``: the free-node arrays (rows residual, lower, diag, upper, dres/dq, dcon/dv) and ``W``
  scratch for the bordered tridiagonal solve (LAPACK dgtsv's partial pivoting, two
  right-hand sides).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .fem import P1Layer
from .inertial import DEFAULT_I_CAP
from .rheology import n1_switch_point
from .scene import Scene

LAW_CODES = {"linear": 0, "jfp": 1, "mk": 2}
MU_ORDER = {"linear": ("tan_theta_r", "b"), "jfp": ("mu_s", "mu_m", "I0"),
            "mk": ("mu_s", "c1", "c2", "I0")}

(P_LAW, P_MU0, P_MU1, P_MU2, P_MU3, P_N1, P_A, P_B, P_C, P_K, P_ISW, P_DIL, P_PHIMAX, P_AD,
 P_ALPHA, P_PHIC, P_DELTA, P_ICAP, P_MASS, P_HMIN, P_COS, P_DILATION, P_SIN, P_WITHQ) = range(24)
N_PARAMS = 24
(E_I, E_DI, E_MU, E_DMU, E_P, E_DP, E_PHI, E_DPHI, E_S, E_DS, E_TAU, E_GDOT) = range(12)
N_STATE = E_GDOT  # rows 0..N_STATE-1 are the fields of closure.ElementState, in order
(J_RES, J_LOW, J_DIAG, J_UP, J_DQ, J_DCON) = range(6)

OK, FAIL_NONFINITE, FAIL_LINESEARCH, FAIL_ITERATIONS = range(4)


def supports(scene: Scene) -> bool:
    """Whether the kernel implements the scene's friction law (otherwise numpy is used)."""
    return scene.rheology in LAW_CODES


class StageKernel:
    """The packed scene, mesh and work arrays of one integrator (allocated once)."""

    def __init__(self, scene: Scene, layer: P1Layer, delta: float, sin_theta: float,
                 cos_theta: float, mass: float) -> None:
        p = np.zeros(N_PARAMS)
        p[P_LAW] = LAW_CODES[scene.rheology]
        for k, key in enumerate(MU_ORDER[scene.rheology]):
            p[P_MU0 + k] = scene.mu_params[key]
        n1 = scene.n1_params
        if n1 is not None:
            p[P_N1] = 1.0
            p[P_A], p[P_B], p[P_C], p[P_K] = n1["A"], n1["B"], n1["C"], n1["K"]
            p[P_ISW] = n1_switch_point(n1["A"], n1["B"], n1["C"], n1["K"], n1["I_star"],
                                       n1["continuous"])
        if scene.dilatancy:
            dil = scene.laws["dilatancy"]
            p[P_DIL] = 1.0
            p[P_PHIMAX], p[P_AD], p[P_ALPHA] = dil["phi_max"], dil["a"], dil["alpha"]
        p[P_PHIC] = scene.phi_constant
        p[P_DELTA] = delta
        p[P_ICAP] = DEFAULT_I_CAP
        p[P_MASS] = mass
        p[P_HMIN] = scene.h_min
        p[P_COS] = cos_theta
        p[P_DILATION] = 1.0 if scene.dilation else 0.0
        p[P_SIN] = sin_theta
        p[P_WITHQ] = 1.0 if scene.dilatancy else 0.0
        self.p = p
        nel = layer.elements
        self.L = np.ascontiguousarray(np.stack([
            layer.dxi, layer.xi_mid, layer.m00, layer.m01, layer.m10, layer.m11,
            layer.load_local[:, 0], layer.load_local[:, 1],
            layer.slope_local[:, 0], layer.slope_local[:, 1],
            np.sqrt(1.0 - layer.xi_mid), 1.0 / layer.dxi]))  # rows 10, 11: per-element constants
        self.E = np.zeros((12, nel))
        self.J = np.zeros((6, nel))
        self.W = np.zeros((6, nel))
        self.v_try = np.zeros(nel + 1)
        self.dv = np.zeros(nel)

    def assemble(self, v: np.ndarray, q: float, c0: float, known: np.ndarray):
        """Fill E and J at (v, q) with rate c0 v + known; returns (constraint, dcon_dq, h)."""
        return assemble_stage(v, q, c0, known, self.p, self.L, self.E, self.J, True)

    def newton(self, v: np.ndarray, q: float, c0: float, known: np.ndarray, tol_v: float,
               tol_q: float, max_newton: int, final_jac: bool = True):
        """Damped Newton on one stage, v updated in place: (status, q, merit, iterations,
        assemblies, constraint, dcon_dq, h). Converged when the full correction is at most
        tol_v in every velocity and tol_q in q. J holds the converged state's Jacobian only
        with ``final_jac`` (E, the residual and the constraint always)."""
        return newton_stage(v, q, c0, known, self.p, self.L, self.E, self.J, self.W,
                            self.v_try, self.dv, tol_v, tol_q, max_newton, final_jac)


SQRT2 = math.sqrt(2.0)

#: fast-math without the no-NaN / no-inf assumptions (a non-finite state must stay visible)
FAST = {"contract", "arcp", "reassoc", "nsz"}


@njit(cache=True, fastmath=FAST)
def assemble_stage(v, q, c0, known, p, L, E, J, jac):
    """Residual h M(phi) rate + F(tau) - h sin b(phi) and its exact Jacobian (fem.assemble).

    Without ``jac`` only the residual, the state rows, the constraint and dcon_dq: the last
    assembly of a stage Newton already knows to be converged needs no Jacobian.
    """
    law = int(p[P_LAW])
    n1 = p[P_N1] != 0.0
    dil = p[P_DIL] != 0.0
    with_q = p[P_WITHQ] != 0.0
    dilation = p[P_DILATION] != 0.0
    mass, h_min, cos_t, sin_t = p[P_MASS], p[P_HMIN], p[P_COS], p[P_SIN]
    A, B, C, K, i_sw = p[P_A], p[P_B], p[P_C], p[P_K], p[P_ISW]
    delta2 = p[P_DELTA] * p[P_DELTA]
    i_cap = p[P_ICAP]
    if dilation:
        h = mass / q
        dh = -mass / q**2
    else:
        h = h_min
        dh = 0.0
    nel = L.shape[1]
    sqrt_2mk = math.sqrt(2.0 - K)
    two_minus_c = 2.0 - C
    # per element hyd = q cos h (1 - xi) and sqrt(hyd) = sqrt(q cos h) sqrt(1 - xi) (L[10])
    hyd_top = q * cos_t * h
    sqrt_top = math.sqrt(hyd_top) if hyd_top > 0 else 0.0
    inv_h = 1.0 / h
    constraint = q
    dcon_dq = 1.0
    for r in range(nel):
        J[J_RES, r] = 0.0
        if jac:
            J[J_DIAG, r] = 0.0
            J[J_DQ, r] = 0.0
            J[J_DCON, r] = 0.0
    for e in range(nel):
        dxi = L[0, e]
        s = (v[e + 1] - v[e]) * L[11, e]
        gd = s * inv_h
        hyd = hyd_top * (1.0 - L[1, e])
        sqrt_hyd = sqrt_top * L[10, e]
        g = abs(gd)
        # inertial number (Eq. 12, or Eqs. 14-15 with N1)
        if not n1:
            sq = sqrt_hyd
            if g >= i_cap * sq:
                I = i_cap if g > 0 else 0.0
                dI = 0.0
            else:
                I = g / sq
                dI = 1.0 / sq
        else:
            two_s = 2.0 * hyd
            sqrt_two_s = SQRT2 * sqrt_hyd
            if g * sqrt_2mk <= i_sw * sqrt_two_s:
                if two_s > 0:
                    root_s = sqrt_2mk / sqrt_two_s
                    I = g * root_s
                    dI = root_s
                else:
                    I = g * sqrt_2mk
                    dI = 0.0
            else:
                disc = math.sqrt((B * g) ** 2 + 4.0 * two_minus_c * (two_s + A * g * g))
                den = B * g + disc
                I = 2.0 * two_minus_c * g / den if den > 0 else 0.0
                f_quad = (A * I + B) * I + C
                den_d = 2.0 * (two_s + A * g * g) * I + B * g * g
                dI = 2.0 * g * max(2.0 - f_quad, 0.0) / den_d if den_d > 0 else 0.0
        # friction law (Eqs. 8, 9 or the linear law)
        if law == 0:
            mu = p[P_MU0] + p[P_MU1] * I
            dmu = p[P_MU1]
        elif law == 1:
            mu_s, mu_m, i0 = p[P_MU0], p[P_MU1], p[P_MU2]
            inv = 1.0 / (I + i0)
            mu = mu_s + (mu_m - mu_s) * I * inv
            dmu = (mu_m - mu_s) * i0 * inv * inv
        else:
            mu_s, c1, c2, i0 = p[P_MU0], p[P_MU1], p[P_MU2], p[P_MU3]
            inv = 1.0 / (I + i0)
            mu = mu_s + (c1 - c2 * I) * I * inv
            dmu = (c1 * i0 - 2.0 * c2 * i0 * I - c2 * I * I) * inv * inv
        # pressure (Eq. 11, f of Eq. 13)
        if n1:
            if I <= i_sw:
                f = K
                df = 0.0
            else:
                f = (A * I + B) * I + C
                df = 2.0 * A * I + B
            inv_f = 1.0 / (2.0 - f)
            P = 2.0 * hyd * inv_f
            dP = P * df * inv_f
        else:
            P = hyd
            dP = 0.0
        # solids fraction (Eq. 10)
        if dil:
            a_d, alpha = p[P_AD], p[P_ALPHA]
            if I > 1e-12:  # one power: I^alpha = I I^(alpha - 1)
                i_pow = power_from_last(I, alpha, a_d, E[E_I, e], E[E_DPHI, e])
                phi = p[P_PHIMAX] - a_d * I * i_pow
                dphi = -a_d * alpha * i_pow
            else:
                phi = p[P_PHIMAX] - a_d * I**alpha
                i_safe = max(I, 1e-12) if alpha < 1.0 else I
                dphi = -a_d * alpha * i_safe ** (alpha - 1.0)
        else:
            phi = p[P_PHIC]
            dphi = 0.0
        root = math.sqrt(gd * gd + delta2)
        S = gd / root
        dS = delta2 / (root * root * root)
        tau = mu * P * S
        E[E_I, e] = I
        E[E_DI, e] = dI
        E[E_MU, e] = mu
        E[E_DMU, e] = dmu
        E[E_P, e] = P
        E[E_DP, e] = dP
        E[E_PHI, e] = phi
        E[E_DPHI, e] = dphi
        E[E_S, e] = S
        E[E_DS, e] = dS
        E[E_TAU, e] = tau
        E[E_GDOT, e] = gd
        # element residual and Jacobian (fem.assemble)
        r0 = c0 * v[e] + known[e]
        r1 = c0 * v[e + 1] + known[e + 1]
        mr0 = L[2, e] * r0 + L[3, e] * r1
        mr1 = L[4, e] * r0 + L[5, e] * r1
        l0, l1, g0, g1 = L[6, e], L[7, e], L[8, e], L[9, e]
        res0 = h * phi * mr0 + tau * g0 - h * sin_t * phi * l0
        res1 = h * phi * mr1 + tau * g1 - h * sin_t * phi * l1
        if e >= 1:
            J[J_RES, e - 1] += res0
        J[J_RES, e] += res1
        sign = 1.0 if gd > 0 else (-1.0 if gd < 0 else 0.0)
        if jac:
            dI_ds = dI * sign / h
            dphi_ds = dphi * dI_ds
            dsp = L[11, e]  # 1 / dxi
            dsm = -dsp
            dtau_ds = ((dmu * P + mu * dP) * dI * abs(S) + mu * P * dS) / h
            coeff0 = h * dphi_ds * mr0 + dtau_ds * g0 - h * sin_t * dphi_ds * l0
            coeff1 = h * dphi_ds * mr1 + dtau_ds * g1 - h * sin_t * dphi_ds * l1
            hphi = h * phi
            j00 = hphi * L[2, e] * c0 + coeff0 * dsm
            j01 = hphi * L[3, e] * c0 + coeff0 * dsp
            j10 = hphi * L[4, e] * c0 + coeff1 * dsm
            j11 = hphi * L[5, e] * c0 + coeff1 * dsp
            if e >= 1:
                J[J_DIAG, e - 1] += j00
                J[J_UP, e - 1] = j01
                J[J_LOW, e - 1] = j10
            J[J_DIAG, e] += j11
        if with_q:
            dgdot_dq = -gd * dh / h
            dhyd_dq = 0.0 if dilation else cos_t * h_min * (1.0 - L[1, e])
            if hyd > 0:
                dI_dhyd = -dI * g / (2.0 * hyd)
                p_hyd = P / hyd
            else:
                dI_dhyd = 0.0
                p_hyd = 0.0
            dI_dq = dI * sign * dgdot_dq + dI_dhyd * dhyd_dq
            dphi_dq = dphi * dI_dq
            if jac:
                dP_dq = dP * dI_dq + p_hyd * dhyd_dq
                dtau_dq = (dmu * P * dI_dq + mu * dP_dq) * S + mu * P * dS * dgdot_dq
                m_q = dh * phi + h * dphi_dq
                d0 = m_q * mr0 + dtau_dq * g0 - sin_t * m_q * l0
                d1 = m_q * mr1 + dtau_dq * g1 - sin_t * m_q * l1
                g_s = -dxi * dphi_ds
                if e >= 1:
                    J[J_DQ, e - 1] += d0
                    J[J_DCON, e - 1] += g_s * dsm
                J[J_DQ, e] += d1
                J[J_DCON, e] += g_s * dsp
            constraint -= phi * dxi
            dcon_dq -= dxi * dphi_dq
    if not with_q:
        constraint = 0.0
        dcon_dq = 1.0
    return constraint, dcon_dq, h


@njit(cache=True, fastmath=FAST)
def power_from_last(I, alpha, a_d, i_last, dphi_last):
    """I^(alpha - 1), from the element's last assembly where I moved little.

    The last assembly left (i_last, dphi_last = -a_d alpha i_last^(alpha - 1)) in E. Within a
    Newton stage I changes by a relative d of 1e-6 or less, so I^(alpha - 1) = i_last^(alpha -
    1) exp((alpha - 1) ln(1 + d)), by four terms of ln(1 + d) and of exp for |d| < 1e-3
    (truncation below 1e-16 relative), costs a fifth of the power it replaces (the power
    was 40 % of an assembly at alpha = 0.99). alpha = 1 needs no power at all.
    """
    beta = alpha - 1.0
    if beta == 0.0:
        return 1.0
    if i_last > 1e-12 and a_d * alpha != 0.0:
        d = I / i_last - 1.0
        if abs(d) < 1e-3:
            log1p = d * (1.0 - d * (0.5 - d * (1.0 / 3.0 - 0.25 * d)))
            x = beta * log1p
            return (-dphi_last / (a_d * alpha)) * (1.0 + x * (1.0 + x * (0.5 + x / 6.0)))
    return I ** beta


@njit(cache=True)
def _gtsv2(dl, d, du, b1, b2):
    """Solve the tridiagonal system (dl, d, du) for two right-hand sides in place (dgtsv).

    Gaussian elimination with partial pivoting (the second superdiagonal is kept in dl);
    returns False for an exactly singular matrix.
    """
    n = d.shape[0]
    for i in range(n - 1):
        if abs(d[i]) >= abs(dl[i]):
            if d[i] == 0.0:
                return False
            fact = dl[i] / d[i]
            d[i + 1] -= fact * du[i]
            b1[i + 1] -= fact * b1[i]
            b2[i + 1] -= fact * b2[i]
            dl[i] = 0.0
        else:
            fact = d[i] / dl[i]
            d[i] = dl[i]
            temp = d[i + 1]
            d[i + 1] = du[i] - fact * temp
            if i < n - 2:
                dl[i] = du[i + 1]
                du[i + 1] = -fact * dl[i]
            else:
                dl[i] = 0.0
            du[i] = temp
            temp = b1[i]
            b1[i] = b1[i + 1]
            b1[i + 1] = temp - fact * b1[i + 1]
            temp = b2[i]
            b2[i] = b2[i + 1]
            b2[i + 1] = temp - fact * b2[i + 1]
    if d[n - 1] == 0.0:
        return False
    # back substitution by the reciprocal of each pivot (off the chain of dependent rows)
    inv = 1.0 / d[n - 1]
    b1[n - 1] *= inv
    b2[n - 1] *= inv
    if n > 1:
        inv = 1.0 / d[n - 2]
        b1[n - 2] = (b1[n - 2] - du[n - 2] * b1[n - 1]) * inv
        b2[n - 2] = (b2[n - 2] - du[n - 2] * b2[n - 1]) * inv
    for i in range(n - 3, -1, -1):
        inv = 1.0 / d[i]
        b1[i] = (b1[i] - du[i] * b1[i + 1] - dl[i] * b1[i + 2]) * inv
        b2[i] = (b2[i] - du[i] * b2[i + 1] - dl[i] * b2[i + 2]) * inv
    return True


@njit(cache=True)
def _merit(J, constraint, scale):
    """max |residual| / scale + |constraint|; inf when any entry is not finite."""
    m = 0.0
    for r in range(J.shape[1]):
        x = abs(J[J_RES, r])
        if not math.isfinite(x):
            return math.inf
        if x > m:
            m = x
    out = m / scale + abs(constraint)
    return out if math.isfinite(out) else math.inf


@njit(cache=True)
def solve_bordered(J, constraint, dcon_dq, with_q, W, dv):
    """Newton correction (dv, dq) of the bordered tridiagonal system; (ok, dq)."""
    n = J.shape[1]
    for r in range(n):
        W[0, r] = J[J_LOW, r]
        W[1, r] = J[J_DIAG, r]
        W[2, r] = J[J_UP, r]
        W[3, r] = J[J_RES, r]
        W[4, r] = J[J_DQ, r] if with_q else 0.0
    if not _gtsv2(W[0], W[1], W[2], W[3], W[4]):
        return False, 0.0
    dq = 0.0
    if with_q:
        num = constraint
        den = dcon_dq
        for r in range(n):
            num -= J[J_DCON, r] * W[3, r]
            den -= J[J_DCON, r] * W[4, r]
        dq = num / den
    ok = math.isfinite(dq)
    for r in range(n):
        dv[r] = W[3, r] - W[4, r] * dq
        if not math.isfinite(dv[r]):
            ok = False
    return ok, dq


@njit(cache=True)
def converged(size: float, last: float) -> bool:
    """Newton's stop test on the full correction just applied, scaled by its tolerance: within
    it (``size <= 1``), or, after two undamped corrections contracting at the rate
    ``rho = size / last``, an estimated remaining error ``rho / (1 - rho) size`` within it
    (Hairer & Wanner, Solving ODEs II, IV.8: saves the confirming iteration of a quadratically
    converging stage; the root is as close as the plain test would leave it)."""
    if size <= 1.0:
        return True
    if not math.isfinite(last):
        return False
    rho = size / last
    return rho < 1.0 and rho / (1.0 - rho) * size <= 1.0


@njit(cache=True)
def newton_stage(v, q, c0, known, p, L, E, J, W, v_try, dv, tol_v, tol_q, max_newton,
                 final_jac):
    """Damped Newton of ``Integrator.solve_stage`` (same line search, same convergence test).

    On return E and J[J_RES] hold the last accepted iterate, and so does the Jacobian in J
    with ``final_jac``; without it the last assembly, which the correction's size already
    shows to be the converged one, skips the Jacobian. Status OK or a FAIL_* code.
    """
    with_q = p[P_WITHQ] != 0.0
    dil = p[P_DIL] != 0.0
    scale = p[P_SIN] * p[P_MASS]
    nel = L.shape[1]
    assemblies = 1
    constraint, dcon_dq, h = assemble_stage(v, q, c0, known, p, L, E, J, True)
    merit = _merit(J, constraint, scale)
    iterations = 0
    last = math.inf  # scaled size of the previous full correction (inf: none, or damped)
    for _ in range(max_newton):
        iterations += 1
        ok, dq = solve_bordered(J, constraint, dcon_dq, with_q, W, dv)
        if not ok:
            return FAIL_NONFINITE, q, merit, iterations, assemblies, constraint, dcon_dq, h
        full = 0.0
        for r in range(nel):
            if abs(dv[r]) > full:
                full = abs(dv[r])
        size = max(full / tol_v, abs(dq) / tol_q)
        last_one = converged(size, last)  # this iteration ends the stage once accepted
        need_jac = final_jac or not last_one
        lam = 1.0
        accepted = False
        q_try = q
        m_try = merit
        for _ls in range(8):
            v_try[0] = v[0]
            for r in range(nel):
                v_try[r + 1] = v[r + 1] - lam * dv[r]
            q_try = q - lam * dq
            if not with_q or (0.0 < q_try <= 1.0):
                assemblies += 1
                con_t, dcq_t, h_t = assemble_stage(v_try, q_try, c0, known, p, L, E, J,
                                                   need_jac)
                m_try = _merit(J, con_t, scale)
                admissible = True
                if dil:
                    for e in range(nel):
                        if not E[E_PHI, e] > 0.0:
                            admissible = False
                            break
                if (math.isfinite(m_try) and admissible
                        and (m_try < merit or m_try < 1e-13 or lam < 0.02)):
                    accepted = True
                    constraint, dcon_dq, h = con_t, dcq_t, h_t
                    break
            lam *= 0.5
        if not accepted:
            return FAIL_LINESEARCH, q, merit, iterations, assemblies, constraint, dcon_dq, h
        for r in range(nel):
            v[r + 1] = v_try[r + 1]
        q = q_try
        merit = m_try
        if last_one:
            return OK, q, merit, iterations, assemblies, constraint, dcon_dq, h
        if merit < 1e-14:
            return OK, q, merit, iterations, assemblies, constraint, dcon_dq, h
        last = size if lam == 1.0 else math.inf
    return FAIL_ITERATIONS, q, merit, iterations, assemblies, constraint, dcon_dq, h
