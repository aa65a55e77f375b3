"""Linear spring-dashpot contact (L2 model of Silbert et al. 2001) as LAMMPS implements it.

``pair_style gran/hooke/history`` applies the normal force ``k_n delta - m_eff gamma_n v_n``
(``m_eff = m_i m_j / (m_i + m_j)``, or the mobile disk's mass when the partner is frozen by
``fix freeze``).  The overlap then obeys ``delta'' + gamma_n delta' + (k_n / m_eff) delta = 0``:
a damped oscillator with half-damping ``beta = gamma_n / 2`` and ``omega_0 = sqrt(k_n / m_eff)``.
The contact lasts half a damped period, ``t_c = pi / sqrt(omega_0^2 - beta^2)``, and the normal
coefficient of restitution is ``e_n = exp(-beta t_c)``.  Inverting that is the one place where
gamma_n is derived from e_n (paper Sec. II: e_n = 0.5 and 0.1).

With a finite time step the measured restitution differs from that formula: LAMMPS's velocity
Verlet (``fix nve/sphere``) evaluates the dashpot with the half-step velocity and a contact ends
between two steps, so at dt = 1e-4 and k_n = 2e5 the formula gives e = 0.092 instead of 0.1
(phase-averaged).  :func:`restitution_discrete` replays LAMMPS's integrator for one binary
contact exactly (checked against LAMMPS in ``tests/test_dem_restitution.py``), and
:func:`gamma_n_for_time_step` chooses gamma_n so that the restitution averaged over the phase
at which a contact starts (uniform, as in a dense flow) equals e_n at the deck's time step.  For
dt -> 0 it tends to the formula.

Because gamma_n is one number per simulation while m_eff differs per pair, the deck guarantees e_n
for the *reference pair*: two mobile disks of the mean diameter d = 1 (m_eff = m/2).  Other pairs
(polydisperse, or a disk hitting the frozen base, m_eff = m) have the e_n returned by
:func:`restitution` for their own m_eff.  Everything is dimensionless (d = g = rho_p = 1).
"""

from __future__ import annotations

import math

import numpy as np

#: Silbert et al. (2001), L2 model, in units of m g / d (m = mass of a mean disk).
K_N_PAPER = 2.0e5
#: Tangential stiffness ratio of the L2 model.
K_T_OVER_K_N = 2.0 / 7.0
#: Material density of the disks; in 2D, mass = rho_p * pi * r^2 (``set ... density/disc``).
RHO_P = 1.0


def disk_mass(diameter: float = 1.0, rho_p: float = RHO_P) -> float:
    """Mass of a 2D disk, ``rho_p pi (d/2)^2`` (LAMMPS ``density/disc`` convention)."""
    if diameter <= 0 or rho_p <= 0:
        raise ValueError(f"diameter and rho_p must be > 0, got {diameter}, {rho_p}")
    return rho_p * math.pi * diameter**2 / 4.0


def reference_m_eff(diameter: float = 1.0, rho_p: float = RHO_P) -> float:
    """Effective mass of the reference pair: two mobile disks of the mean diameter (m/2)."""
    return disk_mass(diameter, rho_p) / 2.0


def gamma_n_from_restitution(e_n: float, k_n: float, m_eff: float) -> float:
    """gamma_n (1/time) giving restitution ``e_n`` for a pair of effective mass ``m_eff``.

    ``gamma_n = 2 sqrt(k_n / m_eff) (-ln e_n) / sqrt(pi^2 + ln^2 e_n)``; e_n = 1 gives 0.
    """
    if not 0.0 < e_n <= 1.0:
        raise ValueError(f"e_n must be in (0, 1], got {e_n}")
    if k_n <= 0 or m_eff <= 0:
        raise ValueError(f"k_n and m_eff must be > 0, got k_n={k_n}, m_eff={m_eff}")
    log_e = math.log(e_n)
    return 2.0 * math.sqrt(k_n / m_eff) * abs(log_e) / math.sqrt(math.pi**2 + log_e**2)


def restitution(gamma_n: float, k_n: float, m_eff: float) -> float:
    """Normal restitution of a pair with effective mass ``m_eff`` (inverse of the above).

    Returns 0 for an overdamped contact (the disks never separate on their own).
    """
    if gamma_n < 0 or k_n <= 0 or m_eff <= 0:
        raise ValueError(f"need gamma_n >= 0, k_n > 0, m_eff > 0; got {gamma_n}, {k_n}, {m_eff}")
    beta = gamma_n / 2.0
    omega0_sq = k_n / m_eff
    if beta**2 >= omega0_sq:
        return 0.0
    return math.exp(-beta * math.pi / math.sqrt(omega0_sq - beta**2))


