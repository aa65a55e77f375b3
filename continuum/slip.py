"""Base slip velocity v(0, t) = v_slip(t) (BC 2, Eq. 18c): none, exponential fit or a series."""

from __future__ import annotations

import math

import numpy as np

from .scene import Slip


def slip_velocity(slip: Slip, t: float) -> float:
    """v_slip(t): 0; v_ss (1 - exp(-t / t_s)); or the series linearly interpolated (held after)."""
    if slip.kind == "none":
        return 0.0
    if slip.kind == "exponential":
        return slip.v_ss * -math.expm1(-t / slip.t_s)
    if slip.kind == "series":
        return float(np.interp(t, slip.t, slip.v))
    raise ValueError(f"unknown slip kind '{slip.kind}'")


def steady_slip_velocity(slip: Slip) -> float:
    """The slip velocity as t -> infinity (v_ss, or the last value of the series)."""
    if slip.kind == "exponential":
        return slip.v_ss
    if slip.kind == "series":
        return slip.v[-1]
    return 0.0
