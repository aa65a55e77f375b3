"""``dem.t_final: auto`` in the DEM rules (workflow/rules/dem.smk): where each case's run plan
lives, the options that make it (``python -m continuum predict-steady``) and the chute runner's
time flags, fixed or read from the plan. Checked beforehand by config_checks.check_dem_times.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

from continuum.scene import load_scene


def is_auto(dem: Mapping) -> bool:
    """Whether each case's t_final comes from its predicted time to steady state."""
    return dem["t_final"] == "auto"


def _plan_job(checkpoints, wildcards):
    """The finished dem_t_final checkpoint job of the chute case of ``wildcards``."""
    return checkpoints.dem_t_final.get(en=wildcards.en, size=wildcards.size,
                                       theta=wildcards.theta)


def plan_inputs(dem: Mapping, checkpoints) -> Callable[[object], list[str]]:
    """The chute rule's plan input: nothing (a fixed t_final), or (auto) a function giving
    the case's run plan from the dem_t_final checkpoint.

    Asking the checkpoint here, not only in :func:`t_final_param`, is what keeps a finished
    grid finished: an input that depends on a checkpoint makes Snakemake skip its params
    check in the first pass of the DAG, where the plan's flags are still unknown. Otherwise
    that pass sees a changed t_final, marks every job downstream of the chute as having
    updated input, and keeps that mark after the second pass has found the chute up to date
    (every invocation reran those jobs)."""
    if not is_auto(dem):
        return lambda wildcards: []

    def plan(wildcards) -> list[str]:
        job = _plan_job(checkpoints, wildcards)
        return [job.output.args, job.output.plan]

    return plan


def report_times_text(dem: Mapping, fmt: Callable[[object], str]) -> str:
    """The config's report times as the runner's option value ('auto': from each plan)."""
    times = dem["report_times"]
    return times if times == "auto" else ",".join(fmt(t) for t in times)


def t_final_param(dem: Mapping, checkpoints) -> object:
    """The chute rule's ``t_final`` param: the config's number, or (auto) a function giving
    the case's plan, the runner's time flags read from the dem_t_final checkpoint's output (so
    the flags, not the plan file's time stamp, decide whether the case reruns)."""
    if not is_auto(dem):
        return dem["t_final"]

    def plan_flags(wildcards) -> str:
        return Path(_plan_job(checkpoints, wildcards).output.args).read_text().strip()

    return plan_flags


def chute_time_flags(dem: Mapping) -> str:
    """The chute rule's time flags: the config's, or (auto) the plan's runner arguments."""
    if is_auto(dem):
        return "{params.t_final}"
    return "--t-final {params.t_final} --report-times {params.report_times}"


def _same(a: object, b: object) -> bool:
    return abs(float(a) - float(b)) < 1e-9


def case_cap(dem: Mapping, e_n: object, theta: object) -> object:
    """The longest run of case (e_n, theta): its entry's ``t_final_cap`` where the entry of
    ``dem.cases`` that holds it sets one (a steep case that needs longer than the rest),
    else ``dem.t_final_cap``. Two entries giving one case two caps are refused beforehand
    (config_checks.check_dem_times)."""
    for case in dem["cases"]:
        if "t_final_cap" in case and _same(case["e_n"], e_n) \
                and any(_same(a, theta) for a in case["angles"]):
            return case["t_final_cap"]
    return dem["t_final_cap"]


def largest_cap(dem: Mapping) -> object:
    """The longest any case of the grid may run (what one SLURM request must cover)."""
    caps = [dem["t_final_cap"], *(c["t_final_cap"] for c in dem["cases"] if "t_final_cap" in c)]
    return max(caps, key=float)


def predict_settings(dem: Mapping, knobs: Mapping[str, str], wildcards=None) -> str:
    """dem.t_final_* and dem.report_fractions, with the chute deck's grids, as the options
    of ``python -m continuum predict-steady`` for the case of ``wildcards`` (its cap:
    :func:`case_cap`; without wildcards, dem.t_final_cap)."""
    if not is_auto(dem):
        return ""
    cap = dem["t_final_cap"] if wildcards is None else \
        case_cap(dem, wildcards.en, wildcards.theta)
    fractions = ",".join(f"{float(f):g}" for f in dem["report_fractions"])
    return (f"--factor {dem['t_final_factor']} --t-min {dem['t_final_min']}"
            f" --cap {cap} --fractions {fractions} --n-snap {knobs['n_snap']}"
            f" --snap-dt {knobs['snap_dt']} --series-dt {knobs['series_dt']}")


def planned_runs(dem: Mapping, h_min: float, knobs: Mapping[str, str],
                 scene: str = "config/scenes/mk_n1.yaml") -> dict[tuple[float, float], float]:
    """``{(e_n, angle): t_final}`` the auto plans give for a bed of height ``h_min`` (before
    any bed exists: the settled heights are measured later; small bed ~25.5): the cost of a
    ``t_final: auto`` grid (a fixed t_final: the same value for every case)."""
    cases = [(float(c["e_n"]), float(a)) for c in dem["cases"] for a in c["angles"]]
    if not is_auto(dem):
        return {case: float(dem["t_final"]) for case in cases}
    from continuum.time_to_steady import (  # lazy: the solver, only with dem.t_final: auto
        plan_run,
        predict_time_to_steady,
    )

    runs = {}
    for e_n, angle in cases:
        twin = load_scene(scene, [("angle", angle), ("e_n", e_n), ("parameters", "paper"),
                                  ("effects.slip", "none"), ("bed.h_min", h_min),
                                  ("outputs.progress", False)])
        plan = plan_run(predict_time_to_steady(twin).t_steady, float(dem["t_final_factor"]),
                        float(dem["t_final_min"]), float(case_cap(dem, e_n, angle)),
                        dem["report_fractions"], int(float(knobs["n_snap"])),
                        float(knobs["snap_dt"]), float(knobs["series_dt"]))
        runs[(e_n, angle)] = plan.t_final
    return runs
