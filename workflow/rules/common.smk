"""Target lists, config checks, what each rule runs (decks, code) and the one formatting
function for float wildcards (1 and 1.0 -> '1')."""

import shlex
import sys
from functools import cache
from pathlib import Path

sys.path.insert(0, str(Path(workflow.basedir) / "workflow" / "lib"))

import config_checks  # noqa: E402
import fit_notes  # noqa: E402
import paper_cases  # noqa: E402
import paper_figures  # noqa: E402
import parse_memo  # noqa: E402
import provenance  # noqa: E402
import results_root  # noqa: E402

#: Our packages as the rules' `python -m` imports them from the working directory.
PACKAGES = provenance.locate_packages(
    ("chuteflow", "lammps_inputs", "continuum", "analysis", "compare", "reproduce"))


#: This run's results folder: results/ for config/config.yaml on LAMMPS, results-<config>[-<engine>]/
#: otherwise, so runs of different config files and engines never replace each other's files.
RESULTS = results_root.results_root(workflow.overwrite_configfiles or [],
                                    (config.get("dem") or {}).get("engine", "lammps"), Path.cwd())


def results_path(path):
    """``path`` (wildcards kept as they are) under this run's results folder."""
    return f"{RESULTS}/{path}"


def fmt(value):
    """Canonical wildcard text of a number: '%g', so 28, 28.0 and '28' give one path."""
    return f"{float(value):g}"


def check_scene(name, key):
    """``name`` if config/scenes/<name>.yaml exists (in the working directory, where the rules
    read it), else an error naming the config ``key`` and the folder looked in."""
    folder = Path("config/scenes")
    if not folder.is_dir():
        raise ValueError(
            f"config key {key}: scene '{name}': no folder config/scenes in the working directory "
            f"{Path.cwd()}; run snakemake in the project's folder or pass --directory <it>")
    if not (folder / f"{name}.yaml").is_file():
        known = sorted(p.stem for p in folder.glob("*.yaml"))
        raise ValueError(f"config key {key}: unknown scene '{name}' (no {folder.resolve()}/"
                         f"{name}.yaml); known scenes: {', '.join(known)}")
    return name


def fit_file(e_n, size):
    """This workflow's own rheology fit of one (e_n, bed size)."""
    return results_path(f"analysis/en{e_n}/{size}/fit.yaml")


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
    """Every file of every continuum run (its figures are figure_targets())."""
    return [results_path(f"continuum/{s}/en{e}/theta{a}/{name}")
            for s, e, a in sorted(set(continuum_runs())) for name in CONTINUUM_FILES]


#: (figure rule, its wildcards) of every figure: each figure rule's file adds its rule here
#: right after it (FIGURES.append((rules.<name>, <one of the *_wildcards below>))), so
#: `rule all` makes every figure the config asks for, with no target written elsewhere.
FIGURES = []


def figure_targets():
    """The output of every figure rule, once per set of its wildcards in the config."""
    return sorted({str(rule.output[0]).format(**w) for rule, wildcards in FIGURES
                   for w in wildcards()})


def no_wildcards():
    """The wildcards of a figure made once: none."""
    return [{}]


def continuum_wildcards():
    """{scene, en} of every continuum (scene, e_n)."""
    return [{"scene": s, "en": e} for s, e in sorted({(s, e) for s, e, _ in continuum_runs()})]


def dem_seeds():
    """The seeds of the realisations: dem.seed first, then dem.seeds (without it)."""
    first = config["dem"]["seed"]
    return [first, *(k for k in dict.fromkeys(config["dem"].get("seeds", [])) if k != first)]


def realisation_beds():
    """The {size} wildcard of every realisation: the bed size for dem.seed, and
    ``<size>/seed<k>`` for each further seed (its folders nest in the first one's)."""
    size = config["dem"]["size"]
    return [size, *(f"{size}/seed{k}" for k in dem_seeds()[1:])]


def dem_case_wildcards():
    """{en, size, theta} of every DEM case, on every realisation's bed."""
    return [{"en": e, "size": bed, "theta": a} for e, a in sorted(set(dem_cases()))
            for bed in realisation_beds()]


def dem_e_n_wildcards():
    """{en, size} of every e_n of the DEM grid."""
    size = config["dem"]["size"]
    return [{"en": e, "size": size} for e in sorted({e for e, _ in dem_cases()})]


