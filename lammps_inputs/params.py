"""Scene sizes, deck knobs and the checks every input passes before LAMMPS starts.

A bad value raises :class:`DeckInputError` naming the key and its allowed range.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

from .lmp import DECK_DIR

#: Bed sizes made from the same decks (L: periodic length, n_flow: flowing disks, in d).
#: ``paper``: Sec. II (h ~ 50 d); ``small``: the default workflow's bed (h ~ 25 d);
#: ``tiny``: the tests' bed (h ~ 10 d).
SIZES: dict[str, dict[str, int]] = {
    "paper": {"L": 40, "n_flow": 2000},
    "small": {"L": 20, "n_flow": 500},
    "tiny": {"L": 10, "n_flow": 100},
}

#: Knobs that must be > 0 (sizes, times, thresholds, stiffness).
POSITIVE = {
    "L", "n_flow", "d_base", "dt", "ke_settle", "check_every", "t_settle_max", "thermo_every",
    "t_final", "n_snap", "snap_dt", "series_dt", "chunk_dy", "chunk_ymax", "density_ymax", "k_n",
    "k_t",
}
#: Knobs that must be >= 0.
NON_NEGATIVE = {"gap", "v_init", "t_settle_min", "gamma_t", "friction", "poly"}
#: Knobs that must be whole numbers.
INTEGER = {"n_flow", "n_snap", "seed", "stress", "chunks", "outputs", "density_series"}
#: Switches: 0 or 1 (the decks test ``== 1`` or ``== 0``).
FLAGS = {"stress", "chunks", "outputs", "density_series"}
#: LAMMPS's Marsaglia generator takes seeds 1 ... 900000000 (random_mars.cpp).
SEED_MAX = 900_000_000
#: Contact knobs: fixed by the bed (settle), derived (gamma_n) or set by flags.
CONTACT = ("k_n", "k_t", "gamma_n", "gamma_t", "friction")
#: Knobs the runner sets itself from its own arguments.
RUNNER_OWNED = {"deckdir", "out", "bed", "gamma_n", "report_times", "theta", "t_final",
                "stress", "chunks", "seed"}

_INDEX_VAR = re.compile(r"^\s*variable\s+(\w+)\s+index\s+(.*?)\s*(#.*)?$")
#: A number as LAMMPS reads one (Python's float() also takes "1_0", "nan" or other scripts' digits).
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


class DeckInputError(ValueError):
    """An input value outside its allowed range, caught before LAMMPS starts."""


def deck_knobs(deck: str) -> dict[str, str]:
    """The ``variable NAME index DEFAULT`` knobs of ``deck`` (relative to this folder, e.g.
    ``chute.in`` or ``liggghts/chute.in``) and every deck it includes (relative to its own)."""
    knobs: dict[str, str] = {}
    text = (DECK_DIR / deck).read_text()
    for line in text.splitlines():
        if m := _INDEX_VAR.match(line):
            knobs.setdefault(m.group(1), m.group(2))
        for inc in re.findall(r"include\s+\$\{deckdir\}/([\w./]+)", line):
            for name, default in deck_knobs(str(Path(deck).parent / inc)).items():
                knobs.setdefault(name, default)
    return knobs


def _number(key: str, value: object) -> float:
    if isinstance(value, str) and not _NUMBER.fullmatch(value.strip()):
        raise DeckInputError(f"{key} = {value!r} is not a number")
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise DeckInputError(f"{key} = {value!r} is not a number") from None
    if not math.isfinite(number):
        raise DeckInputError(f"{key} = {value!r} must be finite")
    return number


def check_value(key: str, value: object) -> float:
    """Check one numeric knob against its range; return it as a float."""
    number = _number(key, value)
    if key in POSITIVE and number <= 0:
        raise DeckInputError(f"{key} = {value} must be > 0")
    if key in NON_NEGATIVE and number < 0:
        raise DeckInputError(f"{key} = {value} must be >= 0")
    if key in INTEGER and number != int(number):
        raise DeckInputError(f"{key} = {value} must be a whole number")
    if key in FLAGS and number not in (0, 1):
        raise DeckInputError(f"{key} = {value} must be 0 or 1")
    if key == "seed" and not 1 <= number <= SEED_MAX:
        raise DeckInputError(f"seed = {value} must be a whole number in [1, {SEED_MAX}]")
    if key == "poly" and not number < 0.5:
        raise DeckInputError(f"poly = {value} must be in [0, 0.5)")
    return number


def check_e_n(e_n: object) -> float:
    """Normal restitution coefficient, allowed range (0, 1]."""
    value = _number("e_n", e_n)
    if not 0.0 < value <= 1.0:
        raise DeckInputError(f"e_n = {e_n} is outside the allowed range (0, 1]")
    return value


def check_theta(theta: object) -> float:
    """Inclination in degrees, allowed range (0, 90)."""
    value = _number("theta", theta)
    if not 0.0 < value < 90.0:
        raise DeckInputError(f"theta = {theta} is outside the allowed range (0, 90) degrees")
    return value


def check_size(size: str) -> dict[str, int]:
    if size not in SIZES:
        raise DeckInputError(f"size = {size!r} is not one of {', '.join(SIZES)}")
    return dict(SIZES[size])


def check_overrides(deck: str, overrides: Mapping[str, object]) -> dict[str, str]:
    """Check ``--var`` settings: a known knob of ``deck``, not set by the runner, in range."""
    knobs = deck_knobs(deck)
    checked: dict[str, str] = {}
    for key, value in overrides.items():
        if key in RUNNER_OWNED:
            raise DeckInputError(f"--var {key}=...: {key} is set by the runner (use its option)")
        if key not in knobs:
            raise DeckInputError(
                f"--var {key}=...: {deck} has no knob '{key}'; knobs: {', '.join(sorted(knobs))}"
            )
        number = check_value(key, value)
        # as LAMMPS will read it: no surrounding blanks, whole numbers without exponent
        checked[key] = str(int(number)) if key in INTEGER else str(value).strip()
    return checked


def is_multiple(value: float, unit: float, rel: float = 1e-9) -> bool:
    """Whether ``value`` is a whole multiple of ``unit`` (to rounding)."""
    ratio = value / unit
    return abs(ratio - round(ratio)) <= rel * max(1.0, abs(ratio))


def format_time(t: float) -> str:
    """The report-time spelling used in file names (``%g``, e.g. 100 -> '100', 5.9 -> '5.9')."""
    text = f"{t:g}"
    return text if float(text) == t else repr(t)


def check_report_times(report_times: Iterable[object], t_final: float, n_snap: int,
                       snap_dt: float, dt: float) -> list[float]:
    """Report times: increasing, each window (n_snap snapshots snap_dt apart, ending at T)
    inside [0, t_final] and after the previous one, on the snapshot grid."""
    times = [_number("report_times", t) for t in report_times]
    window = (n_snap - 1) * snap_dt
    if not times:
        raise DeckInputError("report_times is empty: give at least one time")
    if not is_multiple(snap_dt, dt):
        raise DeckInputError(f"snap_dt = {snap_dt} must be a whole multiple of dt = {dt}")
    previous = -math.inf
    for t in times:
        if t > t_final * (1 + 1e-12):
            raise DeckInputError(f"report time {t:g} is beyond t_final = {t_final:g}: "
                                 f"allowed range [{window:g}, {t_final:g}]")
        if t < window * (1 - 1e-12):
            raise DeckInputError(
                f"report time {t:g} is earlier than the start of its window: each window holds "
                f"{n_snap} snapshots {snap_dt:g} apart ending at T, so T must be >= {window:g}"
            )
        if not is_multiple(t, snap_dt):
            raise DeckInputError(f"report time {t:g} must be a multiple of snap_dt = {snap_dt:g}")
        if t - window < previous - 1e-9 * max(1.0, t):
            raise DeckInputError(
                f"report times must increase and their windows ({window:g} long) must not overlap:"
                f" {t:g} comes {t - previous:g} after {previous:g}"
            )
        previous = t
    return times


def check_path(path: Path, key: str) -> Path:
    """LAMMPS splits variables on whitespace: refuse paths that contain it."""
    if any(c.isspace() for c in str(path)):
        raise DeckInputError(f"{key} = {str(path)!r}: LAMMPS cannot take paths with whitespace")
    return path
