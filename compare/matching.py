"""Which cases a paper figure shows: the paper's angles against what the config has, and the
note each figure prints for what is missing (a figure never fails on a missing case)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol, TypeVar

from compare.plots import MATCH_TOL


class Case(Protocol):
    theta: float
    e_n: float


C = TypeVar("C", bound=Case)


def same(a: float, b: float) -> bool:
    return math.isclose(a, b, abs_tol=MATCH_TOL)


def angles_text(angles: Sequence[float]) -> str:
    return ", ".join(f"{a:g}" for a in angles)


def sorted_cases(cases: Sequence[C] | None) -> list[C]:
    return sorted(cases or [], key=lambda c: (c.e_n, c.theta))


def partners(case: Case, runs: Sequence[C] | None) -> list[C]:
    """The runs of ``runs`` at the angle and e_n of ``case``."""
    return [r for r in runs or [] if same(r.theta, case.theta) and same(r.e_n, case.e_n)]


def stand_in(cases: Sequence[C] | None, wanted: float) -> tuple[C | None, str]:
    """The case nearest to the paper's angle ``wanted`` and a note when it is not that angle
    ('' if it is; 'not in this config' if there is no case at all)."""
    if not cases:
        return None, f"{wanted:g} deg: no case in this config"
    best = min(cases, key=lambda c: (abs(c.theta - wanted), c.theta))
    if same(best.theta, wanted):
        return best, ""
    return best, f"{wanted:g} deg not in this config: nearest {best.theta:g} deg shown"


def missing_angles(cases: Sequence[Case] | None, wanted: Sequence[float]) -> list[float]:
    """The paper's angles no case has."""
    have = [c.theta for c in cases or []]
    return [a for a in wanted if not any(same(a, h) for h in have)]


def missing_note(what: str, cases: Sequence[Case] | None, wanted: Sequence[float]) -> str:
    """'<what>: paper's x, y deg not in this config' (or '' when every angle is there)."""
    missing = missing_angles(cases, wanted)
    if not missing:
        return ""
    return f"{what}: the paper's {angles_text(missing)} deg not in this config"
