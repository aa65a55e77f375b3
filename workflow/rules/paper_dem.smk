"""The paper's figures drawn from the DEM and the laws (Figs. 1-4, 16-21) under results/paper/:
thin rules over `python -m reproduce figure`.

Each figure takes the config's cases that stand for the paper's: the e_n = 0.5 cases (the
paper's Figs. 3, 16-21 are of e_n = 0.5), the nearest angle for a single snapshot. A figure
whose cases the config lacks still runs and says so on the figure; an input list may then be
empty, so its flag is written only with files (paper_cases.flag).
"""

import paper_cases  # workflow/lib, on the path from common.smk

PAPER_E_N = paper_cases.PAPER_E_N
PAPER_DEM_CASES = list(dem_cases())
PAPER_DEM_SIZE = config["dem"]["size"]


rule paper_fig01:
    input:
        steady=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "steady.csv"),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig01_rheology_laws.png", caption="../report/paper_dem_fig01.rst",
               category="Paper figures"),
    params:
        cases=lambda w, input: paper_cases.flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig01_rheology_laws.log",
    shell:
        "python -m reproduce figure fig01_rheology_laws {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig01, paper_cases.once))


rule paper_fig02:
    input:
        case=paper_cases.nearest_case(PAPER_DEM_CASES, PAPER_DEM_SIZE, 32.0),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig02_bed_snapshot.png", caption="../report/paper_dem_fig02.rst",
               category="Paper figures"),
    params:
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig02_bed_snapshot.log",
    shell:
        "python -m reproduce figure fig02_bed_snapshot {input.case} --paper-angle 32"
        " --out {output} 2> {log}"


FIGURES.append((rules.paper_fig02, paper_cases.once))


rule paper_fig03:
    input:
        steady=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "steady.csv", PAPER_E_N),
        layer=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "layer.csv", PAPER_E_N),
        fit=paper_cases.fit(PAPER_DEM_CASES, PAPER_DEM_SIZE, fit_file),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig03_linear_rheology.png",
               caption="../report/paper_dem_fig03.rst", category="Paper figures"),
    params:
        e_n=PAPER_E_N,
        cases=lambda w, input: paper_cases.flag("--cases", input.steady),
        fit=lambda w, input: paper_cases.flag("--fit", input.fit),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig03_linear_rheology.log",
    shell:
        "python -m reproduce figure fig03_linear_rheology --e-n {params.e_n}"
        " {params.cases} {params.fit} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig03, paper_cases.once))


rule paper_fig04:
    input:
        summaries=paper_cases.linear_runs(continuum_runs(), "summary.json"),
        timeseries=paper_cases.linear_runs(continuum_runs(), "timeseries.csv"),
        profiles=paper_cases.linear_runs(continuum_runs(), "profiles.csv"),
        parameters=continuum_parameter_file(paper_cases.wildcards(en=PAPER_E_N)),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig04_parez_numerical.png",
               caption="../report/paper_dem_fig04.rst", category="Paper figures"),
    params:
        runs=lambda w, input: paper_cases.flag("--runs", input.summaries),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig04_parez_numerical.log",
    shell:
        "python -m reproduce figure fig04_parez_numerical {params.runs} --theta 24"
        " --out {output} 2> {log}"


FIGURES.append((rules.paper_fig04, paper_cases.once))


rule paper_fig16:
    input:
        case=paper_cases.nearest_case(PAPER_DEM_CASES, PAPER_DEM_SIZE, 42.0),
        bed=paper_cases.bed_of(paper_cases.nearest_case(PAPER_DEM_CASES, PAPER_DEM_SIZE, 42.0)),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig16_bed_snapshots.png",
               caption="../report/paper_dem_fig16.rst", category="Paper figures"),
    params:
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig16_bed_snapshots.log",
    shell:
        "python -m reproduce figure fig16_bed_snapshots {input.case} --bed {input.bed}"
        " --paper-angle 42 --out {output} 2> {log}"


FIGURES.append((rules.paper_fig16, paper_cases.once))


rule paper_fig17:
    input:
        steady=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "steady.csv", PAPER_E_N),
        timeseries=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "timeseries.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig17_oscillations.png", caption="../report/paper_dem_fig17.rst",
               category="Paper figures"),
    params:
        e_n=PAPER_E_N,
        cases=lambda w, input: paper_cases.flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig17_oscillations.log",
    shell:
        "python -m reproduce figure fig17_oscillations --e-n {params.e_n}"
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig17, paper_cases.once))


rule paper_fig18:
    input:
        steady=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "steady.csv", PAPER_E_N),
        bed=paper_cases.bed(PAPER_DEM_CASES, PAPER_DEM_SIZE),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig18_reynolds.png", caption="../report/paper_dem_fig18.rst",
               category="Paper figures"),
    params:
        e_n=PAPER_E_N,
        cases=lambda w, input: paper_cases.flag("--cases", input.steady),
        bed=lambda w, input: paper_cases.flag("--bed", input.bed),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig18_reynolds.log",
    shell:
        "python -m reproduce figure fig18_reynolds --e-n {params.e_n}"
        " {params.cases} {params.bed} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig18, paper_cases.once))


rule paper_fig19:
    input:
        steady=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "steady.csv", PAPER_E_N),
        spectrum=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "spectrum.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig19_spectra.png", caption="../report/paper_dem_fig19.rst",
               category="Paper figures"),
    params:
        e_n=PAPER_E_N,
        cases=lambda w, input: paper_cases.flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig19_spectra.log",
    shell:
        "python -m reproduce figure fig19_spectra --e-n {params.e_n}"
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig19, paper_cases.once))


rule paper_fig20:
    input:
        steady=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "steady.csv", PAPER_E_N),
        spectrum=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "spectrum.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig20_spectra_angles.png",
               caption="../report/paper_dem_fig20.rst", category="Paper figures"),
    params:
        e_n=PAPER_E_N,
        cases=lambda w, input: paper_cases.flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig20_spectra_angles.log",
    shell:
        "python -m reproduce figure fig20_spectra_angles --e-n {params.e_n}"
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig20, paper_cases.once))


rule paper_fig21:
    input:
        steady=paper_cases.analysis_files(PAPER_DEM_CASES, PAPER_DEM_SIZE, "steady.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig21_dominant_peaks.png",
               caption="../report/paper_dem_fig21.rst", category="Paper figures"),
    params:
        e_n=PAPER_E_N,
        cases=lambda w, input: paper_cases.flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig21_dominant_peaks.log",
    shell:
        "python -m reproduce figure fig21_dominant_peaks --e-n {params.e_n}"
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig21, paper_cases.once))