def restitution_discrete(gamma_n: float, k_n: float, m_eff: float, dt: float,
                         phases: np.ndarray | None = None) -> np.ndarray:
    """Restitution of one binary contact as LAMMPS's integrator produces it, per start phase.

    ``phases`` in (0, 1] is the overlap at the first step in contact in units of ``v_in dt``
    (default: 256 phases uniform in (0, 1)).  The relative coordinate obeys LAMMPS's velocity
    Verlet: half kick, drift, force ``-k_n/m_eff delta - gamma_n v_half`` while ``delta > 0``,
    half kick; the contact ends at the first drift that leaves ``delta <= 0``.
    """
    if dt <= 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    if phases is None:
        phases = (np.arange(256) + 0.5) / 256
    omega0_sq = k_n / m_eff
    delta = np.asarray(phases, dtype=float) * dt  # approach speed 1 (the map is linear)
    v_half = np.ones_like(delta)
    accel = -omega0_sq * delta - gamma_n * v_half
    vel = v_half + 0.5 * dt * accel
    e = np.zeros_like(delta)
    active = np.ones(delta.shape, dtype=bool)
    max_steps = int(20 * math.pi / (math.sqrt(omega0_sq) * dt)) + 100
    for _ in range(max_steps):
        v_half = vel + 0.5 * dt * accel
        delta = delta + dt * v_half
        separated = active & (delta <= 0)
        e[separated] = -v_half[separated]
        active &= ~separated
        if not active.any():
            return e
        accel = np.where(active, -omega0_sq * delta - gamma_n * v_half, 0.0)
        vel = v_half + 0.5 * dt * accel
    return e  # still in contact: overdamped, e = 0 for those phases


#: Finest time step accepted, in steps per undamped contact: the replay of the integrator costs
#: one Python step per step (1e4: a few seconds); the decks use about 50.
MAX_STEPS_PER_CONTACT = 1e4


def gamma_n_for_time_step(e_n: float, k_n: float, m_eff: float, dt: float) -> float:
    """gamma_n whose phase-averaged :func:`restitution_discrete` at ``dt`` equals ``e_n``."""
    guess = gamma_n_from_restitution(e_n, k_n, m_eff)
    steps_per_contact = math.pi / math.sqrt(k_n / m_eff) / dt
    if steps_per_contact > MAX_STEPS_PER_CONTACT:
        raise ValueError(f"dt = {dt} resolves a contact with {steps_per_contact:.3g} steps, more "
                         f"than {MAX_STEPS_PER_CONTACT:g}: use a coarser dt (the decks: ~50)")

    def mismatch(gamma: float) -> float:
        return float(restitution_discrete(gamma, k_n, m_eff, dt).mean()) - e_n

    if mismatch(0.0) <= 0.0:  # e_n at (or above) the undamped discrete restitution
        return 0.0
    upper = max(2.0 * guess, 1.0)
    while mismatch(upper) > 0.0:
        upper *= 2.0
        if upper > 2.0 * math.sqrt(k_n / m_eff):
            raise ValueError(
                f"e_n = {e_n} is not reachable at dt = {dt} with k_n = {k_n}: the time step "
                f"does not resolve the contact (t_contact / dt = "
                f"{math.pi / math.sqrt(k_n / m_eff) / dt:.3g}; use dt <~ t_contact / 20)")
    from scipy.optimize import brentq  # lazy: scipy.optimize alone doubles the CLI start-up

    return brentq(mismatch, 0.0, upper, xtol=1e-12 * max(guess, 1.0), rtol=1e-12)


def contact_time(gamma_n: float, k_n: float, m_eff: float) -> float:
    """Duration of a binary contact, ``pi / sqrt(k_n/m_eff - gamma_n^2/4)``."""
    omega_sq = k_n / m_eff - (gamma_n / 2.0) ** 2
    if omega_sq <= 0:
        raise ValueError("overdamped contact: no finite contact time")
    return math.pi / math.sqrt(omega_sq)


def contact_vars(e_n: float, dt: float, k_n: float = K_N_PAPER, k_t: float | None = None,
                 gamma_t: float = 0.0) -> dict[str, float]:
    """The contact knobs of contact.in: restitution ``e_n`` for the reference pair at ``dt``.

    ``k_t`` defaults to 2/7 k_n; ``gamma_t`` (tangential damping) to 0 as in Silbert's L2.
    """
    return {
        "k_n": k_n,
        "k_t": K_T_OVER_K_N * k_n if k_t is None else k_t,
        "gamma_n": gamma_n_for_time_step(e_n, k_n, reference_m_eff(), dt),
        "gamma_t": gamma_t,
    }
