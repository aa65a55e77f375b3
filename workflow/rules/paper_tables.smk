"""results/paper/comparison.csv (and its report table): our fits and measured numbers against
the paper's Tables I-IV and the numbers its text states; results/paper/steady_bulk.csv and its
figure: the steady DEM bulk I, mu, phi at each angle against the paper's laws at that angle;
results/summary.csv: per case the headline numbers and verdicts side by side;
results/analysis/en<e>/<size>/fit_forecast.csv: could the config's angles determine each law
(`python -m reproduce fit-design`, beside what the fit got).
Thin rules over `python -m reproduce table` and `python -m reproduce figure`; the tables are
inputs of the figure (a target of `rule all`) and of the report's comparison page."""

#: the paper's full model, whose exact steady state at each angle steady_bulk.csv lists
PAPER_MODEL_SCENE = "config/scenes/mk_n1.yaml"


import paper_inputs  # workflow/lib (on sys.path: common.smk)


rule paper_comparison_table:
    input:
        fits=fit_files(),
        steady=paper_inputs.steady_files(dem_cases(), config["dem"]["size"], RESULTS),
        scene=scene_input(PAPER_MODEL_SCENE),
        code=code_inputs("reproduce"),
    output:
        table=results_path("paper/comparison.csv"),
        steady_bulk=results_path("paper/steady_bulk.csv"),
        summary=results_path("summary.csv"),
    params:
        scene=scene_digest(PAPER_MODEL_SCENE),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/paper/comparison_table.log"),
    shell:
        "python -m reproduce table --fit {input.fits} --steady {input.steady}"
        " --scene {input.scene} --out {output.table}"
        " --steady-bulk-out {output.steady_bulk} --summary-out {output.summary} 2> {log}"



rule paper_fit_forecast:
    input:
        steady=dem_steady_files,
        fit=results_path("analysis/en{en}/{size}/fit.yaml"),
        scene=scene_input(PAPER_MODEL_SCENE),
        code=code_inputs("reproduce"),
    output:
        results_path("analysis/en{en}/{size}/fit_forecast.csv"),
    params:
        angles=lambda w: " ".join(a for e, a in sorted(set(dem_cases())) if e == w.en),
        scene=scene_digest(PAPER_MODEL_SCENE),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/paper/fit_forecast_en{en}_{size}.log"),
    shell:
        "python -m reproduce fit-design --e-n {wildcards.en} --angles {params.angles}"
        " --scene {input.scene} --measured {input.steady} --unsteady-fallback"
        " --fit {input.fit} --out {output} > {log} 2>&1"


rule paper_steady_bulk_figure:
    input:
        table=results_path("paper/steady_bulk.csv"),
        code=code_inputs("reproduce"),
    output:
        report(
            results_path("paper/steady_bulk_vs_laws.png"),
            caption="../report/paper_tables_steady_bulk.rst",
            category="Paper figures",
        ),
    params:
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/paper/steady_bulk_vs_laws.log"),
    shell:
        "python -m reproduce figure steady_bulk_vs_laws {input.table} --out {output} 2> {log}"


FIGURES.append((rules.paper_steady_bulk_figure, no_wildcards))
