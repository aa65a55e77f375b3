"""The cheapest measured settings that reach a target error (the accuracy study's ``choose``).

Reads accuracy tables (``results/accuracy/*.csv``): every row is one measured setting with its
relative errors (``error_v_avg``, ``error_I_bulk``) and its cost (``wall_s`` for the continuum,
``core_s`` for DEM). Only measured points are offered, nothing is interpolated: the answer is
the cheapest row whose error is <= the target and whose cost is <= the budget, per table
and scene, or a sentence saying that no measured setting reaches it (and the best there is).
"""

from __future__ import annotations

import math
from pathlib import Path

from chuteflow.readers import read_csv_checked

#: columns that are results, not settings (everything else in a row is printed as a setting)
RESULT_COLUMNS = {"wall_s", "core_s", "error_v_avg", "error_I_bulk", "error_phi",
                  "error_frequency", "steps", "pareto", "default", "noise_v_avg",
                  "noise_I_bulk", "angle", "e_n", "finest", "phi_bulk", "I_bulk", "v_avg",
                  "frequency", "reference"}


def cost_column(columns) -> str:
    for name in ("wall_s", "core_s"):
        if name in columns:
            return name
    raise ValueError("not an accuracy table: no wall_s or core_s column")


def cheapest(rows: list[dict], target: float, quantity: str, budget: float,
             cost: str) -> tuple[dict | None, dict | None]:
    """(cheapest row with error <= target and cost <= budget, most accurate row in budget)."""
    key = f"error_{quantity}"
    usable = [r for r in rows if math.isfinite(float(r[key])) and float(r[cost]) <= budget]
    hits = [r for r in usable if float(r[key]) <= target]
    best = min(hits, key=lambda r: float(r[cost])) if hits else None
    closest = min(usable, key=lambda r: float(r[key])) if usable else None
    return best, closest


def _settings(row: dict) -> str:
    return ", ".join(f"{k} = {row[k]}" for k in row if k not in RESULT_COLUMNS and k != "scene")


def choose_cli(paths, target: float, quantity: str = "v_avg", budget: float = math.inf,
               scene: str | None = None) -> str:
    """The text the CLI prints: one line per (table, scene)."""
    if not target > 0:
        raise ValueError(f"--target {target:g}: must be > 0 (a relative error)")
    lines = []
    for path in paths:
        frame = read_csv_checked(path)
        cost = cost_column(frame.columns)
        if f"error_{quantity}" not in frame.columns:
            raise ValueError(f"{path}: no error_{quantity} column")
        for name, group in frame.groupby("scene", sort=False):
            if scene is not None and name != scene:
                continue
            rows = group.to_dict("records")
            best, closest = cheapest(rows, target, quantity, budget, cost)
            unit = "s wall" if cost == "wall_s" else "core-s"
            where = f"{Path(path).name} [{name}]"
            if best is not None:
                lines.append(f"{where}: {_settings(best)} -> error_{quantity} "
                             f"{best[f'error_{quantity}']:.2e} for {best[cost]:.3g} {unit}")
            elif closest is not None:
                lines.append(f"{where}: no measured setting reaches {target:g} within "
                             f"{budget:g} {unit}; the most accurate is {_settings(closest)} "
                             f"(error {closest[f'error_{quantity}']:.2e}, "
                             f"{closest[cost]:.3g} {unit})")
            else:
                lines.append(f"{where}: no measured setting within {budget:g} {unit}")
    if not lines:
        raise ValueError(f"no rows{' for scene ' + scene if scene else ''} in the tables")
    return "\n".join(lines)
