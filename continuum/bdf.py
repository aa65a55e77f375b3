"""Variable-step BDF bookkeeping of ``stepping.Integrator`` compiled: weights, predictor, error.

The weights of ``stepping._derivative_weights`` / ``_extrapolation_weights`` (the plain-Python
references, tested against these), the predictor, and the local error estimate: the BDF-k
solution satisfies p'(t_new) = f with p the interpolant of degree k; for the exact solution the
interpolation error gives p' - y' = y^(k+1)/(k+1)! prod_j (t_new - t_j), and dividing by the
weight alpha_0 of y_new gives the local error; y^(k+1)/(k+1)! is the (k+1)-th divided
difference of the last k + 2 solutions (for k = 2: 2/9 h^3 y^(3) on equal steps). The error is
scaled by atol + rtol max|v| (and atol + rtol h for the height). Past solutions live in a fixed
ring, so nothing is allocated per step.
"""

from __future__ import annotations

import numpy as np
from numba import njit


class PastSolutions:
    """The last ``capacity`` accepted (t, v, q, h), newest in row ``count - 1``."""

    def __init__(self, capacity: int, nodes: int) -> None:
        self.t = np.zeros(capacity)
        self.q = np.zeros(capacity)
        self.h = np.zeros(capacity)
        self.V = np.zeros((capacity, nodes))
        self.count = 0
        self.nodes_buf = np.zeros(capacity + 1)
        self.weights_buf = np.zeros(capacity + 1)
        self.dd_buf = np.zeros(capacity + 2)

    def push(self, t: float, v: np.ndarray, q: float, h: float) -> None:
        push(self.t, self.V, self.q, self.h, self.count, t, v, q, h)
        self.count = min(self.count + 1, self.t.shape[0])

    def newest_v(self) -> np.ndarray:
        return self.V[self.count - 1]


@njit(cache=True)
def push(pt, PV, pq, ph, count, t, v, q, h):
    """Append a solution, dropping the oldest when the ring is full."""
    cap = pt.shape[0]
    row = count
    if count == cap:
        for r in range(cap - 1):
            pt[r] = pt[r + 1]
            pq[r] = pq[r + 1]
            ph[r] = ph[r + 1]
            for i in range(PV.shape[1]):
                PV[r, i] = PV[r + 1, i]
        row = cap - 1
    pt[row] = t
    pq[row] = q
    ph[row] = h
    for i in range(PV.shape[1]):
        PV[row, i] = v[i]


@njit(cache=True)
def derivative_weights(nodes, size, out):
    """Weights a_j with p'(nodes[0]) = sum_j a_j y_j for the interpolant through the nodes."""
    t0 = nodes[0]
    s = 0.0
    for m in range(1, size):
        s += 1.0 / (t0 - nodes[m])
    out[0] = s
    for j in range(1, size):
        num = 1.0
        for m in range(1, size):
            if m != j:
                num *= t0 - nodes[m]
        den = 1.0
        for m in range(size):
            if m != j:
                den *= nodes[j] - nodes[m]
        out[j] = num / den


@njit(cache=True)
def stage_inputs(pt, PV, pq, count, k, t_new, known, guess, nodes, weights, extra):
    """BDF-k constants of the step to t_new: fills ``known`` (the past part of dv/dt) and
    ``guess`` (the start of Newton, extrapolated through the last k + ``extra`` past points,
    ``extra`` 0 or 1); returns (c0, q_guess)."""
    nodes[0] = t_new
    for j in range(k):
        nodes[1 + j] = pt[count - 1 - j]
    derivative_weights(nodes, k + 1, weights)
    c0 = weights[0]
    n = known.shape[0]
    newest = count - 1
    for i in range(n):
        known[i] = weights[1] * PV[newest, i]
    for j in range(1, k):
        a = weights[1 + j]
        for i in range(n):
            known[i] += a * PV[newest - j, i]
    # the start of Newton: Lagrange extrapolation through the last m = k + extra past points
    # (with extra = 1 degree k, one more than the formula uses) when the history has them
    m = k + 1 if (extra > 0 and count > k) else k
    if m > k:
        nodes[1 + k] = pt[count - 1 - k]
    for j in range(m):
        w = 1.0
        tj = nodes[1 + j]
        for other in range(m):
            if other != j:
                tm = nodes[1 + other]
                w *= (t_new - tm) / (tj - tm)
        weights[j] = w
    for i in range(n):
        guess[i] = weights[0] * PV[newest, i]
    for j in range(1, m):
        w = weights[j]
        for i in range(n):
            guess[i] += w * PV[newest - j, i]
    q_guess = 0.0
    for j in range(m):
        q_guess += weights[j] * pq[newest - j]
    return c0, q_guess


@njit(cache=True)
def _dd_weights(ts, size, out):
    """Weights w_j with sum_j w_j y_j = the highest-order divided difference of (ts[:size], y):
    w_j = 1 / prod_{l != j} (ts[j] - ts[l]) (one set for every node)."""
    for j in range(size):
        w = 1.0
        for m in range(size):
            if m != j:
                w *= ts[j] - ts[m]
        out[j] = 1.0 / w


