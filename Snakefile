"""Unsteady granular chute flows: DEM, analysis and continuum, one DAG.

Thin by design: the config checks (all before any job starts), the rule files, `rule all`.
"""

from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"


check_config()


include: "workflow/rules/cluster.smk"
include: "workflow/rules/dem.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/rheometer.smk"
include: "workflow/rules/movie.smk"
include: "workflow/rules/continuum.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/paper_dem.smk"
include: "workflow/rules/paper_compare.smk"
include: "workflow/rules/paper_tables.smk"
include: "workflow/rules/report_common.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/accuracy.smk"


report: "workflow/report/workflow.rst"


rule all:
    input:
        dem_targets(),
        continuum_targets(),
        figure_targets(),
        report_targets(),


short_banners()


onsuccess:
    report_unfitted()
    report_where()
