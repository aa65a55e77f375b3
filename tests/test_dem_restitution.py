"""Two-disk head-on collisions run by LAMMPS with the decks' contact model (collide.in includes
contact.in, the file settle.in and chute.in use): the requested e_n comes out within 1 %."""

import numpy as np
import pytest

from lammps_inputs import contact
from lammps_inputs.runner import collide

N_PAIRS = 8
PHASES = (np.arange(N_PAIRS) + 0.5) / N_PAIRS


@pytest.mark.timeout(60)
@pytest.mark.parametrize("e_n", [0.1, 0.5, 0.9])
def test_mobile_pair_restitution_within_one_percent(e_n):
    measured = collide(e_n, "mobile", dt=1e-4, n_pairs=N_PAIRS)
    # phase-averaged over where the contact starts on the step grid, as in a dense flow
    assert measured.mean() == pytest.approx(e_n, rel=0.01)
    # and every single collision is what the Python replay of LAMMPS's integrator predicts
    gamma = contact.contact_vars(e_n, 1e-4)["gamma_n"]
    replay = contact.restitution_discrete(gamma, 2e5, contact.reference_m_eff(), 1e-4, PHASES)
    np.testing.assert_allclose(measured, replay, rtol=1e-6)


@pytest.mark.timeout(60)
@pytest.mark.parametrize("e_n", [0.1, 0.5, 0.9])
def test_frozen_partner_matches_its_own_m_eff(e_n):
    """Against the frozen base m_eff = m: a lower e, which the deck does not guarantee but the
    replay predicts exactly."""
    measured = collide(e_n, "frozen", dt=1e-4, n_pairs=N_PAIRS)
    gamma = contact.contact_vars(e_n, 1e-4)["gamma_n"]
    replay = contact.restitution_discrete(gamma, 2e5, contact.disk_mass(), 1e-4, PHASES)
    np.testing.assert_allclose(measured, replay, rtol=1e-6)
    assert measured.mean() < e_n


@pytest.mark.timeout(60)
def test_uncorrected_formula_misses_e_n_at_deck_time_step():
    """Why the runner corrects gamma_n for dt: the textbook formula is 7 % off at e_n = 0.1."""
    gamma = contact.gamma_n_from_restitution(0.1, 2e5, contact.reference_m_eff())
    measured = collide(0.1, "mobile", dt=1e-4, n_pairs=N_PAIRS, gamma_n=gamma)
    assert measured.mean() < 0.095
