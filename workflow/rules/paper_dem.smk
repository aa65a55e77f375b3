"""The paper's figures drawn from the DEM and the laws (Figs. 1-4, 16-21) under results/paper/:
thin rules over `python -m reproduce figure`.

Each figure takes the config's cases that stand for the paper's: the e_n = 0.5 cases (the
paper's Figs. 3, 16-21 are of e_n = 0.5), the nearest angle for a single snapshot. A figure
whose cases the config lacks still runs and says so on the figure; an input list may then be
empty, so its flag is written only with files (paper_flag).
"""

from types import SimpleNamespace

#: the restitution coefficient of the paper's DEM figures 3, 4, 16-21
PAPER_E_N = "0.5"


def paper_dem_cases(e_n=None):
    """(e_n, angle) of the config's DEM cases (of one e_n), by e_n and angle."""
    cases = {(e, a) for e, a in dem_cases() if e_n is None or e == e_n}
    return sorted(cases, key=lambda c: (float(c[0]), float(c[1])))


def paper_analysis(name, e_n=None):
    """Analysis table ``name`` of every DEM case (of one e_n)."""
    size = config["dem"]["size"]
    return [f"results/analysis/en{e}/{size}/theta{a}/{name}" for e, a in paper_dem_cases(e_n)]


def paper_case(theta, e_n=PAPER_E_N):
    """The DEM case folder standing for the paper's (e_n, theta): the nearest angle of that
    e_n (ties: the steeper), or of any e_n if the config has none of that e_n."""
    cases = paper_dem_cases(e_n) or paper_dem_cases()
    e, a = min(cases, key=lambda c: (abs(float(c[1]) - theta), -float(c[1])))
    return f"results/dem/en{e}/{config['dem']['size']}/theta{a}"


def paper_bed(e_n=PAPER_E_N):
    """The settled bed of e_n (t = 0 of its runs, h_min of Fig. 18); none without cases."""
    size = config["dem"]["size"]
    return [f"results/dem/en{e_n}/{size}/bed"] if paper_dem_cases(e_n) else []


def paper_fit(e_n=PAPER_E_N):
    """This workflow's rheology fit of e_n (its linear law, Fig. 3a); none without cases."""
    return [fit_file(e_n, config["dem"]["size"])] if paper_dem_cases(e_n) else []


def paper_linear_runs(name, e_n=PAPER_E_N):
    """File ``name`` of every continuum run of the linear scene of e_n (Fig. 4)."""
    return [f"results/continuum/{s}/en{e}/theta{a}/{name}"
            for s, e, a in sorted(set(continuum_runs()), key=lambda r: float(r[2]))
            if s == "linear" and e == e_n]


def paper_linear_parameters():
    """The parameter file the linear runs read (none for the paper's table)."""
    return continuum_parameter_file(SimpleNamespace(en=PAPER_E_N))


def paper_flag(flag, files):
    """``flag file...`` or nothing at all for no files."""
    return f"{flag} {' '.join(map(str, files))}" if files else ""


def paper_once():
    """The wildcards of a figure made once (no wildcards)."""
    return [{}]


rule paper_fig01:
    input:
        steady=paper_analysis("steady.csv"),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig01_rheology_laws.png", caption="../report/paper_dem_fig01.rst",
               category="Paper figures"),
    params:
        cases=lambda w, input: paper_flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig01_rheology_laws.log",
    shell:
        "python -m reproduce figure fig01_rheology_laws {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig01, paper_once))


rule paper_fig02:
    input:
        case=paper_case(32.0),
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


FIGURES.append((rules.paper_fig02, paper_once))


rule paper_fig03:
    input:
        steady=paper_analysis("steady.csv", PAPER_E_N),
        layer=paper_analysis("layer.csv", PAPER_E_N),
        fit=paper_fit(),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig03_linear_rheology.png",
               caption="../report/paper_dem_fig03.rst", category="Paper figures"),
    params:
        cases=lambda w, input: paper_flag("--cases", input.steady),
        fit=lambda w, input: paper_flag("--fit", input.fit),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig03_linear_rheology.log",
    shell:
        "python -m reproduce figure fig03_linear_rheology --e-n " + PAPER_E_N +
        " {params.cases} {params.fit} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig03, paper_once))