@njit(cache=True)
def local_error(pt, PV, ph, count, k, t_new, v_new, h_new, c0, atol, rtol, ts, vals):
    """Scaled local error of the BDF-k step: the root mean square over the nodes of the
    estimated error over one scale, atol + rtol max|v| (and the height's error over its own
    scale, whichever is larger); 0 without enough past."""
    if count < k + 1:
        return 0.0
    first = count - (k + 1)
    for j in range(k + 1):
        ts[j] = pt[first + j]
    ts[k + 1] = t_new
    _dd_weights(ts, k + 2, vals)
    factor = 1.0
    for j in range(k):
        factor *= t_new - pt[count - 1 - j]
    factor /= c0
    newest = count - 1
    big_new = 0.0
    big_old = 0.0
    n = v_new.shape[0]
    for i in range(n):
        big_new = max(big_new, abs(v_new[i]))
        big_old = max(big_old, abs(PV[newest, i]))
    scale_v = atol + rtol * max(big_new, big_old)
    scale_h = atol + rtol * h_new
    worst = 0.0
    for i in range(n):
        dd = vals[k + 1] * v_new[i]
        for j in range(k + 1):
            dd += vals[j] * PV[first + j, i]
        e = factor * dd
        worst += e * e
    worst = np.sqrt(worst / n)
    dd = vals[k + 1] * h_new
    for j in range(k + 1):
        dd += vals[j] * ph[first + j]
    err_h = abs(factor * dd) / scale_h
    return max(worst / scale_v, err_h)


@njit(cache=True)
def ill_posed_scan(E, dxi, xi_mid, delta):
    """(min mu, fraction of the layer with d tau/d gdot <= 0 where |gdot| > delta, the lowest
    such xi, the smallest such d tau/d gdot); -1 and +inf when there is none."""
    min_mu = np.inf
    frac = 0.0
    low = np.inf
    min_d = np.inf
    for e in range(E.shape[1]):
        mu = E[2, e]
        if mu < min_mu:
            min_mu = mu
        d = (E[3, e] * E[4, e] + mu * E[5, e]) * E[1, e]
        if abs(E[11, e]) > delta and d <= 0:
            frac += dxi[e]
            low = min(low, xi_mid[e])
            min_d = min(min_d, d)
    return min_mu, frac, low, min_d


@njit(cache=True)
def max_abs(v):
    """max_i |v_i| (0 for an empty array)."""
    big = 0.0
    for i in range(v.shape[0]):
        a = abs(v[i])
        if a > big:
            big = a
    return big


@njit(cache=True)
def remaining_change(recent, count, rate, t_mid, index):
    """``stepping._remaining_change`` on the ring ``recent`` (rows (|dv/dt|, |dh/dt|, t_mid)
    of the last ``count`` steps, oldest first) for the present ``rate`` at ``t_mid``."""
    if rate == 0.0:
        return 0.0
    if count == 0:
        return np.inf
    row = 0
    for r in range(1, count):  # the first of equal largest, as max(key=...) picks it
        if recent[r, index] > recent[row, index]:
            row = r
    r_before = recent[row, index]
    if not r_before > rate:
        return np.inf
    relax = (t_mid - recent[row, 2]) / np.log(r_before / rate)
    return rate * relax


@njit(cache=True)
def accept_step(v_old, v_new, t_old, t_new, h_old, h_new, atol, recent, count, E, E_acc,
                dxi, xi_mid, delta, out):
    """The bookkeeping of one accepted step in one pass (``Integrator.run``).

    Steady-state test: the remaining changes in v and h (``remaining_change``) from the rates
    of this step and the last ``count`` in ``recent``, which then takes this step's rates (a
    ring of ``recent.shape[0]`` rows); returns the new count. Copies the kernel's element state
    ``E`` into ``E_acc`` and fills ``out`` with (remaining v, remaining h, max|v_new| floored at
    atol, integral of phi dxi (the layer mass over h), layer average of v, min phi, and
    ``ill_posed_scan``'s min mu, fraction, lowest xi, smallest d tau/d gdot).
    """
    dt = t_new - t_old
    rate_v = 0.0
    v_norm = 0.0
    for i in range(v_new.shape[0]):
        r = abs((v_new[i] - v_old[i]) / dt)
        if r > rate_v:
            rate_v = r
        a = abs(v_new[i])
        if a > v_norm:
            v_norm = a
    rate_h = abs(h_new - h_old) / dt
    t_mid = 0.5 * (t_old + t_new)
    out[0] = remaining_change(recent, count, rate_v, t_mid, 0)
    out[1] = remaining_change(recent, count, rate_h, t_mid, 1)
    window = recent.shape[0]
    if count == window:
        for r in range(window - 1):
            for c in range(3):
                recent[r, c] = recent[r + 1, c]
        count -= 1
    recent[count, 0] = rate_v
    recent[count, 1] = rate_h
    recent[count, 2] = t_mid
    count += 1
    out[2] = max(v_norm, atol)
    for r in range(E.shape[0]):
        for e in range(E.shape[1]):
            E_acc[r, e] = E[r, e]
    phi_dxi = 0.0
    min_phi = np.inf
    v_avg = 0.0
    for e in range(dxi.shape[0]):
        phi = E[6, e]
        phi_dxi += phi * dxi[e]
        if phi < min_phi:
            min_phi = phi
        v_avg += dxi[e] * (0.5 * (v_new[e] + v_new[e + 1]))
    out[3] = phi_dxi
    out[4] = v_avg
    out[5] = min_phi
    out[6], out[7], out[8], out[9] = ill_posed_scan(E, dxi, xi_mid, delta)
    return count
