"""Target lists and the one formatting function for float wildcards (1 and 1.0 -> '1')."""

from pathlib import Path


def fmt(value):
    """Canonical wildcard text of a number: '%g', so 28, 28.0 and '28' give one path."""
    return f"{float(value):g}"


def check_scene(name, key):
    """``name`` if config/scenes/<name>.yaml exists, else an error naming the config ``key``."""
    path = Path("config/scenes") / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in Path("config/scenes").glob("*.yaml"))
        raise ValueError(
            f"config key {key}: unknown scene '{name}'; known scenes: {', '.join(known)}"
        )
    return name


def fit_file(e_n, size):
    """This workflow's own rheology fit of one (e_n, bed size)."""
    return f"results/analysis/en{e_n}/{size}/fit.yaml"


def first_or_paper(files):
    """The parameter source a run is given: its one input file, or the paper's tables."""
    return files[0] if files else "paper"


def continuum_runs():
    """(scene, e_n, angle) triples of the config, scenes checked before any job starts."""
    for run in config["continuum"]["runs"]:
        scene = check_scene(run["scene"], "continuum.runs[].scene")
        for angle in run["angles"]:
            yield scene, fmt(run["e_n"]), fmt(angle)


def continuum_targets():
    runs = sorted(set(continuum_runs()))
    cases = [f"results/continuum/{s}/en{e}/theta{a}/timeseries.csv" for s, e, a in runs]
    figures = sorted({f"results/figures/continuum_{s}_en{e}.png" for s, e, _ in runs})
    return cases + figures


def compare_fit_file(wildcards):
    """The DEM comparison takes this workflow's own fit when compare.parameters is 'dem'."""
    if config["compare"]["parameters"] == "dem":
        return [fit_file(wildcards.en, wildcards.size)]
    return []


def compare_fit_source(wildcards):
    return first_or_paper(compare_fit_file(wildcards))


def compare_continuum_files(wildcards):
    root = f"results/compare/{wildcards.scene}/en{wildcards.en}/{wildcards.size}"
    return [
        f"{root}/theta{a}/continuum/summary.json"
        for e, a in sorted(set(dem_cases()))
        if e == wildcards.en
    ]


def continuum_parameter_file(wildcards):
    """The fit file a run depends on when the config asks for this workflow's own fits."""
    source = config["continuum"]["parameters"]
    if source == "dem":
        return [fit_file(wildcards.en, config["dem"]["size"])]
    return [] if source == "paper" else [source]


def continuum_parameter_source(wildcards):
    return first_or_paper(continuum_parameter_file(wildcards))


def continuum_overrides():
    overrides = config["continuum"].get("overrides", {})
    return " ".join(f"--set {key}={value}" for key, value in sorted(overrides.items()))


def continuum_angles(wildcards):
    """The run folders of one (scene, e_n) figure."""
    return [
        f"results/continuum/{s}/en{e}/theta{a}/timeseries.csv"
        for s, e, a in sorted(set(continuum_runs()))
        if s == wildcards.scene and e == wildcards.en
    ]


def dem_cases():
    """(e_n, angle) pairs of the DEM grid, as canonical wildcard text."""
    for case in config["dem"]["cases"]:
        for angle in case["angles"]:
            yield fmt(case["e_n"]), fmt(angle)


def dem_flags():
    """The chute runner's output switches: only the outputs the config asks for."""
    dem = config["dem"]
    switches = (("--stress", dem["stress"]), ("--chunks", dem["chunks"]))
    return " ".join(flag for flag, on in switches if on)


def dem_targets():
    """Per DEM case its analysis figure; per e_n the fit, its figure and the comparison."""
    size = config["dem"]["size"]
    scene = check_scene(config["compare"]["scene"], "compare.scene")
    cases = sorted(set(dem_cases()))
    figures = [f"results/figures/dem_en{e}_{size}_theta{a}.png" for e, a in cases]
    for e_n in sorted({e for e, _ in cases}):
        figures.append(f"results/figures/rheology_en{e_n}_{size}.png")
        figures.append(f"results/figures/compare_{scene}_en{e_n}_{size}.png")
    return figures


def dem_steady_files(wildcards):
    """The steady.csv of every angle of one e_n: the input of its rheology fit."""
    return [
        f"results/analysis/en{e}/{wildcards.size}/theta{a}/steady.csv"
        for e, a in sorted(set(dem_cases()))
        if e == wildcards.en
    ]


wildcard_constraints:
    en=r"[0-9.]+",
    theta=r"[0-9.]+",
    scene=r"[A-Za-z0-9_]+",
    size=r"[a-z]+",


def check_dem_config():
    """Cross-key checks the schema cannot express, before any job starts."""
    dem = config["dem"]
    late = [t for t in dem["report_times"] if t > dem["t_final"]]
    if late:
        raise ValueError(
            f"config key dem.report_times: {late} lie beyond dem.t_final = {dem['t_final']}; "
            "each report time must be in [5.9, t_final]"
        )


check_dem_config()
