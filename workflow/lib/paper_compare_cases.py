"""Which of the config's cases each DEM-against-continuum paper figure (Figs. 5-15) reads.

A figure asks for the paper's angles, either each one (the config's nearest angle stands in
for one it lacks) or a range (every config angle inside it). Angles are canonical wildcard
text ('%g'), as the rules' paths spell them.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence


def fmt(value) -> str:
    return f"{float(value):g}"


def nearest(available: Iterable[str], wanted: Sequence[float]) -> list[str]:
    """For each wanted angle the nearest available one (the smaller on a tie), sorted,
    without repeats; [] if nothing is available."""
    have = sorted({fmt(a) for a in available}, key=float)
    if not have:
        return []
    chosen = {min(have, key=lambda a: (abs(float(a) - w), float(a))) for w in wanted}
    return sorted(chosen, key=float)


def in_range(available: Iterable[str], low: float, high: float) -> list[str]:
    """The available angles in [low, high], sorted."""
    return sorted({fmt(a) for a in available if low - 1e-9 <= float(a) <= high + 1e-9},
                  key=float)


def pick(available: Iterable[str], spec: dict) -> list[str]:
    """The angles of a figure's spec: ``nearest`` (a list of paper angles) and/or ``range``
    ([low, high]); both given: the union."""
    available = list(available)
    chosen = set(nearest(available, spec.get("nearest", ())))
    if "range" in spec:
        chosen.update(in_range(available, *spec["range"]))
    return sorted(chosen, key=float)


def exact(available: Iterable[str], wanted: Sequence[float]) -> list[str]:
    """The wanted angles the config has (continuum-only figures: no stand-ins)."""
    have = {fmt(a) for a in available}
    return sorted({fmt(w) for w in wanted} & have, key=float)
