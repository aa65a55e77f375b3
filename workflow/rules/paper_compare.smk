"""The paper's figures setting the DEM against the continuum (Figs. 5-15) under results/paper/:
thin rules over `python -m reproduce figure` (reproduce/figures_compare.py).

PAPER_COMPARE (paper_compare_common.smk) says per figure which cases it reads (the selection is
workflow/lib/paper_compare_cases.py): the DEM cases of one e_n at the paper's angles (``nearest``:
the config's nearest angle stands in for a missing one; ``range``: every config angle in it)
and the lines, ``twin:<scene>`` (the comparison's continuum run of each of those DEM cases;
``twin:compare`` is the config's compare.scene) or ``run:<scene>`` (continuum.runs at the
paper angles ``runs``). Each figure says on itself what the config lacks.
"""

include: "paper_compare_common.smk"


rule paper_fig05:
    input:
        unpack(lambda w: paper_compare_inputs("fig05_profiles_24deg")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig05_profiles_24deg.png",
            caption="../report/paper_compare_fig05.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig05_profiles_24deg"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig05_profiles_24deg.log",
    shell:
        "python -m reproduce figure fig05_profiles_24deg {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig05, paper_compare_once))

rule paper_fig06:
    input:
        unpack(lambda w: paper_compare_inputs("fig06_series_jfp_low")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig06_series_jfp_low.png",
            caption="../report/paper_compare_fig06.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig06_series_jfp_low"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig06_series_jfp_low.log",
    shell:
        "python -m reproduce figure fig06_series_jfp_low {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig06, paper_compare_once))

rule paper_fig07:
    input:
        unpack(lambda w: paper_compare_inputs("fig07_series_jfp_high")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig07_series_jfp_high.png",
            caption="../report/paper_compare_fig07.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig07_series_jfp_high"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig07_series_jfp_high.log",
    shell:
        "python -m reproduce figure fig07_series_jfp_high {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig07, paper_compare_once))

rule paper_fig08:
    input:
        unpack(lambda w: paper_compare_inputs("fig08_slip")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig08_slip.png",
            caption="../report/paper_compare_fig08.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig08_slip"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig08_slip.log",
    shell:
        "python -m reproduce figure fig08_slip {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig08, paper_compare_once))

rule paper_fig09:
    input:
        unpack(lambda w: paper_compare_inputs("fig09_profiles_28deg")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig09_profiles_28deg.png",
            caption="../report/paper_compare_fig09.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig09_profiles_28deg"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig09_profiles_28deg.log",
    shell:
        "python -m reproduce figure fig09_profiles_28deg {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig09, paper_compare_once))

rule paper_fig10:
    input:
        unpack(lambda w: paper_compare_inputs("fig10_series_mk")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig10_series_mk.png",
            caption="../report/paper_compare_fig10.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig10_series_mk"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig10_series_mk.log",
    shell:
        "python -m reproduce figure fig10_series_mk {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig10, paper_compare_once))

rule paper_fig11:
    input:
        unpack(lambda w: paper_compare_inputs("fig11_mk_36deg")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig11_mk_36deg.png",
            caption="../report/paper_compare_fig11.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig11_mk_36deg"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig11_mk_36deg.log",
    shell:
        "python -m reproduce figure fig11_mk_36deg {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig11, paper_compare_once))

rule paper_fig12:
    input:
        unpack(lambda w: paper_compare_inputs("fig12_series_en01")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig12_series_en01.png",
            caption="../report/paper_compare_fig12.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig12_series_en01"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig12_series_en01.log",
    shell:
        "python -m reproduce figure fig12_series_en01 {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig12, paper_compare_once))

rule paper_fig13:
    input:
        unpack(lambda w: paper_compare_inputs("fig13_constant_h")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig13_constant_h.png",
            caption="../report/paper_compare_fig13.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig13_constant_h"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig13_constant_h.log",
    shell:
        "python -m reproduce figure fig13_constant_h {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig13, paper_compare_once))

rule paper_fig14:
    input:
        unpack(lambda w: paper_compare_inputs("fig14_constant_h_profiles")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig14_constant_h_profiles.png",
            caption="../report/paper_compare_fig14.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig14_constant_h_profiles"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig14_constant_h_profiles.log",
    shell:
        "python -m reproduce figure fig14_constant_h_profiles {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig14, paper_compare_once))

rule paper_fig15:
    input:
        unpack(lambda w: paper_compare_inputs("fig15_n1")),
        code=code_inputs("reproduce"),
    output:
        report(
            "results/paper/fig15_n1.png",
            caption="../report/paper_compare_fig15.rst",
            category="Paper figures",
        ),
    params:
        args=lambda w: paper_compare_args("fig15_n1"),
        code=code_digest("reproduce"),
    conda:
        "../envs/chuteflow.yaml"
    log:
        "results/logs/paper/fig15_n1.log",
    shell:
        "python -m reproduce figure fig15_n1 {params.args} --out {output} 2> {log}"


FIGURES.append((rules.paper_fig15, paper_compare_once))
