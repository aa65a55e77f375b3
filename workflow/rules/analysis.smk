"""Analysis of every DEM case, and the rheology fits over the angles of one e_n."""


rule analysis_case:
    input:
        "results/dem/en{en}/{size}/theta{theta}",
    output:
        profiles="results/analysis/en{en}/{size}/theta{theta}/profiles.csv",
        timeseries="results/analysis/en{en}/{size}/theta{theta}/timeseries.csv",
        spectrum="results/analysis/en{en}/{size}/theta{theta}/spectrum.csv",
        steady="results/analysis/en{en}/{size}/theta{theta}/steady.csv",
        layer="results/analysis/en{en}/{size}/theta{theta}/layer.csv",
    params:
        out=subpath(output.steady, parent=True),
    resources:
        runtime=runtime_of(analysis_cost),
        mem_mb=mem_of(analysis_cost),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/analysis/case_en{en}_{size}_theta{theta}.log",
    shell:
        "python -m analysis case {input} --out {params.out} 2> {log}"


rule analysis_fit:
    input:
        dem_steady_files,
    output:
        "results/analysis/en{en}/{size}/fit.yaml",
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/analysis/fit_en{en}_{size}.log",
    shell:
        "python -m analysis fit --e-n {wildcards.en} --out {output} {input} 2> {log}"


rule analysis_case_figure:
    input:
        "results/analysis/en{en}/{size}/theta{theta}/steady.csv",
    output:
        report(
            "results/figures/dem_en{en}_{size}_theta{theta}.png",
            caption="../report/dem_case.rst",
            category="DEM cases",
            subcategory="e_n = {en}",
            labels={"e_n": "{en}", "theta": "{theta}", "bed": "{size}"},
        ),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/figures/dem_en{en}_{size}_theta{theta}.log",
    shell:
        "python -m analysis figure case {input} --out {output} 2> {log}"


rule analysis_rheology_figure:
    input:
        fit="results/analysis/en{en}/{size}/fit.yaml",
        steady=dem_steady_files,
    output:
        report(
            "results/figures/rheology_en{en}_{size}.png",
            caption="../report/rheology.rst",
            category="Rheology",
            labels={"e_n": "{en}", "bed": "{size}"},
        ),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/figures/rheology_en{en}_{size}.log",
    shell:
        "python -m analysis figure rheology --e-n {wildcards.en} --fit {input.fit}"
        " --out {output} {input.steady} 2> {log}"
