"""Continuum predictions: one run per (scene, e_n, angle), one figure per (scene, e_n).

The figure reads each run's summary.json, timeseries.csv and profiles.csv: all inputs.
"""


rule continuum_run:
    input:
        scene=scene_input("config/scenes/{scene}.yaml"),
        parameters=continuum_parameter_file,
        code=code_inputs("continuum"),
    output:
        timeseries=results_path("continuum/{scene}/en{en}/theta{theta}/timeseries.csv"),
        profiles=results_path("continuum/{scene}/en{en}/theta{theta}/profiles.csv"),
        summary=results_path("continuum/{scene}/en{en}/theta{theta}/summary.json"),
    params:
        out=subpath(output.timeseries, parent=True),
        parameters=continuum_parameter_source,
        parameter_file=continuum_parameter_digest,
        overrides=continuum_overrides(),
        scene=scene_digest("config/scenes/{scene}.yaml"),
        code=code_digest("continuum"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/continuum/{scene}_en{en}_theta{theta}.log"),
    shell:
        "python -m continuum run {input.scene} --out {params.out}"
        " --set angle={wildcards.theta} --set e_n={wildcards.en}"
        " --set {params.parameters} {params.overrides} 2> {log}"


rule continuum_figure:
    input:
        timeseries=lambda w: continuum_angles(w, "timeseries.csv"),
        summaries=lambda w: continuum_angles(w, "summary.json"),
        profiles=lambda w: continuum_angles(w, "profiles.csv"),
        code=code_inputs("continuum"),
    output:
        report(
            results_path("figures/continuum_{scene}_en{en}.png"),
            caption="../report/continuum.rst",
            category="Continuum",
            labels={"scene": "{scene}", "e_n": "{en}"},
        ),
    params:
        code=code_digest("continuum"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/continuum/figure_{scene}_en{en}.log"),
    shell:
        "python -m continuum figure {input.timeseries} --out {output} 2> {log}"


FIGURES.append((rules.continuum_figure, continuum_wildcards))
