"""Analysis of every DEM case (on every realisation's bed, and the ensemble of the
realisations of each case when dem.seeds asks for more than one), and the rheology fits over
the angles of one e_n.

Every file a CLI reads is an input (the case figure reads all five tables of its case);
the analysis code is an input and a hash in params (workflow/lib/provenance.py).
"""


rule analysis_case:
    input:
        case=results_path("dem/en{en}/{size}/theta{theta}"),
        code=code_inputs("analysis"),
    output:
        **case_tables(results_path("analysis/en{en}/{size}/theta{theta}")),
    params:
        out=subpath(output.steady, parent=True),
        code=code_digest("analysis"),
    resources:
        runtime=runtime_of(analysis_cost),
        mem_mb=mem_of(analysis_cost),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/analysis/case_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m analysis case {input.case} --out {params.out} 2> {log}"


rule analysis_ensemble:
    input:
        steady=realisation_steady_files,
        code=code_inputs("analysis"),
    output:
        results_path("analysis/en{en}/{size}/ensemble/theta{theta}/steady.csv"),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/analysis/ensemble_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m analysis ensemble --out {output} {input.steady} 2> {log}"


rule analysis_points:
    input:
        cases=lambda w: dem_case_files(w, "steady.csv"),
        tables=lambda w: [f for name in ("profiles.csv", "layer.csv", "timeseries.csv")
                          for f in dem_case_files(w, name)],
        code=code_inputs("analysis"),
    output:
        results_path("analysis/en{en}/{size}/points.csv"),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/analysis/points_en{en}_{size}.log"),
    shell:
        "python -m analysis points --out {output} {input.cases} 2> {log}"


rule analysis_fit:
    input:
        unpack(fit_inputs),
        code=code_inputs("analysis"),
    output:
        fit=results_path("analysis/en{en}/{size}/fit.yaml"),
        points=results_path("analysis/en{en}/{size}/fit_points.csv"),
    params:
        inputs=fit_arguments,
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/analysis/fit_en{en}_{size}.log"),
    shell:
        "python -m analysis fit --e-n {wildcards.en} --out {output.fit}"
        " --points-out {output.points} {params.inputs} 2> {log}"


rule analysis_case_figure:
    input:
        **case_tables(results_path("analysis/en{en}/{size}/theta{theta}")),
        code=code_inputs("analysis"),
    output:
        report(
            results_path("figures/dem_en{en}_{size}_theta{theta}.png"),
            caption="../report/dem_case.rst",
            category="DEM cases",
            subcategory="e_n = {en}",
            labels={"e_n": "{en}", "theta": "{theta}", "bed": "{size}"},
        ),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/figures/dem_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m analysis figure case {input.steady} --out {output} 2> {log}"


FIGURES.append((rules.analysis_case_figure, dem_case_wildcards))


rule analysis_rheology_figure:
    input:
        fit=results_path("analysis/en{en}/{size}/fit.yaml"),
        steady=dem_steady_files,
        points=rheology_points_files,
        code=code_inputs("analysis"),
    output:
        report(
            results_path("figures/rheology_en{en}_{size}.png"),
            caption="../report/rheology.rst",
            category="Rheology",
            labels={"e_n": "{en}", "bed": "{size}"},
        ),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/figures/rheology_en{en}_{size}.log"),
    shell:
        "python -m analysis figure rheology --e-n {wildcards.en} --fit {input.fit}"
        " --points {input.points} --out {output} {input.steady} 2> {log}"


FIGURES.append((rules.analysis_rheology_figure, dem_e_n_wildcards))


rule analysis_ensemble_figure:
    input:
        ensemble=dem_steady_files,
        realisations=lambda w: [f for bed in realisation_beds()
                                for f in dem_case_files(w, "steady.csv", bed)],
        code=code_inputs("analysis"),
    output:
        report(
            results_path("figures/ensemble_en{en}_{size}.png"),
            caption="../report/ensemble.rst",
            category="Rheology",
            labels={"e_n": "{en}", "bed": "{size}", "figure": "realisations"},
        ),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/figures/ensemble_en{en}_{size}.log"),
    shell:
        "python -m analysis figure ensemble --out {output} {input.ensemble}"
        " --realisations {input.realisations} 2> {log}"


FIGURES.append((rules.analysis_ensemble_figure, ensemble_wildcards))
