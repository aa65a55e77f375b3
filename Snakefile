"""Unsteady granular chute flows: DEM, analysis and continuum, one DAG.

Thin by design: config validation, the rule files, and `rule all`.
"""

from snakemake.utils import min_version, validate

min_version("8.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/cluster.smk"
include: "workflow/rules/dem.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/continuum.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/report_common.smk"
include: "workflow/rules/report.smk"


report: "workflow/report/workflow.rst"


rule all:
    input:
        dem_targets(),
        continuum_targets(),
        report_targets(),