rule paper_fig04:
    input:
        summaries=paper_linear_runs("summary.json"),
        timeseries=paper_linear_runs("timeseries.csv"),
        profiles=paper_linear_runs("profiles.csv"),
        parameters=paper_linear_parameters(),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig04_parez_numerical.png",
               caption="../report/paper_dem_fig04.rst", category="Paper figures"),
    params:
        runs=lambda w, input: paper_flag("--runs", input.summaries),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig04_parez_numerical.log",
    shell:
        "python -m reproduce figure fig04_parez_numerical {params.runs} --theta 24"
        " --out {output} 2> {log}"


FIGURES.append((rules.paper_fig04, paper_once))


rule paper_fig16:
    input:
        case=paper_case(42.0),
        bed=paper_bed(),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig16_bed_snapshots.png",
               caption="../report/paper_dem_fig16.rst", category="Paper figures"),
    params:
        bed=lambda w, input: paper_flag("--bed", input.bed),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig16_bed_snapshots.log",
    shell:
        "python -m reproduce figure fig16_bed_snapshots {input.case} {params.bed}"
        " --paper-angle 42 --out {output} 2> {log}"


FIGURES.append((rules.paper_fig16, paper_once))


rule paper_fig17:
    input:
        steady=paper_analysis("steady.csv", PAPER_E_N),
        timeseries=paper_analysis("timeseries.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig17_oscillations.png", caption="../report/paper_dem_fig17.rst",
               category="Paper figures"),
    params:
        cases=lambda w, input: paper_flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig17_oscillations.log",
    shell:
        "python -m reproduce figure fig17_oscillations --e-n " + PAPER_E_N +
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig17, paper_once))


rule paper_fig18:
    input:
        steady=paper_analysis("steady.csv", PAPER_E_N),
        bed=paper_bed(),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig18_reynolds.png", caption="../report/paper_dem_fig18.rst",
               category="Paper figures"),
    params:
        cases=lambda w, input: paper_flag("--cases", input.steady),
        bed=lambda w, input: paper_flag("--bed", input.bed),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig18_reynolds.log",
    shell:
        "python -m reproduce figure fig18_reynolds --e-n " + PAPER_E_N +
        " {params.cases} {params.bed} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig18, paper_once))


rule paper_fig19:
    input:
        steady=paper_analysis("steady.csv", PAPER_E_N),
        spectrum=paper_analysis("spectrum.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig19_spectra.png", caption="../report/paper_dem_fig19.rst",
               category="Paper figures"),
    params:
        cases=lambda w, input: paper_flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig19_spectra.log",
    shell:
        "python -m reproduce figure fig19_spectra --e-n " + PAPER_E_N +
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig19, paper_once))


rule paper_fig20:
    input:
        steady=paper_analysis("steady.csv", PAPER_E_N),
        spectrum=paper_analysis("spectrum.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig20_spectra_angles.png",
               caption="../report/paper_dem_fig20.rst", category="Paper figures"),
    params:
        cases=lambda w, input: paper_flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig20_spectra_angles.log",
    shell:
        "python -m reproduce figure fig20_spectra_angles --e-n " + PAPER_E_N +
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig20, paper_once))


rule paper_fig21:
    input:
        steady=paper_analysis("steady.csv", PAPER_E_N),
        code=code_inputs("reproduce"),
    output:
        report("results/paper/fig21_dominant_peaks.png",
               caption="../report/paper_dem_fig21.rst", category="Paper figures"),
    params:
        cases=lambda w, input: paper_flag("--cases", input.steady),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig21_dominant_peaks.log",
    shell:
        "python -m reproduce figure fig21_dominant_peaks --e-n " + PAPER_E_N +
        " {params.cases} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig21, paper_once))
