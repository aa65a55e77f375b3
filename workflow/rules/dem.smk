"""DEM: settle one bed per (e_n, size), then tilt it once per angle (dem.engine: LAMMPS or LIGGGHTS)."""


rule dem_settle:
    output:
        directory("results/dem/en{en}/{size}/bed"),
    params:
        seed=config["dem"]["seed"],
        engine=config["dem"]["engine"],
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/dem/settle_en{en}_{size}.log",
    shell:
        "python -m lammps_inputs settle --e-n {wildcards.en} --size {wildcards.size}"
        " --seed {params.seed} --engine {params.engine} --out {output} 2> {log}"


rule dem_chute:
    input:
        bed="results/dem/en{en}/{size}/bed",
    output:
        directory("results/dem/en{en}/{size}/theta{theta}"),
    params:
        t_final=config["dem"]["t_final"],
        report_times=",".join(fmt(t) for t in config["dem"]["report_times"]),
        flags=dem_flags(),
        engine=config["dem"]["engine"],
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/dem/chute_en{en}_{size}_theta{theta}.log",
    shell:
        "python -m lammps_inputs chute --bed {input.bed} --theta {wildcards.theta}"
        " --t-final {params.t_final} --report-times {params.report_times} {params.flags}"
        " --engine {params.engine} --out {output} 2> {log}"