def ensemble_wildcards():
    """{en, size} of every e_n when dem.seeds asks for realisations (else none)."""
    return dem_e_n_wildcards() if len(dem_seeds()) > 1 else []


def compare_wildcards():
    """{scene, en, size} of every e_n of the DEM grid, with the comparison's scene."""
    scene = check_scene(config["compare"]["scene"], "compare.scene")
    return [{"scene": scene, **w} for w in dem_e_n_wildcards()]


#: The files `python -m continuum run` writes into one run folder.
CONTINUUM_FILES = ("timeseries.csv", "profiles.csv", "summary.json")


def compare_fit_file(wildcards):
    """The DEM comparison takes this workflow's own fit when compare.parameters is 'dem'."""
    if config["compare"]["parameters"] == "dem":
        return [fit_file(wildcards.en, wildcards.size)]
    return []


def compare_fit_source(wildcards):
    return first_or_paper(compare_fit_file(wildcards))


def compare_continuum_files(wildcards, name="summary.json"):
    """File ``name`` of the comparison's continuum run of every angle of one e_n."""
    root = results_path(f"compare/{wildcards.scene}/en{wildcards.en}/{wildcards.size}")
    return [
        f"{root}/theta{a}/continuum/{name}"
        for e, a in sorted(set(dem_cases()))
        if e == wildcards.en
    ]


def continuum_parameter_file(wildcards):
    """The parameter file a run reads: this workflow's own fit (``dem``, made by a rule), the
    user's file (an input whose modification time alone reruns nothing; its content hash,
    ``continuum_parameter_digest``, is a params entry), none for the paper's table."""
    source = config["continuum"]["parameters"]
    if source == "dem":
        return [fit_file(wildcards.en, config["dem"]["size"])]
    return [] if source == "paper" else [ancient(source)]


def continuum_parameter_digest(wildcards):
    """Hash of the user's parameter file as parsed (comments do not count); '' otherwise."""
    source = config["continuum"]["parameters"]
    return "" if source in ("dem", "paper") else _yaml_digest(source)


@cache
def paper_study():
    """The config's cases, runs and files as the paper's figures read them."""
    return paper_figures.Study(
        cases=tuple(dem_cases()),
        size=config["dem"]["size"],
        runs=tuple(continuum_runs()),
        compare_scene=config["compare"]["scene"],
        fit_file=fit_file,
        parameter_files=lambda e_n: continuum_parameter_file(paper_cases.wildcards(en=e_n)),
        root=RESULTS,
    )


def continuum_parameter_source(wildcards):
    return shlex.quote(f"parameters={first_or_paper(continuum_parameter_file(wildcards))}")


def continuum_overrides():
    """continuum.overrides as --set options (checked by check_config before any job)."""
    settings = config_checks.override_settings(config["continuum"].get("overrides") or {})
    return " ".join(f"--set {shlex.quote(s)}" for s in settings)


