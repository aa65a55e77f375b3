"""DEM against continuum: one continuum scene per DEM case (same angle, e_n, mass, slip).

The scene and the figure are the compare package (`python -m compare scene|figure`); the
continuum run of each scene is the continuum package's.

Every file a CLI reads is an input: the scene takes steady.csv and layer.csv of the case (and
its timeseries.csv with compare.slip: series, which the continuum run then reads too);
its continuum run reads the fit file the scene names; the band (compare.band_samples > 0)
reads the scene, the fit file it samples the covariance of (always this workflow's own fit:
with compare.parameters paper its covariance is centred on the paper's values) and the
case's steady.csv (slip errors and scatter); the figure reads layer.csv beside each
steady.csv, timeseries.csv beside each summary.json and band.json beside each band.csv.
"""


include: "compare_common.smk"


rule compare_scene:
    input:
        template=scene_input("config/scenes/{scene}.yaml"),
        case=results_path("dem/en{en}/{size}/theta{theta}"),
        steady=results_path("analysis/en{en}/{size}/theta{theta}/steady.csv"),
        layer=results_path("analysis/en{en}/{size}/theta{theta}/layer.csv"),
        series=compare_slip_series,
        fit=compare_fit_file,
        code=code_inputs("compare"),
    output:
        results_path("compare/{scene}/en{en}/{size}/theta{theta}/scene.yaml"),
    params:
        fit=compare_fit_source,
        slip=config_checks.compare_slip(config),
        template=scene_digest("config/scenes/{scene}.yaml"),
        code=code_digest("compare"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/compare/scene_{scene}_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m compare scene --template {input.template} --dem-case {input.case}"
        " --analysis {input.steady} --fit {params.fit} --fallback paper --slip {params.slip}"
        " --out {output} 2> {log}"


rule compare_continuum:
    input:
        scene=results_path("compare/{scene}/en{en}/{size}/theta{theta}/scene.yaml"),
        series=compare_slip_series,
        fit=compare_fit_file,
        code=code_inputs("continuum"),
    output:
        timeseries=results_path("compare/{scene}/en{en}/{size}/theta{theta}/continuum/timeseries.csv"),
        profiles=results_path("compare/{scene}/en{en}/{size}/theta{theta}/continuum/profiles.csv"),
        summary=results_path("compare/{scene}/en{en}/{size}/theta{theta}/continuum/summary.json"),
    params:
        out=subpath(output.summary, parent=True),
        code=code_digest("continuum"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/compare/continuum_{scene}_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m continuum run {input.scene} --out {params.out} 2> {log}"


rule compare_band:
    input:
        scene=results_path("compare/{scene}/en{en}/{size}/theta{theta}/scene.yaml"),
        fit=lambda w: fit_file(w.en, w.size),
        steady=results_path("analysis/en{en}/{size}/theta{theta}/steady.csv"),
        code=code_inputs("compare"),
    output:
        band=results_path("compare/{scene}/en{en}/{size}/theta{theta}/band/band.csv"),
        summary=results_path("compare/{scene}/en{en}/{size}/theta{theta}/band/band.json"),
    params:
        samples=band_samples(),
        code=code_digest("compare"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/compare/band_{scene}_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m compare band {input.scene} --fit {input.fit} --steady {input.steady}"
        " --samples {params.samples} --seed 0 --out {output.band} 2> {log}"


rule compare_figure:
    input:
        dem=lambda w: dem_case_files(w, "steady.csv"),  # dem.seed's bed, beside its layers
        dem_layers=lambda w: dem_case_files(w, "layer.csv"),
        continuum=lambda w: compare_continuum_files(w, "summary.json"),
        continuum_series=lambda w: compare_continuum_files(w, "timeseries.csv"),
        bands=compare_band_files,
        band_summaries=lambda w: compare_band_files(w, "band.json"),
        code=code_inputs("compare"),
    output:
        report(
            results_path("figures/compare_{scene}_en{en}_{size}.png"),
            caption="../report/compare.rst",
            category="DEM vs continuum",
            labels={"scene": "{scene}", "e_n": "{en}", "bed": "{size}"},
        ),
    params:
        bands=compare_band_option,
        code=code_digest("compare"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/figures/compare_{scene}_en{en}_{size}.log"),
    shell:
        "python -m compare figure --dem {input.dem} --continuum {input.continuum}"
        " {params.bands} --out {output} 2> {log}"


FIGURES.append((rules.compare_figure, compare_wildcards))
