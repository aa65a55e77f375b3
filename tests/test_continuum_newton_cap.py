"""Step-size control after Newton failures (stepping.Integrator.run)."""

from __future__ import annotations

from continuum.accuracy import study_scene
from continuum.stepping import Integrator


def test_repeated_newton_failures_near_yield_do_not_cycle():
    """24 deg with base slip at rtol 1e-5: without the cap, 9261 of 9397 steps were rejected
    (Newton failing at the same dt after every regrowth); with it, a few dozen."""
    result = Integrator(study_scene("gentle", 50, 1e-5, atol=1e-7)).run()
    assert result.steady
    assert result.steps < 1000 and result.rejected < 200
