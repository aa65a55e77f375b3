"""Cluster resources: each job's runtime (minutes) and memory (MB) from workflow/lib/cost.py.

The same cost model prints the grid's core-hours (workflow/scripts/grid_cost.py). LAMMPS runs
one rank per case (two cases side by side: 2.1x one case; one case on two ranks: 1.04x), so
the DEM rules ask for one thread. The sub-second jobs run on the submitting host (localrules)
instead of queueing one SLURM job each; so do the paper's figures, whose rules (one per entry
of workflow/lib/paper_figures.py) say so themselves (``localrule: True``).
"""

import cost  # workflow/lib, on sys.path (common.smk)


def settle_cost(wildcards):
    return cost.settle(wildcards.size)


def chute_cost(wildcards):
    return cost.chute_for(config["dem"], wildcards)


def analysis_cost(wildcards):
    return cost.analysis_for(config["dem"])


def runtime_of(job_cost):
    """A rule's ``runtime`` resource: the request of ``job_cost(wildcards)``, in minutes."""
    return lambda wildcards: job_cost(wildcards).runtime_min


def mem_of(job_cost):
    """A rule's ``mem_mb`` resource: the request of ``job_cost(wildcards)``, in MB."""
    return lambda wildcards: job_cost(wildcards).mem_request_mb


localrules:
    all,
    analysis_ensemble,
    analysis_rheometer,
    analysis_points,
    analysis_locality,
    analysis_locality_figure,
    analysis_fit,
    analysis_case_figure,
    analysis_rheology_figure,
    compare_scene,
    compare_continuum,
    compare_band,
    compare_figure,
    continuum_run,
    continuum_figure,
    report_config,
    report_fit_table,
    report_comparison_table,
    report_front_page,
    dem_t_final,
    paper_comparison_table,
    paper_fit_forecast,
    paper_steady_bulk_figure,
    movie_render,


def movie_cost(wildcards):
    return cost.chute(wildcards.size, movie_plan()["t_final"])


def rheometer_cost(wildcards):
    section = config.get("rheometer", {})
    return cost.rheometer(wildcards.rsize, float(wildcards.inertial),
                          float(wildcards.pressure), section.get("strain"),
                          section.get("t_min"))
