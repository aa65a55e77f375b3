"""Which cases each DEM-against-continuum paper figure (Figs. 5-15, paper_compare.smk) reads,
and its command-line arguments."""


import paper_compare_cases  # noqa: E402  (workflow/lib, put on sys.path by common.smk)

PAPER_COMPARE = {
    "fig05_profiles_24deg": {"e_n": 0.5, "dem": {"nearest": [24]}, "solid": "twin:jfp"},
    "fig06_series_jfp_low": {"e_n": 0.5, "dem": {"range": [16, 28]}, "solid": "twin:jfp"},
    "fig07_series_jfp_high": {"e_n": 0.5, "dem": {"range": [30, 36]}, "solid": "twin:jfp"},
    "fig08_slip": {"e_n": 0.5, "dem": {"nearest": [32, 36]}},
    "fig09_profiles_28deg": {"e_n": 0.5, "dem": {"nearest": [28]}, "solid": "twin:compare",
                             "dashed": "twin:jfp"},
    "fig10_series_mk": {"e_n": 0.5, "dem": {"nearest": [20, 24, 28]}, "solid": "twin:compare",
                        "dashed": "twin:jfp"},
    "fig11_mk_36deg": {"e_n": 0.5, "dem": {"nearest": [36], "range": [32, 40]},
                       "solid": "twin:compare", "dashed": "twin:jfp"},
    "fig12_series_en01": {"e_n": 0.1, "dem": {"nearest": [34, 38, 42], "range": [20, 42]},
                          "solid": "twin:compare"},
    "fig13_constant_h": {"e_n": 0.5, "runs": [20, 24, 28, 32, 36], "solid": "run:mk_n1",
                         "dashed": "run:mk_const_h"},
    "fig14_constant_h_profiles": {"e_n": 0.5, "runs": [36], "solid": "run:mk_n1",
                                  "dashed": "run:mk_const_h"},
    "fig15_n1": {"e_n": 0.5, "runs": [20, 24, 28, 30, 32], "solid": "run:mk_n1",
                 "dashed": "run:mk_no_n1"},
}
#: the files `python -m reproduce figure` reads of a DEM case and of a continuum run
PAPER_DEM_TABLES = ("steady.csv", "layer.csv", "timeseries.csv", "profiles.csv")
PAPER_RUN_FILES = ("summary.json", "timeseries.csv", "profiles.csv")


def paper_dem_angles(name):
    """(e_n, the DEM angles) a figure reads."""
    spec = PAPER_COMPARE[name]
    e_n = fmt(spec["e_n"])
    if "dem" not in spec:
        return e_n, []
    available = [a for e, a in dem_cases() if e == e_n]
    return e_n, paper_compare_cases.pick(available, spec["dem"])


def paper_line_folders(name, role):
    """The continuum run folders of a figure's solid or dashed lines."""
    spec = PAPER_COMPARE[name]
    if role not in spec:
        return []
    kind, scene = spec[role].split(":")
    e_n, angles = paper_dem_angles(name)
    if kind == "twin":
        scene = config["compare"]["scene"] if scene == "compare" else scene
        size = config["dem"]["size"]
        return [f"results/compare/{scene}/en{e_n}/{size}/theta{a}/continuum" for a in angles]
    available = [a for s, e, a in continuum_runs() if s == scene and e == e_n]
    return [f"results/continuum/{scene}/en{e_n}/theta{a}"
            for a in paper_compare_cases.exact(available, spec["runs"])]


def paper_dem_folders(name):
    e_n, angles = paper_dem_angles(name)
    return [f"results/analysis/en{e_n}/{config['dem']['size']}/theta{a}" for a in angles]


def paper_compare_inputs(name):
    """Every file the figure reads, by role (dem, solid, dashed)."""
    inputs = {"dem": [f"{d}/{n}" for d in paper_dem_folders(name) for n in PAPER_DEM_TABLES]}
    for role in ("solid", "dashed"):
        inputs[role] = [f"{d}/{n}" for d in paper_line_folders(name, role)
                        for n in PAPER_RUN_FILES]
    return inputs


def paper_compare_args(name):
    """--dem / --solid / --dashed with one file per case (a flag without files is left out)."""
    groups = [("--dem", [f"{d}/steady.csv" for d in paper_dem_folders(name)])]
    groups += [(f"--{role}", [f"{d}/summary.json" for d in paper_line_folders(name, role)])
               for role in ("solid", "dashed")]
    return " ".join(f"{flag} {' '.join(files)}" for flag, files in groups if files)


def paper_compare_once():
    """A figure without wildcards: made once."""
    return [{}]
