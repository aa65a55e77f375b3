"""The paper's figures setting the DEM against the continuum (Figs. 5-15) under results/paper/:
one rule per figure of the ``compare`` family of workflow/lib/paper_figures.py (what each
figure reads: the DEM cases of one e_n at the paper's angles, workflow/lib/paper_compare_cases.py,
and the continuum lines, twins or runs), each a thin rule over `python -m reproduce figure`
(reproduce/plots_compare.py). Each figure says on itself what the config lacks.
"""


for figure in paper_figures.figures("compare"):

    rule:
        name:
            figure.rule
        input:
            **paper_figures.compare_inputs(figure, paper_study()),
            code=code_inputs("reproduce"),
        output:
            report(figure.output(RESULTS), caption=figure.caption, category="Paper figures"),
        params:
            figure=figure.name,
            args=paper_figures.compare_args(figure, paper_study()),
            code=code_digest("reproduce"),
        localrule: True
        conda:
            "../envs/chuteflow.yaml"
        log:
            figure.log(RESULTS),
        shell:
            paper_figures.COMMAND

    FIGURES.append((getattr(rules, figure.rule), no_wildcards))
