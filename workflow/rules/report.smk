"""The report's tables: each rheology fit beside the paper's values, and the run's config.

After a run, `snakemake --report report.html` collects them with every figure and its caption
(workflow/report/*.rst) into one HTML file. Its targets: report_targets (report_common.smk).
"""

import json


rule report_config:
    input:
        code=code_inputs("analysis"),
    output:
        report(
            results_path("report/config.html"),
            caption="../report/config.rst",
            category="Configuration",
        ),
    params:
        code=code_digest("analysis"),
        config=json.dumps(config, sort_keys=True),
        sources=" ".join(str(f) for f in workflow.configfiles),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/report/config.log"),
    shell:
        "python -m analysis.report_tables config --json {params.config:q}"
        " --source {params.sources} --out {output} 2> {log}"


rule report_fit_table:
    input:
        fit=results_path("analysis/en{en}/{size}/fit.yaml"),
        code=code_inputs("analysis"),
    output:
        report(
            results_path("report/fit_en{en}_{size}.html"),
            caption="../report/fit_table.rst",
            category="Rheology fits",
            labels={"e_n": "{en}", "bed": "{size}"},
        ),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/report/fit_en{en}_{size}.log"),
    shell:
        "python -m analysis.report_tables fit {input.fit} --out {output} 2> {log}"


# The comparison with the paper (its CSV: workflow/rules/paper_tables.smk).
rule report_comparison_table:
    input:
        table=results_path("paper/comparison.csv"),
        code=code_inputs("reproduce"),
    output:
        report(
            results_path("report/comparison.html"),
            caption="../report/paper_tables_comparison.rst",
            category="Comparison with the paper",
        ),
    params:
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/report/comparison.log"),
    shell:
        "python -m reproduce table-html {input.table} --out {output} 2> {log}"


# The run's answers on one page (cases and verdicts, laws against the paper): its own result,
# first of the categories, and embedded atop the report's first view (workflow/report/workflow.rst).
rule report_front_page:
    input:
        summary=results_path("summary.csv"),
        table=results_path("paper/comparison.csv"),
        code=code_inputs("reproduce"),
    output:
        report(
            FRONT_PAGE,
            caption="../report/front_page.rst",
            category=FRONT_PAGE_CATEGORY,
        ),
    params:
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/report/front_page.log"),
    shell:
        "python -m reproduce front-page --summary {input.summary} --comparison {input.table}"
        " --out {output} 2> {log}"
