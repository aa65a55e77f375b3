"""Rheology parameter tables: the paper's (Tables I-IV, Fig. 3a) or a fitted file, same schema.

The schema is the ``rheology:`` block of ``continuum/data/paper_values.yaml``: one mapping per
law (``linear``, ``jfp``, ``mk``, ``dilatancy``, ``normal_stress_difference``), each keyed by the
restitution coefficient as text (``"0.5"``). All values are dimensionless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

PAPER_VALUES = Path(__file__).with_name("data") / "paper_values.yaml"

#: parameters each law needs (the keys of the table rows)
LAW_KEYS: dict[str, tuple[str, ...]] = {
    "linear": ("tan_theta_r", "b"),
    "jfp": ("mu_s", "mu_m", "I0"),
    "mk": ("mu_s", "c1", "c2", "I0"),
    "dilatancy": ("phi_max", "a", "alpha"),
    "normal_stress_difference": ("A", "B", "C", "K"),
}


class ParameterError(ValueError):
    """A parameter table is missing, or lacks a law, a restitution coefficient or a key."""


@dataclass(frozen=True)
class ParameterTable:
    """The rheology block of one parameter file (all restitution coefficients)."""

    source: str
    rheology: dict

    def e_n_values(self, law: str) -> list[str]:
        """Restitution coefficients (as text) for which ``law`` has a row."""
        return sorted(k for k in self.rheology.get(law, {}) if _is_number(k))

    def law(self, law: str, e_n: float) -> dict[str, float]:
        """Parameters of ``law`` at restitution coefficient ``e_n``; clear error if absent."""
        if law not in LAW_KEYS:
            raise ParameterError(f"unknown law '{law}'; known laws: {', '.join(LAW_KEYS)}")
        table = self.rheology.get(law)
        if not isinstance(table, dict):
            raise ParameterError(f"{self.source}: rheology.{law} is missing")
        row = None
        for key, value in table.items():
            if _is_number(key) and math.isclose(float(key), float(e_n), abs_tol=1e-12):
                row = value
        if row is None:
            known = ", ".join(self.e_n_values(law)) or "none"
            raise ParameterError(
                f"e_n = {e_n:g}: no rheology.{law} parameters in {self.source} "
                f"(tabulated e_n: {known}); give a fitted parameter file with "
                f"'parameters: PATH'"
            )
        out: dict[str, float] = {}
        for key in LAW_KEYS[law]:
            if key not in row:
                raise ParameterError(
                    f"{self.source}: rheology.{law}.\"{e_n:g}\" lacks parameter '{key}' "
                    f"(needs {', '.join(LAW_KEYS[law])})"
                )
            value = float(row[key])
            if not math.isfinite(value):
                raise ParameterError(f"{self.source}: rheology.{law}.{key} = {value} not finite")
            out[key] = value
        if law == "normal_stress_difference":
            out["I_star"] = float(table.get("I_star", row.get("I_star", 0.1)))
        return out


def _is_number(text: object) -> bool:
    try:
        float(str(text))
    except ValueError:
        return False
    return True


def load_parameters(source: str | Path = "paper") -> ParameterTable:
    """Load ``'paper'`` (the packaged table) or a YAML file with the same ``rheology:`` schema."""
    path = PAPER_VALUES if str(source) == "paper" else Path(source)
    if not path.is_file():
        raise ParameterError(f"parameters: file '{source}' not found (use 'paper' or a path)")
    with path.open() as handle:
        data = yaml.safe_load(handle) or {}
    rheology = data.get("rheology")
    if not isinstance(rheology, dict):
        raise ParameterError(f"parameters: {path} has no 'rheology:' mapping")
    return ParameterTable(source=str(path), rheology=rheology)
