"""Rheology parameter tables: the paper's (Tables I-IV, Fig. 3a) or a fitted file, same schema.

The schema is the ``rheology:`` block of ``chuteflow/data/paper_values.yaml``: one mapping per
law (``linear``, ``jfp``, ``mk``, ``dilatancy``, ``normal_stress_difference``), each keyed by the
restitution coefficient as text (``"0.5"``). All values are dimensionless.

Every row a scene uses is checked when the scene is loaded, before any work: each parameter is
a finite number inside its law's domain (the law registry, ``continuum.laws``, which
``analysis fit`` keeps too: a friction law that yields and grows from I = 0, a solids fraction
in (0, 1], an N1 law whose pressure stays positive and reaches f = 2 at finite I); an error
names the file and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from chuteflow.paper import PAPER_VALUES

from .laws import LawDomainError, get_law
from .yaml_files import read_mapping


class ParameterError(ValueError):
    """A parameter table is missing, or lacks a law, a restitution coefficient or a key."""


@dataclass(frozen=True)
class ParameterTable:
    """The rheology block of one parameter file (all restitution coefficients)."""

    source: str
    rheology: dict

    def e_n_values(self, law: str) -> list[str]:
        """Restitution coefficients (as text) for which ``law`` has a row."""
        table = self.rheology.get(law)
        return sorted(str(k) for k in table if _is_number(k)) if isinstance(table, dict) else []

    def law(self, law: str, e_n: float) -> dict[str, float]:
        """Parameters of ``law`` at restitution coefficient ``e_n``; clear error if absent."""
        try:
            entry = get_law(law)
        except ValueError as err:
            raise ParameterError(str(err)) from None
        table = self.rheology.get(law)
        if table is None:
            raise ParameterError(f"{self.source}: rheology.{law} is missing")
        if not isinstance(table, dict):
            raise ParameterError(f"{self.source}: rheology.{law} must be a mapping of e_n to "
                                 f"parameters, got a {type(table).__name__}")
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
        where = f"{self.source}: rheology.{law}.\"{e_n:g}\""
        needs = ", ".join(entry.parameters)
        if not isinstance(row, dict):
            raise ParameterError(f"{where} must be a mapping of {needs}")
        out: dict[str, float] = {}
        for key in entry.parameters:
            if key not in row:
                raise ParameterError(f"{where} lacks parameter '{key}' (needs {needs})")
            out[key] = _number(row[key], f"{where}.{key}")
        for key, default in entry.optional.items():  # given for the law or for the row
            out[key] = _number(table.get(key, row.get(key, default)),
                               f"{self.source}: rheology.{law}.{key}")
        try:
            entry.check_domain(out)
        except LawDomainError as err:
            raise ParameterError(f"{where}.{err}" if err.key else f"{where}: {err}") from None
        return out


def _number(value: object, where: str) -> float:
    """A finite number (not a boolean; text only as YAML 1.1 leaves ``1e-3``); names ``where``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParameterError(f"{where} = {value!r}: expected a number")
    try:
        out = float(value)
    except ValueError:
        raise ParameterError(f"{where} = {value!r}: expected a number") from None
    if not math.isfinite(out):
        raise ParameterError(f"{where} = {value!r}: must be finite")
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
    if not path.exists():
        raise ParameterError(f"parameters: file '{source}' not found (use 'paper' or a path)")
    data = read_mapping(path, "parameters: file", ParameterError)
    rheology = data.get("rheology")
    if not isinstance(rheology, dict):
        raise ParameterError(f"parameters: {path} has no 'rheology:' mapping")
    return ParameterTable(source=str(path), rheology=rheology)
