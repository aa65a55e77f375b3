"""Target lists and the one formatting function for float wildcards (1 and 1.0 -> '1')."""

from pathlib import Path


def fmt(value):
    """Canonical wildcard text of a number: '%g', so 28, 28.0 and '28' give one path."""
    return f"{float(value):g}"


def check_scene(name):
    path = Path("config/scenes") / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in Path("config/scenes").glob("*.yaml"))
        raise ValueError(
            f"config key continuum.runs[].scene: unknown scene '{name}'; "
            f"known scenes: {', '.join(known)}"
        )
    return name


def continuum_runs():
    """(scene, e_n, angle) triples of the config, scenes checked before any job starts."""
    for run in config["continuum"]["runs"]:
        scene = check_scene(run["scene"])
        for angle in run["angles"]:
            yield scene, fmt(run["e_n"]), fmt(angle)


def continuum_targets():
    runs = sorted(set(continuum_runs()))
    cases = [f"results/continuum/{s}/en{e}/theta{a}/timeseries.csv" for s, e, a in runs]
    figures = sorted({f"results/figures/continuum_{s}_en{e}.png" for s, e, _ in runs})
    return cases + figures


def continuum_angles(wildcards):
    """The run folders of one (scene, e_n) figure."""
    return [
        f"results/continuum/{s}/en{e}/theta{a}/timeseries.csv"
        for s, e, a in sorted(set(continuum_runs()))
        if s == wildcards.scene and e == wildcards.en
    ]


wildcard_constraints:
    en=r"[0-9.]+",
    theta=r"[0-9.]+",
    scene=r"[A-Za-z0-9_]+",
