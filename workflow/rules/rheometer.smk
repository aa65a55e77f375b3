"""The simple-shear rheometer (rheometer: section): one LAMMPS run per e_n and target I under
one imposed pressure, their steady points per e_n, and the locality test against the chute
cases' windows and steady states at matched I.

The deck and the runner's code are inputs (ancient) and hashes in params, as the chute's.
"""


rule dem_rheometer:
    input:
        decks=deck_inputs("rheometer.in", "lammps"),
        code=code_inputs("lammps_inputs.rheometer_cli"),
    output:
        directory(results_path("rheometer/en{en}/{rsize}/P{pressure}/I{inertial}")),
    wildcard_constraints:
        rsize=r"[a-z]+",
    params:
        seed=config.get("rheometer", {}).get("seed", 1),
        knobs=rheometer_knobs(),
        decks=deck_digest("rheometer.in", "lammps"),
        code=code_digest("lammps_inputs.rheometer_cli"),
    threads: 1
    resources:
        runtime=runtime_of(rheometer_cost),
        mem_mb=mem_of(rheometer_cost),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/dem/rheometer_en{en}_{rsize}_P{pressure}_I{inertial}.log"),
    shell:
        "python -m lammps_inputs.rheometer_cli --e-n {wildcards.en}"
        " --inertial-number {wildcards.inertial} --pressure {wildcards.pressure}"
        " --size {wildcards.rsize} --seed {params.seed} {params.knobs} --stop-with $PPID"
        " --out {output}"
        " 2> {log}"


rule analysis_rheometer:
    input:
        runs=rheometer_runs,
        code=code_inputs("analysis"),
    output:
        results_path("analysis/rheometer/en{en}/{rsize}/P{pressure}/rheometer.csv"),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/analysis/rheometer_en{en}_{rsize}_P{pressure}.log"),
    shell:
        "python -m analysis rheometer --out {output} {input.runs} 2> {log}"


rule analysis_locality:
    input:
        rheometer=lambda w: rheometer_table(w.en),
        chute=results_path("analysis/en{en}/{size}/points.csv"),
        code=code_inputs("analysis"),
    output:
        table=results_path("analysis/en{en}/{size}/locality.csv"),
        where=results_path("analysis/en{en}/{size}/locality_where.csv"),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/analysis/locality_en{en}_{size}.log"),
    shell:
        "python -m analysis locality --out {output.table} --where {output.where}"
        " {input.rheometer} {input.chute} 2> {log}"


rule analysis_locality_figure:
    input:
        table=results_path("analysis/en{en}/{size}/locality.csv"),
        where=results_path("analysis/en{en}/{size}/locality_where.csv"),
        code=code_inputs("analysis"),
    output:
        report(
            results_path("figures/locality_en{en}_{size}.png"),
            caption="../report/locality.rst",
            category="Rheology",
            labels={"e_n": "{en}", "bed": "{size}", "figure": "locality"},
        ),
    params:
        code=code_digest("analysis"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/figures/locality_en{en}_{size}.log"),
    shell:
        "python -m analysis figure locality {input.table} --where {input.where}"
        " --out {output} 2> {log}"


FIGURES.append((rules.analysis_locality_figure, locality_wildcards))
