"""DEM: settle one bed per (e_n, size), then tilt it once per angle (dem.engine: LAMMPS or
LIGGGHTS); with dem.seeds, one more bed per further seed (``<size>/seed<k>/``), each tilted
at every angle too.

The decks and the runner's code are inputs (ancient: their times alone rerun nothing) and
hashes in params (an edited value reruns; a comment does not): see workflow/lib/provenance.py.

With ``dem.t_final: auto`` each case's run length comes from its continuum twin
(dem_t_final: ``python -m continuum predict-steady``, the scene config/scenes/mk_n1.yaml at the
case's angle and e_n, the settled bed's height, the paper's parameters): t_final = factor x
the predicted time to steady state within [t_final_min, t_final_cap], report times at
dem.report_fractions of it. The chute rule then reads the runner's flags from that plan
(dem_t_final is a checkpoint): they are the chute's params, so a case reruns when its plan
says something new, not when the plan is merely remade (an edit of the continuum's code remakes
every plan; t_final is rounded up to two significant figures, so it seldom moves).
"""

import t_final_auto  # workflow/lib (on sys.path: common.smk)

#: The continuum twin that predicts each case's time to steady state (t_final: auto; the
#: checkpoint below is always defined, but only a t_final: auto config asks for its plans).
T_FINAL_SCENE = "config/scenes/mk_n1.yaml"


checkpoint dem_t_final:
    input:
        bed=results_path("dem/en{en}/{size}/bed"),
        scene=scene_input(T_FINAL_SCENE),
        code=code_inputs("continuum"),
    output:
        plan=results_path("dem/en{en}/{size}/t_final/theta{theta}.json"),
        args=results_path("dem/en{en}/{size}/t_final/theta{theta}.args"),
    params:
        settings=lambda w: t_final_auto.predict_settings(
            config["dem"], provenance.deck_defaults(deck_files("chute.in")), w),
        scene=scene_digest(T_FINAL_SCENE),
        code=code_digest("continuum"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        results_path("logs/dem/t_final_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m continuum predict-steady {input.scene} --set angle={wildcards.theta}"
        " --set e_n={wildcards.en} --set parameters=paper --set effects.slip=none"
        " --set outputs.progress=false --bed {input.bed} {params.settings}"
        " --out {output.plan} --args-out {output.args} 2> {log}"


#: the settle command of both bed rules (the bed of dem.seed, and those of dem.seeds)
SETTLE_SHELL = (
    "python -m lammps_inputs settle --e-n {wildcards.en} --size {wildcards.size}"
    " --seed {params.seed} {params.engine} --stop-with $PPID --out {output} 2> {log}"
)


rule dem_settle:
    input:
        decks=deck_inputs("settle.in"),
        code=code_inputs("lammps_inputs"),
    output:
        directory(results_path("dem/en{en}/{size}/bed")),
    wildcard_constraints:
        size=r"[a-z]+",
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
        results_path("logs/dem/settle_en{en}_{size}.log"),
    shell:
        SETTLE_SHELL


rule dem_settle_realisation:
    input:
        decks=deck_inputs("settle.in"),
        code=code_inputs("lammps_inputs"),
    output:
        directory(results_path("dem/en{en}/{size}/seed{seed}/bed")),
    wildcard_constraints:
        size=r"[a-z]+",
        seed=r"[0-9]+",
    params:
        seed=lambda w: int(w.seed),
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
        results_path("logs/dem/settle_en{en}_{size}_seed{seed}.log"),
    shell:
        SETTLE_SHELL


rule dem_chute:
    input:
        bed=results_path("dem/en{en}/{size}/bed"),
        plan=ancient(t_final_auto.plan_inputs(config["dem"], checkpoints)),
        decks=deck_inputs("chute.in"),
        code=code_inputs("lammps_inputs"),
    output:
        directory(results_path("dem/en{en}/{size}/theta{theta}")),
    params:
        t_final=t_final_auto.t_final_param(config["dem"], checkpoints),
        report_times=t_final_auto.report_times_text(config["dem"], fmt),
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
        results_path("logs/dem/chute_en{en}_{size}_theta{theta}.log"),
    shell:
        "python -m lammps_inputs chute --bed {input.bed} --theta {wildcards.theta}"
        f" {t_final_auto.chute_time_flags(config['dem'])} {{params.flags}}"
        " {params.engine} --stop-with $PPID --out {output} 2> {log}"
