"""The paper's figures drawn from the DEM and the laws (Figs. 1-4, 16-21) under results/paper/:
one rule per figure of the ``dem`` family of workflow/lib/paper_figures.py (what each figure
reads), each a thin rule over `python -m reproduce figure`.

Each figure takes the config's cases that stand for the paper's (workflow/lib/paper_cases.py):
the cases of its e_n, the nearest angle for a single snapshot. A figure whose cases the config
lacks still runs and says so on the figure; an input list may then be empty, so its flag is
written only with files.
"""


for figure in paper_figures.figures("dem"):

    rule:
        name:
            figure.rule
        input:
            **paper_figures.dem_inputs(figure, paper_study()),
            code=code_inputs("reproduce"),
        output:
            report(figure.output(RESULTS), caption=figure.caption, category="Paper figures"),
        params:
            figure=figure.name,
            args=paper_figures.dem_arguments(figure),
            code=code_digest("reproduce"),
        localrule: True
        conda:
            "../envs/chuteflow.yaml"
        log:
            figure.log(RESULTS),
        shell:
            paper_figures.COMMAND

    FIGURES.append((getattr(rules, figure.rule), no_wildcards))
