"""DEM against continuum: one continuum scene per DEM case (same angle, e_n, mass, slip)."""


rule compare_scene:
    input:
        template="config/scenes/{scene}.yaml",
        case="results/dem/en{en}/{size}/theta{theta}",
        steady="results/analysis/en{en}/{size}/theta{theta}/steady.csv",
        fit=compare_fit_file,
    output:
        "results/compare/{scene}/en{en}/{size}/theta{theta}/scene.yaml",
    params:
        fit=compare_fit_source,
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/compare/scene_{scene}_en{en}_{size}_theta{theta}.log",
    shell:
        "python -m analysis scene --template {input.template} --dem-case {input.case}"
        " --analysis {input.steady} --fit {params.fit} --fallback paper --out {output} 2> {log}"


rule compare_continuum:
    input:
        "results/compare/{scene}/en{en}/{size}/theta{theta}/scene.yaml",
    output:
        timeseries="results/compare/{scene}/en{en}/{size}/theta{theta}/continuum/timeseries.csv",
        profiles="results/compare/{scene}/en{en}/{size}/theta{theta}/continuum/profiles.csv",
        summary="results/compare/{scene}/en{en}/{size}/theta{theta}/continuum/summary.json",
    params:
        out=subpath(output.summary, parent=True),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/compare/continuum_{scene}_en{en}_{size}_theta{theta}.log",
    shell:
        "python -m continuum run {input} --out {params.out} 2> {log}"


rule compare_figure:
    input:
        dem=dem_steady_files,
        continuum=compare_continuum_files,
    output:
        report(
            "results/figures/compare_{scene}_en{en}_{size}.png",
            caption="../report/compare.rst",
            category="DEM vs continuum",
            labels={"scene": "{scene}", "e_n": "{en}", "bed": "{size}"},
        ),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/figures/compare_{scene}_en{en}_{size}.log",
    shell:
        "python -m analysis figure compare --dem {input.dem} --continuum {input.continuum}"
        " --out {output} 2> {log}"
