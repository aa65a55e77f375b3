"""Which of the config's cases the paper's DEM figures take (the ``dem`` family of
paper_figures.py, drawn by workflow/rules/paper_dem.smk).

The paper's Figs. 3, 4, 16-21 are of e_n = 0.5: those figures take the config's e_n = 0.5
cases; a single snapshot the nearest angle. Cases are the (e_n, angle) wildcard texts of
common.smk's dem_cases(); a figure whose cases the config lacks still runs (its input list is
then empty and its flag left out: :func:`flag`) and says so on the figure.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from types import SimpleNamespace

#: the restitution coefficient of the paper's DEM figures 3, 4, 16-21
PAPER_E_N = "0.5"


def by_angle(cases: Iterable[tuple[str, str]], e_n: str | None = None) -> list[tuple[str, str]]:
    """The distinct (e_n, angle) cases (of one e_n), ordered by e_n and angle as numbers."""
    chosen = {(e, a) for e, a in cases if e_n is None or e == e_n}
    return sorted(chosen, key=lambda c: (float(c[0]), float(c[1])))


def analysis_files(cases: Iterable[tuple[str, str]], size: str, name: str,
                   e_n: str | None = None, root: str = "results") -> list[str]:
    """Analysis table ``name`` of every case (of one e_n), under the results folder ``root``."""
    return [f"{root}/analysis/en{e}/{size}/theta{a}/{name}" for e, a in by_angle(cases, e_n)]


def nearest_case(cases: Iterable[tuple[str, str]], size: str, theta: float,
                 e_n: str = PAPER_E_N, root: str = "results") -> str:
    """The DEM case folder standing for the paper's (e_n, theta): the nearest angle of that
    e_n (ties: the steeper), or of any e_n if the config has none of that e_n."""
    cases = list(cases)
    pool = by_angle(cases, e_n) or by_angle(cases)
    if not pool:
        raise ValueError("the config has no DEM case (dem.cases is empty)")
    e, a = min(pool, key=lambda c: (abs(float(c[1]) - theta), -float(c[1])))
    return f"{root}/dem/en{e}/{size}/theta{a}"


def bed(cases: Iterable[tuple[str, str]], size: str, e_n: str = PAPER_E_N,
        root: str = "results") -> list[str]:
    """The settled bed of e_n (t = 0 of its runs, h_min of Fig. 18); none without cases."""
    return [f"{root}/dem/en{e_n}/{size}/bed"] if by_angle(cases, e_n) else []


def bed_of(case_folder: str) -> str:
    """The settled bed a DEM case folder was tilted from (its sibling ``bed``)."""
    return case_folder.rsplit("/", 1)[0] + "/bed"


def fit(cases: Iterable[tuple[str, str]], size: str, fit_file: Callable[[str, str], str],
        e_n: str = PAPER_E_N) -> list[str]:
    """This workflow's rheology fit of e_n (its linear law, Fig. 3a); none without cases."""
    return [fit_file(e_n, size)] if by_angle(cases, e_n) else []


def scene_runs(runs: Iterable[tuple[str, str, str]], scene: str, name: str,
               e_n: str = PAPER_E_N, root: str = "results") -> list[str]:
    """File ``name`` of every continuum run (scene, e_n, angle) of ``scene`` and e_n, by angle."""
    chosen = sorted({r for r in runs if r[0] == scene and r[1] == e_n},
                    key=lambda r: float(r[2]))
    return [f"{root}/continuum/{s}/en{e}/theta{a}/{name}" for s, e, a in chosen]


def linear_runs(runs: Iterable[tuple[str, str, str]], name: str,
                e_n: str = PAPER_E_N, root: str = "results") -> list[str]:
    """File ``name`` of every continuum run of the linear scene of e_n (Fig. 4)."""
    return scene_runs(runs, "linear", name, e_n, root)


def wildcards(**values: str) -> SimpleNamespace:
    """Wildcards for an input function of common.smk called outside a rule."""
    return SimpleNamespace(**values)


def flag(option: str, files: Iterable[object]) -> str:
    """``option file...``, or nothing at all for no files."""
    names = [str(f) for f in files]
    return f"{option} {' '.join(names)}" if names else ""
