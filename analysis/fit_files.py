"""A rheology fit file (``python -m analysis fit``, the workflow's fit.yaml) and the paper's
table, which has its schema (``rheology:`` / ``uncertainty:`` per law and e_n; the fit adds
``fit_info``): one record type and one reader, which every consumer uses (the figures, the
comparison scenes and bands, the tables against the paper, the report).

Each law's parameters are checked where a scene uses them (``continuum.parameters``); here
the file itself is checked: it exists, is a YAML mapping with a ``rheology:`` mapping, its
``fit_info`` is a mapping whose ``e_n`` is a number, and (when the caller knows it) that
e_n is the case's. A problem is a ValueError or FileNotFoundError naming the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from chuteflow.paper import PAPER_VALUES
from chuteflow.readers import first_number, read_yaml_checked


@dataclass(frozen=True)
class FitFile:
    """One fit file (or the paper's table) read back."""

    path: str
    data: dict

    @property
    def name(self) -> str:
        """The file's name (how figures and tables cite it)."""
        return Path(self.path).name

    @property
    def rheology(self) -> dict:
        return self.data["rheology"]

    @property
    def uncertainty(self) -> dict:
        return self.data.get("uncertainty") or {}

    @property
    def fit_info(self) -> dict:
        return self.data.get("fit_info") or {}

    @property
    def e_n(self) -> float | None:
        """``fit_info.e_n`` (None for the paper's table, which holds every e_n)."""
        return first_number(self.fit_info, ("e_n",), f"{self.path}: fit_info")

    def require_e_n(self, e_n: float, where: str = "the case") -> None:
        """Refuse a fit of another e_n than ``where``'s (a file without one passes)."""
        if self.e_n is not None and not math.isclose(self.e_n, e_n, abs_tol=1e-9):
            raise ValueError(f"{self.path}: fit_info.e_n = {self.e_n:g} but {where} has "
                             f"e_n = {e_n:g}")

    def skipped(self, law: str) -> str | None:
        """Why the fit left ``law`` out (``fit_info.<law>.skipped``), or None."""
        entry = self.fit_info.get(law)
        return entry.get("skipped") if isinstance(entry, dict) else None


def read_fit(path: str | Path, e_n: float | None = None, *, need_e_n: bool = False,
             where: str = "the case") -> FitFile:
    """The fit file at ``path``, checked; with ``e_n``, its ``fit_info.e_n`` must be that of
    ``where`` (a file without one passes unless ``need_e_n``)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: fit file not found")
    data = read_yaml_checked(path, "fit file")
    if not isinstance(data.get("rheology"), dict):
        raise ValueError(f"{path}: no 'rheology:' mapping (schema of paper_values.yaml)")
    if not isinstance(data.get("fit_info") or {}, dict):
        raise ValueError(f"{path}: fit_info must be a mapping")
    fit = FitFile(str(path), data)
    if need_e_n and fit.e_n is None:
        raise ValueError(f"{path}: no fit_info.e_n (not a file of `python -m analysis fit`)")
    if e_n is not None:
        fit.require_e_n(e_n, where)
    return fit


def read_paper() -> FitFile:
    """The paper's table (``chuteflow/data/paper_values.yaml``) in the fit file's record."""
    return read_fit(PAPER_VALUES)
