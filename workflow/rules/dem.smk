"""DEM: settle one bed per (e_n, size), then tilt it once per angle (dem.engine: LAMMPS or
LIGGGHTS).

The decks and the runner's code are inputs (ancient: their times alone rerun nothing) and
hashes in params (an edited value reruns; a comment does not): see workflow/lib/provenance.py.
"""


rule dem_settle:
    input:
        decks=deck_inputs("settle.in"),
        code=code_inputs("lammps_inputs"),
    output:
        directory("results/dem/en{en}/{size}/bed"),
    params:
        seed=config["dem"]["seed"],
        decks=deck_digest("settle.in"),
        code=code_digest("lammps_inputs"),
        engine=f"--engine {dem_engine()}",
    threads: 1
    resources:
        runtime=runtime_of(settle_cost),
        mem_mb=mem_of(settle_cost),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/dem/settle_en{en}_{size}.log",
    shell:
        "python -m lammps_inputs settle --e-n {wildcards.en} --size {wildcards.size}"
        " --seed {params.seed} {params.engine} --out {output} 2> {log}"


rule dem_chute:
    input:
        bed="results/dem/en{en}/{size}/bed",
        decks=deck_inputs("chute.in"),
        code=code_inputs("lammps_inputs"),
    output:
        directory("results/dem/en{en}/{size}/theta{theta}"),
    params:
        t_final=config["dem"]["t_final"],
        report_times=",".join(fmt(t) for t in config["dem"]["report_times"]),
        flags=dem_flags(),
        decks=deck_digest("chute.in"),
        code=code_digest("lammps_inputs"),
        engine=f"--engine {dem_engine()}",
    threads: 1
    resources:
        runtime=runtime_of(chute_cost),
        mem_mb=mem_of(chute_cost),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/dem/chute_en{en}_{size}_theta{theta}.log",
    shell:
        "python -m lammps_inputs chute --bed {input.bed} --theta {wildcards.theta}"
        " --t-final {params.t_final} --report-times {params.report_times} {params.flags}"
        " {params.engine} --out {output} 2> {log}"