def continuum_angles(wildcards, name="timeseries.csv"):
    """File ``name`` of every run of one (scene, e_n) figure."""
    return [
        results_path(f"continuum/{s}/en{e}/theta{a}/{name}")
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
    """Every result of the DEM side but its figures (figure_targets()), so a deleted one is
    made again: per case its analysis tables (on every realisation's bed, and their ensemble),
    comparison scene and continuum run; per e_n the fit and its forecast."""
    size = config["dem"]["size"]
    scene = check_scene(config["compare"]["scene"], "compare.scene")
    cases = sorted(set(dem_cases()))
    targets = []
    for e, a in cases:
        for bed in realisation_beds():
            targets.extend(case_tables(results_path(f"analysis/en{e}/{bed}/theta{a}")).values())
        if len(dem_seeds()) > 1:
            targets.append(results_path(f"analysis/en{e}/{size}/ensemble/theta{a}/steady.csv"))
        compare = results_path(f"compare/{scene}/en{e}/{size}/theta{a}")
        targets.append(f"{compare}/scene.yaml")
        targets.extend(f"{compare}/continuum/{name}" for name in CONTINUUM_FILES)
    for e_n in sorted({e for e, _ in cases}):
        targets.append(fit_file(e_n, size))
        targets.append(results_path(f"analysis/en{e_n}/{size}/fit_forecast.csv"))
        targets.append(results_path(f"analysis/en{e_n}/{size}/points.csv"))
        if e_n in {e for e, _ in rheometer_cases()}:
            targets.append(results_path(f"analysis/en{e_n}/{size}/locality.csv"))
    for e_n in sorted({e for e, _ in rheometer_cases()}):
        targets.append(rheometer_table(e_n))
    return targets + movie_targets()


def movie_targets():
    """The mp4 of every angle of dem.movie (none without the key: nothing is run for it)."""
    movie = config["dem"].get("movie")
    if not movie:
        return []
    size, e_n = config["dem"]["size"], fmt(movie["e_n"])
    return [results_path(f"movie/en{e_n}/{size}/theta{fmt(a)}.mp4") for a in movie["angles"]]


@cache
def movie_plan():
    """dem.movie on the LAMMPS chute deck's grids (config_checks.movie_plan: t_final, n_snap,
    snap_dt), checked once, before any job starts."""
    return config_checks.movie_plan(config["dem"]["movie"],
                                    provenance.deck_defaults(deck_files("chute.in", "lammps")))


def movie_flags(wildcards=None):
    """The chute runner's flags of the movie run: t_final, one report window of regular
    snapshots."""
    plan = movie_plan()
    return (f"--t-final {plan['t_final']:g} --report-times {plan['t_final']:g}"
            f" --var n_snap={plan['n_snap']} --var snap_dt={plan['snap_dt']:g}")


def dem_case_files(wildcards, name, bed=None):
    """Analysis table ``name`` of every angle of one e_n (on the bed of {size}, or ``bed``)."""
    return [
        results_path(f"analysis/en{e}/{bed or wildcards.size}/theta{a}/{name}")
        for e, a in sorted(set(dem_cases()))
        if e == wildcards.en
    ]


def dem_steady_files(wildcards):
    """The steady.csv of every angle of one e_n: the input of its rheology fit (with further
    seeds, the ensembles of the realisations of each case)."""
    if len(dem_seeds()) > 1 and wildcards.size == config["dem"]["size"]:
        return [results_path(f"analysis/en{e}/{wildcards.size}/ensemble/theta{a}/steady.csv")
                for e, a in sorted(set(dem_cases())) if e == wildcards.en]
    return dem_case_files(wildcards, "steady.csv")


def realisation_steady_files(wildcards):
    """The steady.csv of one case (e_n, angle) on every realisation's bed."""
    return [results_path(f"analysis/en{wildcards.en}/{bed}/theta{wildcards.theta}/steady.csv")
            for bed in realisation_beds()]


#: The tables `python -m analysis case` writes into one case folder.
CASE_TABLES = ("profiles", "timeseries", "spectrum", "steady", "layer")


def case_tables(folder):
    """``{name: path}`` of the case tables in ``folder`` (wildcards kept)."""
    return {name: f"{folder}/{name}.csv" for name in CASE_TABLES}


wildcard_constraints:
    en=r"[0-9.]+",
    theta=r"[0-9.]+",
    scene=r"[A-Za-z0-9_]+",
    size=r"[a-z]+(/seed[0-9]+)?",


def dem_engine():
    """The DEM engine of the config: lammps (default) or liggghts."""
    return config["dem"].get("engine", "lammps")


@cache
def deck_files(deck, engine=None):
    """The decks a run of ``deck`` reads, for the config's engine (or ``engine``: the rheometer
    is LAMMPS's only) and runner switches.

    LIGGGHTS runs its twins in lammps_inputs/liggghts/; its settle starts from LAMMPS's bed of
    the same seed (settle.in, then export_bed.in), so those decks count too.
    """
    switches = {"stress": int(config["dem"]["stress"]), "chunks": int(config["dem"]["chunks"])}
    root = PACKAGES["lammps_inputs"]
    if (engine or dem_engine()) == "lammps":
        return tuple(provenance.deck_files(root, deck, switches))
    files = provenance.deck_files(root / "liggghts", deck, switches)
    if deck == "settle.in":
        files = [*provenance.deck_files(root, deck, switches),
                 *provenance.deck_files(root / "liggghts", "export_bed.in", switches), *files]
    return tuple(dict.fromkeys(files))


def deck_inputs(deck, engine=None):
    """The decks as inputs whose modification time alone never reruns anything."""
    return ancient([provenance.as_input(p) for p in deck_files(deck, engine)])


@cache
def deck_digest(deck, engine=None):
    """Hash of the decks without comments: a params entry, so an edited value reruns."""
    return provenance.deck_hash(deck_files(deck, engine))


#: Closures, hashes and checks kept between invocations under the content of what made them.
PARSE_MEMO = parse_memo.ParseMemo(Path(".snakemake/chuteflow_parse_memo.json"))


@cache
def code_key():
    """Content hash of our packages and of the code that follows their imports."""
    return parse_memo.content_key(
        {name: str(path) for name, path in PACKAGES.items()}, provenance.COMMAND_ENTRIES,
        folders=PACKAGES.values(), files=[Path(provenance.__file__)])


@cache
def code_files(command):
    """The Python modules (and package data) ``python -m <command>`` runs."""
    package = command.split(".")[0]
    entries = provenance.COMMAND_ENTRIES.get(command)
    files = PARSE_MEMO.get(f"closure {command}", code_key(), lambda: [
        str(p) for p in provenance.module_closure(PACKAGES, package, entries)])
    return tuple(Path(p) for p in files)


@cache
def _code_paths(command):
    return tuple(provenance.as_input(p) for p in code_files(command))


def code_inputs(command):
    """The modules ``python -m <command>`` runs, as inputs whose modification time alone never
    reruns anything (their hash, code_digest, is a params entry)."""
    return ancient(list(_code_paths(command)))


@cache
def code_digest(command):
    """Hash of the code without comments and docstrings: a params entry, so an edit reruns."""
    return PARSE_MEMO.get(f"digest {command}", code_key(),
                          lambda: provenance.source_hash(code_files(command), PACKAGES))


def scene_input(pattern):
    """A scene file (``config/scenes/{scene}.yaml``) as an input whose modification time alone
    never reruns anything: its content hash (``scene_digest``) is a params entry."""
    return ancient(pattern)


@cache
def _yaml_digest(path):
    return provenance.yaml_hash(Path(path))


def scene_digest(pattern):
    """Hash of the scene file's content without comments (a params entry): an edited value
    reruns, a comment does not."""
    return lambda wildcards: _yaml_digest(pattern.format(**wildcards))


def check_config():
    """The whole config, before any job starts: finite numbers, the schema (unknown keys
    refused), scenes, the DEM time grid, every continuum scene with its overrides."""
    config_checks.check_config_files(workflow.configfiles)
    config_checks.check_finite(config)
    config_checks.check_schema(config, Path(workflow.basedir) / "workflow/schemas/config.schema.yaml")
    for i, run in enumerate(config["continuum"]["runs"]):
        check_scene(run["scene"], f"continuum.runs[{i}].scene")
    check_scene(config["compare"]["scene"], "compare.scene")
    config_checks.check_dem_times(config["dem"], provenance.deck_defaults(deck_files("chute.in")))
    if config["dem"].get("movie"):
        movie_plan()
    check_continuum_scenes()
    check_rheometer_config()


def check_continuum_scenes():
    """Every continuum scene as its rule will load it (config_checks.check_continuum), checked
    anew only when the config, the scenes, a parameter file or our code changed: a passed
    check is kept (PARSE_MEMO), a failing one is never stored and fails every time."""
    source = str(config["continuum"]["parameters"])
    files = [] if source in ("dem", "paper") else [Path(source)]
    key = parse_memo.content_key(code_key(), config, RESULTS, folders=[Path("config/scenes")],
                                 files=files)

    def check():
        config_checks.check_continuum(config, Path("config/scenes"), RESULTS)
        return True

    PARSE_MEMO.get("continuum scenes checked", key, check)


def fit_files():
    size = config["dem"]["size"]
    return [fit_file(e, size) for e in sorted({e for e, _ in dem_cases()})]


def report_unfitted():
    """After a successful run: which laws each fit left out, and why."""
    for line in fit_notes.report(Path(f) for f in fit_files()):
        print(line, file=sys.stderr)


def report_where():
    """The run's last lines: where its results are and the command that makes its report."""
    files = " ".join(shlex.quote(provenance.as_input(Path(f)))
                     for f in workflow.overwrite_configfiles or [])
    again = f" --configfile {files}" if files else ""
    print(f"Results: {RESULTS}/ (the paper's figures and comparison.csv in {RESULTS}/paper/).\n"
          f"Report: snakemake --report {RESULTS}/report.html{again}", file=sys.stderr)


def short_banners():
    """Each job's console banner: its rule, outputs, log and (a cluster rule) its runtime and
    memory request, without the dozens of code and deck files every rule reads (`snakemake
    --summary` and an error's banner still list them)."""
    for each in workflow.rules:
        if each.message:
            continue
        if not each.output:  # `all` and the like, whose inputs are every result
            each.message = f"{each.name}: its targets are made"
            continue
        notes = ["log {log}"] if each.log else []
        if "runtime" in each.resources:  # a cluster rule: what it asks SLURM for
            notes.append("runtime {resources.runtime} min, mem_mb {resources.mem_mb}")
        extra = f" ({'; '.join(notes)})" if notes else ""
        each.message = f"{each.name} -> {{output}}{extra}"


def rheometer_cases():
    """(e_n, target I) pairs of the rheometer section, as canonical wildcard text."""
    for case in config.get("rheometer", {}).get("cases", []):
        for inertial in case["inertial_numbers"]:
            yield fmt(case["e_n"]), fmt(inertial)


def rheometer_folder(e_n):
    """The folder of one e_n's rheometer runs (the cell size and pressure in its path)."""
    section = config["rheometer"]
    return results_path(f"rheometer/en{e_n}/{section['size']}/P{fmt(section['pressure'])}")


def rheometer_runs(wildcards):
    """The run folders of one e_n's rheometer sweep."""
    return [f"{rheometer_folder(e)}/I{i}" for e, i in sorted(set(rheometer_cases()))
            if e == wildcards.en]


def rheometer_table(e_n):
    """The rheometer points of one e_n (analysis of its sweep)."""
    section = config["rheometer"]
    folder = results_path(f"analysis/rheometer/en{e_n}/{section['size']}/P{fmt(section['pressure'])}")
    return f"{folder}/rheometer.csv"


def fit_sources():
    """fit.sources of the config, or None: the fits take the cases' steady.csv."""
    return config.get("fit", {}).get("sources")


def fit_inputs(wildcards):
    """What the fit of one e_n reads: the points of its sources (fit.sources), else the
    steady.csv of every angle."""
    sources = fit_sources()
    if sources is None:
        return {"steady": dem_steady_files(wildcards)}
    files = {}
    if "rheometer" in sources:
        files["rheometer"] = rheometer_table(wildcards.en)
    if {"chute_window", "chute_steady"} & set(sources):
        files["chute"] = results_path(f"analysis/en{wildcards.en}/{wildcards.size}/points.csv")
    return files


def fit_arguments(wildcards, input):
    """The fit command's inputs: steady files, or --points and --sources."""
    sources = fit_sources()
    if sources is None:
        return " ".join(input.steady)
    points = " ".join(input[k] for k in ("rheometer", "chute") if k in input.keys())
    return f"--points {points} --sources {','.join(sources)}"


def check_rheometer_config():
    """Each e_n whose fit takes rheometer points has a rheometer sweep, and the pressure is
    one the contact stiffness can honour (before any job starts)."""
    sources = fit_sources() or []
    swept = {e for e, _ in rheometer_cases()}
    if "rheometer" in sources:
        missing = sorted({e for e, _ in dem_cases()} - swept)
        if missing:
            raise ValueError(f"fit.sources names rheometer but rheometer.cases has no e_n "
                             f"{', '.join(missing)}: add them or drop rheometer from the sources")
    if "rheometer" in config:
        from lammps_inputs.rheometer import check_rigid  # the runner's own check
        from lammps_inputs.params import DeckInputError, deck_knobs

        try:
            check_rigid(float(config["rheometer"]["pressure"]),
                        float(deck_knobs("contact.in")["k_n"]))
        except DeckInputError as err:
            raise ValueError(f"config key rheometer.pressure: {err}") from None


def rheology_points_files(wildcards):
    """The points the rheology figure of one e_n draws: the rheometer's (when swept) and the
    chute cases' windows."""
    files = [results_path(f"analysis/en{wildcards.en}/{wildcards.size}/points.csv")]
    if wildcards.en in {e for e, _ in rheometer_cases()}:
        files.insert(0, rheometer_table(wildcards.en))
    return files


def locality_wildcards():
    """{en, size} of every e_n of the DEM grid that has a rheometer sweep."""
    swept = {e for e, _ in rheometer_cases()}
    return [w for w in dem_e_n_wildcards() if w["en"] in swept]


def rheometer_knobs():
    """The rheometer deck's run-length knobs the config sets (strain, t_min), as --var."""
    section = config.get("rheometer", {})
    return " ".join(f"--var {k}={fmt(section[k])}" for k in ("strain", "t_min") if k in section)
