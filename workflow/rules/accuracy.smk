"""What accuracy costs (opt-in target `accuracy`, not part of `rule all`).

Settings: config/accuracy.yaml (a declared input: editing it reruns the study).
"""


include: "accuracy_common.smk"


rule accuracy:
    input:
        accuracy_targets(),


rule accuracy_continuum:
    input:
        settings="config/accuracy.yaml",
        code=code_inputs("continuum"),
    output:
        report(
            results_path("accuracy/continuum_{study}.csv"),
            caption="../report/accuracy.rst",
            category="Accuracy and cost",
            labels={"study": "{study}", "kind": "table"},
        ),
    params:
        code=code_digest("continuum"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/accuracy/continuum_{study}.log"),
    shell:
        "python -m continuum.accuracy measure --scene {wildcards.study}"
        " --settings {input.settings} --out {output} 2> {log}"


rule accuracy_continuum_figure:
    input:
        tables=lambda w: expand(
            results_path("accuracy/continuum_{study}.csv"),
            study=accuracy_settings()["continuum"]["scenes"],
        ),
        code=code_inputs("continuum"),
    output:
        report(
            results_path("accuracy/continuum.png"),
            caption="../report/accuracy.rst",
            category="Accuracy and cost",
            labels={"study": "all scenes", "kind": "figure"},
        ),
    params:
        code=code_digest("continuum"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/accuracy/continuum_figure.log"),
    shell:
        "python -m continuum.accuracy figure {input.tables} --out {output} 2> {log}"


rule accuracy_dem:
    input:
        settings="config/accuracy.yaml",
        settle_decks=deck_inputs("settle.in"),
        chute_decks=deck_inputs("chute.in"),
        code=code_inputs("lammps_inputs") + code_inputs("analysis"),
    output:
        report(
            results_path("accuracy/dem.csv"),
            caption="../report/accuracy_dem.rst",
            category="Accuracy and cost",
            labels={"study": "DEM", "kind": "table"},
        ),
    params:
        decks=[deck_digest("settle.in"), deck_digest("chute.in")],
        code=[code_digest("lammps_inputs"), code_digest("analysis")],
    threads: 1
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/accuracy/dem.log"),
    shell:
        "python -m analysis.dem_accuracy measure --settings {input.settings}"
        " --out {output} 2> {log}"


rule accuracy_dem_figure:
    input:
        table=results_path("accuracy/dem.csv"),
        code=code_inputs("analysis"),
    output:
        report(
            results_path("accuracy/dem.png"),
            caption="../report/accuracy_dem.rst",
            category="Accuracy and cost",
            labels={"study": "DEM", "kind": "figure"},
        ),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/accuracy/dem_figure.log"),
    shell:
        "python -m analysis.dem_accuracy figure {input.table} --out {output} 2> {log}"
