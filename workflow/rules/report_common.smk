"""Targets of the report's tables (workflow/rules/report.smk)."""


def report_targets():
    """The config page, one fit table per e_n of the DEM grid, the comparison with the paper,
    the per-case summary (summary.csv, made with the comparison) and the front page."""
    size = config["dem"]["size"]
    e_ns = sorted({e for e, _ in dem_cases()})
    return [results_path("report/config.html"),
            *(results_path(f"report/fit_en{e}_{size}.html") for e in e_ns),
            *COMPARISON_REPORT, results_path("summary.csv"), FRONT_PAGE]


#: the comparison with the paper (report.smk's report_comparison_table)
COMPARISON_REPORT = [results_path("report/comparison.html")]
#: the run's answers on one page (report.smk's report_front_page), which the report's
#: description (workflow/report/workflow.rst) shows first
FRONT_PAGE = results_path("report/front_page.html")
#: its category, named to come first in the report's menu (which sorts the names)
FRONT_PAGE_CATEGORY = "Abstract"
