"""Contact model algebra (lammps_inputs/contact.py): no LAMMPS needed."""

import math

import numpy as np
import pytest

from lammps_inputs import contact


@pytest.mark.parametrize("e_n", [0.1, 0.5, 0.9, 0.999])
def test_formula_inverts(e_n):
    m_eff = contact.reference_m_eff()
    gamma = contact.gamma_n_from_restitution(e_n, 2e5, m_eff)
    assert contact.restitution(gamma, 2e5, m_eff) == pytest.approx(e_n, rel=1e-12)


def test_elastic_limit_and_range():
    assert contact.gamma_n_from_restitution(1.0, 2e5, 0.4) == 0.0
    for bad in (0.0, -0.1, 1.01):
        with pytest.raises(ValueError, match="e_n"):
            contact.gamma_n_from_restitution(bad, 2e5, 0.4)


def test_discrete_replay_tends_to_formula_as_dt_shrinks():
    """LAMMPS's velocity Verlet replayed for one contact: O(dt) error that vanishes."""
    m_eff, k_n = contact.reference_m_eff(), 2e5
    gamma = contact.gamma_n_from_restitution(0.1, k_n, m_eff)
    errors = [abs(contact.restitution_discrete(gamma, k_n, m_eff, dt).mean() - 0.1)
              for dt in (1e-4, 1e-5, 1e-6)]
    assert errors[0] > 0.005  # the formula alone is 7 % off at the deck's dt = 1e-4
    assert errors[1] < errors[0] / 5 and errors[2] < errors[1] / 5


@pytest.mark.parametrize("e_n", [0.1, 0.5, 0.9])
@pytest.mark.parametrize("dt", [5e-5, 1e-4, 2e-4])
def test_time_step_gamma_gives_e_on_phase_average(e_n, dt):
    m_eff = contact.reference_m_eff()
    gamma = contact.gamma_n_for_time_step(e_n, 2e5, m_eff, dt)
    e = contact.restitution_discrete(gamma, 2e5, m_eff, dt)
    assert e.mean() == pytest.approx(e_n, rel=2e-3)
    # it is a small correction of the continuous formula, which it approaches as dt -> 0
    formula = contact.gamma_n_from_restitution(e_n, 2e5, m_eff)
    assert abs(gamma / formula - 1) < 0.05


def test_frozen_partner_is_more_dissipative():
    """A disk hitting the frozen base has m_eff = m, twice the reference pair's."""
    gamma = contact.gamma_n_from_restitution(0.5, 2e5, contact.reference_m_eff())
    e_frozen = contact.restitution(gamma, 2e5, contact.disk_mass())
    beta, omega0 = gamma / 2, math.sqrt(2e5 / contact.disk_mass())
    assert e_frozen == pytest.approx(math.exp(-beta * math.pi / math.sqrt(omega0**2 - beta**2)))
    assert 0.35 < e_frozen < 0.38


def test_contact_time_resolved_by_deck_dt():
    vars_ = contact.contact_vars(0.5, 1e-4)
    t_c = contact.contact_time(vars_["gamma_n"], vars_["k_n"], contact.reference_m_eff())
    assert 40 < t_c / 1e-4 < 50
    assert vars_["k_t"] == pytest.approx(2 / 7 * 2e5)
    assert np.isfinite(list(vars_.values())).all()
