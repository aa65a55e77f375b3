"""A movie of the flow, only when the config asks for it (dem.movie): a LAMMPS run of the
settled bed with one dump window of regular snapshots, then its mp4 (python -m reproduce
movie). Targets: movie_targets (common.smk)."""


rule dem_movie:
    input:
        bed=results_path("dem/en{en}/{size}/bed"),
        decks=deck_inputs("chute.in", "lammps"),
        code=code_inputs("lammps_inputs"),
    output:
        directory(results_path("movie/en{en}/{size}/theta{theta}")),
    params:
        flags=movie_flags,
        decks=deck_digest("chute.in", "lammps"),
        code=code_digest("lammps_inputs"),
    threads: 1
    resources:
        runtime=runtime_of(movie_cost),
        mem_mb=mem_of(movie_cost),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/dem/movie_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m lammps_inputs chute --bed {input.bed} --theta {wildcards.theta}"
        " {params.flags} --engine lammps --stop-with $PPID --out {output} 2> {log}"


rule movie_render:
    input:
        run=results_path("movie/en{en}/{size}/theta{theta}"),
        code=code_inputs("reproduce"),
    output:
        results_path("movie/en{en}/{size}/theta{theta}.mp4"),
    params:
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/movie/en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m reproduce movie {input.run} --out {output} 2> {log}"
