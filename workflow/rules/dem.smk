"""DEM: settle one bed per (e_n, size), then tilt it once per angle (LAMMPS)."""


rule dem_settle:
    output:
        directory("results/dem/en{en}/{size}/bed"),
    params:
        seed=config["dem"]["seed"],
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
        " --seed {params.seed} --out {output} 2> {log}"


rule dem_chute:
    input:
        bed="results/dem/en{en}/{size}/bed",
    output:
        directory("results/dem/en{en}/{size}/theta{theta}"),
    params:
        t_final=config["dem"]["t_final"],
        report_times=",".join(fmt(t) for t in config["dem"]["report_times"]),
        flags=dem_flags(),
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
        " --out {output} 2> {log}"
