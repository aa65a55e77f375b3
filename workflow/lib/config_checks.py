"""Checks of the workflow config the JSON schema cannot express, run before any job starts.

Every error is a :class:`ConfigError` whose message starts with the config key it is about.
The DEM time checks are the chute runner's own (``lammps_inputs.params``), with the knobs
of the deck the rules run; the continuum checks load every scene the way ``python -m
continuum run --set ...`` will.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path

import jsonschema
import yaml

from chuteflow.yaml_text import DuplicateKeyError, strict_load, yaml_problem
from continuum.scene import SceneError, check_scene, load_scene
from lammps_inputs.params import DeckInputError, check_report_times, is_multiple

#: Scene keys each continuum run sets itself (from its angle, e_n and continuum.parameters).
RUN_SCENE_KEYS = ("angle", "e_n", "parameters")
#: compare.slip: the base slip of the comparison's scenes (``python -m compare scene --slip``):
#: the DEM's exponential fit, its dense series itself, or none; absent = dem
COMPARE_SLIP = ("dem", "series", "none")


class ConfigError(ValueError):
    """A config value the workflow refuses, named by its key."""


def _non_finite(node: object, key: str):
    if isinstance(node, float) and not math.isfinite(node):
        yield f"{key or '(top)'} = {node}"
    elif isinstance(node, Mapping):
        for name, value in node.items():
            yield from _non_finite(value, f"{key}.{name}" if key else str(name))
    elif isinstance(node, list | tuple):
        for i, value in enumerate(node):
            yield from _non_finite(value, f"{key}[{i}]")


def check_config_files(paths: Iterable[str | Path]) -> None:
    """Each config file Snakemake read, parsed strictly: a key given twice in one mapping
    (which Snakemake's own reading lets the last one win) is refused, naming both lines."""
    for path in paths:
        try:
            strict_load(Path(path).read_text())
        except DuplicateKeyError as err:
            raise ConfigError(f"config file {path}{yaml_problem(err)}") from None


def check_finite(config: Mapping) -> None:
    """Refuse NaN and infinite numbers anywhere (YAML ``.nan``/``.inf`` pass a schema's
    ``minimum``/``maximum``: every comparison with NaN is false)."""
    bad = list(_non_finite(config, ""))
    if bad:
        raise ConfigError(f"config key {', '.join(bad)}: must be a finite number")


def _key(path: Iterable[object]) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top)"


def check_schema(config: Mapping, schema_path: Path) -> None:
    """The JSON schema, with one short message naming the key (and what the key is)."""
    schema = strict_load(Path(schema_path).read_text())
    error = jsonschema.exceptions.best_match(
        jsonschema.Draft202012Validator(schema).iter_errors(config))
    if error is None:
        return
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(allowed))
        where = _key(error.absolute_path)
        key = _key([*error.absolute_path, extra[0]])
        raise ConfigError(f"config key {key}: unknown key; allowed keys "
                          f"{'at the top level' if where == '(top)' else 'in ' + where}: "
                          f"{', '.join(allowed)}")
    what = error.schema.get("description") if isinstance(error.schema, Mapping) else None
    raise ConfigError(f"config key {_key(error.absolute_path)}: {error.message}"
                      + (f" ({what})" if what else ""))


#: The keys of ``dem.t_final: auto`` (each case runs a multiple of its predicted time to
#: steady state, ``python -m continuum predict-steady``), with what each must be.
AUTO_KEYS = {"t_final_factor": "t_final / the predicted time to steady state, > 0",
             "t_final_min": "shortest run, sqrt(d/g)", "t_final_cap": "longest run, sqrt(d/g)",
             "report_fractions": "report times as fractions of t_final, increasing, in (0, 1]"}


def _check_fixed_times(dem: Mapping, n_snap: int, snap_dt: float, series_dt: float,
                       dt: float) -> None:
    window = (n_snap - 1) * snap_dt
    t_final = dem["t_final"]
    if isinstance(t_final, bool) or not isinstance(t_final, int | float):
        raise ConfigError(f"config key dem.t_final = {t_final!r}: must be a number or 'auto'")
    t_final = float(t_final)
    if not is_multiple(t_final, series_dt):
        raise ConfigError(f"config key dem.t_final = {t_final:g}: must be a multiple of the "
                          f"series spacing series_dt = {series_dt:g} (chute.in)")
    if t_final < window * (1 - 1e-12):
        raise ConfigError(f"config key dem.t_final = {t_final:g}: shorter than one dump window "
                          f"({n_snap} snapshots {snap_dt:g} apart: {window:g})")
    if not isinstance(dem["report_times"], list | tuple):
        raise ConfigError(f"config key dem.report_times = {dem['report_times']!r}: a list of "
                          "times ('auto' only with dem.t_final: auto)")
    try:
        check_report_times(dem["report_times"], t_final, n_snap, snap_dt, dt)
    except DeckInputError as err:
        raise ConfigError(f"config key dem.report_times = {list(dem['report_times'])}: "
                          f"{err}") from None


def _check_auto_times(dem: Mapping, n_snap: int, snap_dt: float, series_dt: float,
                      dt: float) -> None:
    """Every plan ``python -m continuum predict-steady`` can make (t_final anywhere in
    [t_final_min, t_final_cap]) passes the runner's checks: the report windows only move
    apart as t_final grows, so the shortest and the longest run are checked."""
    from continuum.time_to_steady import plan_run  # lazy: the solver, only with dem.t_final: auto

    if dem.get("report_times") != "auto":
        raise ConfigError(f"config key dem.report_times = {dem.get('report_times')!r}: must "
                          "be 'auto' with dem.t_final: auto (the times follow each run's "
                          "length: dem.report_fractions)")
    for key, what in AUTO_KEYS.items():
        if key not in dem:
            raise ConfigError(f"config key dem.{key}: missing; dem.t_final: auto needs it "
                              f"({what})")
    for key in ("t_final_factor", "t_final_min", "t_final_cap"):
        value = dem[key]
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise ConfigError(f"config key dem.{key} = {value!r}: must be a number > 0 "
                              f"({AUTO_KEYS[key]})")
        if key != "t_final_factor" and not is_multiple(float(value), series_dt):
            raise ConfigError(f"config key dem.{key} = {value:g}: must be a multiple of the "
                              f"series spacing series_dt = {series_dt:g} (chute.in)")
    t_min, cap = float(dem["t_final_min"]), float(dem["t_final_cap"])
    if t_min > cap:
        raise ConfigError(f"config key dem.t_final_min = {t_min:g}: exceeds dem.t_final_cap = "
                          f"{cap:g}")
    _check_case_caps(dem, t_min, series_dt)
    fractions = dem["report_fractions"]
    if (not isinstance(fractions, list | tuple) or not fractions
            or any(isinstance(f, bool) or not isinstance(f, int | float) for f in fractions)
            or any(b <= a for a, b in zip(fractions, fractions[1:], strict=False))):
        raise ConfigError(f"config key dem.report_fractions = {fractions!r}: must be a "
                          "non-empty increasing list of numbers in (0, 1]")
    for t_final in (t_min, cap):
        try:
            plan = plan_run(t_final, 1.0, t_min, cap, fractions, n_snap, snap_dt, series_dt)
            check_report_times(plan.report_times, plan.t_final, n_snap, snap_dt, dt)
        except (ValueError, DeckInputError) as err:
            raise ConfigError(f"config key dem.report_fractions = {list(fractions)} with "
                              f"t_final = {t_final:g}: {err}") from None


def _check_case_caps(dem: Mapping, t_min: float, series_dt: float) -> None:
    """The caps of the dem.cases entries that set their own ``t_final_cap`` (a steep case
    that needs longer than the rest): each a number >= dem.t_final_min on the series grid,
    and no case given two caps by two entries. (Their plans need no check of their own: the
    report windows only move apart as t_final grows from t_final_min.)"""
    seen = {}
    for k, case in enumerate(dem.get("cases", [])):
        if "t_final_cap" not in case:
            continue
        key = f"dem.cases[{k}].t_final_cap"
        value = case["t_final_cap"]
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise ConfigError(f"config key {key} = {value!r}: must be a number > 0 (this "
                              "entry's longest run, sqrt(d/g))")
        if not is_multiple(float(value), series_dt):
            raise ConfigError(f"config key {key} = {value:g}: must be a multiple of the series "
                              f"spacing series_dt = {series_dt:g} (chute.in)")
        if float(value) < t_min:
            raise ConfigError(f"config key {key} = {value:g}: below dem.t_final_min = "
                              f"{t_min:g}")
    for k, case in enumerate(dem.get("cases", [])):
        for angle in case["angles"]:
            cap = float(case.get("t_final_cap", dem["t_final_cap"]))
            where = (float(case["e_n"]), float(angle))
            if where in seen and seen[where][1] != cap:
                raise ConfigError(
                    f"config key dem.cases[{k}]: e_n {where[0]:g} at {where[1]:g} deg is also "
                    f"in dem.cases[{seen[where][0]}], with another t_final_cap ("
                    f"{cap:g} against {seen[where][1]:g})")
            seen.setdefault(where, (k, cap))


def check_dem_times(dem: Mapping, knobs: Mapping[str, str]) -> None:
    """dem.t_final and dem.report_times on the chute deck's grids (``knobs``: its defaults):
    t_final a multiple of series_dt and at least one dump window long; the report times as
    the runner requires them (``check_report_times``: multiples of snap_dt, increasing, each
    window of n_snap snapshots inside [0, t_final] and after the previous one). With
    ``t_final: auto`` (and ``report_times: auto``) the same for every plan the keys of
    :data:`AUTO_KEYS` allow."""
    n_snap, snap_dt = int(float(knobs["n_snap"])), float(knobs["snap_dt"])
    series_dt, dt = float(knobs["series_dt"]), float(knobs["dt"])
    if dem["t_final"] == "auto":
        _check_auto_times(dem, n_snap, snap_dt, series_dt, dt)
    else:
        capped = [k for k, c in enumerate(dem.get("cases", [])) if "t_final_cap" in c]
        if capped:
            raise ConfigError(f"config key dem.cases[{capped[0]}].t_final_cap: only with "
                              "dem.t_final: auto (a fixed t_final is every case's length)")
        _check_fixed_times(dem, n_snap, snap_dt, series_dt, dt)


#: dem.movie's defaults: a snapshot every 0.5 from the start to t = 60
MOVIE_DEFAULTS = {"every": 0.5, "from": 0.0, "to": 60.0}


def movie_plan(movie: Mapping, knobs: Mapping[str, str]) -> dict[str, float | int]:
    """The movie run of ``dem.movie`` on the chute deck's grids (``knobs``: its defaults): a run
    to ``to`` with one dump window of ``n_snap`` snapshots ``every`` apart ending there, so the
    first is at ``from``. Refused by key: ``to`` not after ``from``, ``to - from`` not a whole
    number of ``every``, ``every`` off the time step, ``to`` off the series spacing."""
    every, start, end = (float(movie.get(k, MOVIE_DEFAULTS[k])) for k in ("every", "from", "to"))
    series_dt, dt = float(knobs["series_dt"]), float(knobs["dt"])
    if end <= start:
        raise ConfigError(f"config key dem.movie.to = {end:g}: must come after dem.movie.from = "
                          f"{start:g}")
    frames = (end - start) / every
    if abs(frames - round(frames)) > 1e-9 * max(1.0, frames):
        raise ConfigError(f"config key dem.movie.every = {every:g}: to - from = {end - start:g} "
                          "must be a whole number of it")
    if not is_multiple(end, series_dt):
        raise ConfigError(f"config key dem.movie.to = {end:g}: must be a multiple of the series "
                          f"spacing series_dt = {series_dt:g} (chute.in)")
    n_snap = int(round(frames)) + 1
    try:
        check_report_times([end], end, n_snap, every, dt)
    except DeckInputError as err:
        raise ConfigError(f"config key dem.movie: {err}") from None
    return {"t_final": end, "n_snap": n_snap, "snap_dt": every}


#: fewest sampled runs of an uncertainty band: the standard error of an estimated 16 %
#: quantile is sqrt(0.16 * 0.84 / n) / pdf(z_0.16) = 1.5 sigma / sqrt(n), 0.38 sigma at n = 16
#: (and the 2.5 % quantile is then interpolated between the two lowest runs)
MIN_BAND_SAMPLES = 16


def band_samples(compare: Mapping) -> int:
    """compare.band_samples (absent: 0, no band): 0, or at least MIN_BAND_SAMPLES runs."""
    value = compare.get("band_samples", 0)
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ConfigError(f"config key compare.band_samples = {value!r}: must be an integer "
                          f">= 0 (0 = no uncertainty band)")
    if 0 < value < MIN_BAND_SAMPLES:
        raise ConfigError(f"config key compare.band_samples = {value}: too few runs for a "
                          f"band's 16-84 % and 2.5-97.5 % quantiles; give 0 (no band) or at "
                          f"least {MIN_BAND_SAMPLES}")
    return value


def _yaml_text(value: object) -> str:
    return yaml.safe_dump(value, default_flow_style=True, width=1 << 30).strip() \
        .removesuffix("...").strip()


def override_settings(overrides: Mapping[str, object]) -> list[str]:
    """``continuum.overrides`` as ``--set`` values ``key=value``, each value written so that
    the continuum's YAML reading gives it back unchanged."""
    settings = []
    for key, value in sorted(overrides.items()):
        if key in RUN_SCENE_KEYS:
            raise ConfigError(
                f"config key continuum.overrides.{key}: set by each run (continuum.runs[].angles,"
                " continuum.runs[].e_n, continuum.parameters), not an override")
        text = _yaml_text(value)
        if strict_load(text) != value:
            raise ConfigError(f"config key continuum.overrides.{key} = {value!r}: cannot be "
                              "passed as one --set value")
        settings.append(f"{key}={text}")
    return settings


def compare_slip(config: Mapping) -> str:
    """``compare.slip`` (default ``dem``), one of :data:`COMPARE_SLIP`."""
    value = (config.get("compare") or {}).get("slip", "dem")
    if not isinstance(value, str) or value not in COMPARE_SLIP:
        raise ConfigError(f"config key compare.slip = {value!r}: allowed "
                          f"{', '.join(COMPARE_SLIP)} (the DEM's fit, its dense series, none)")
    return value


def check_continuum(config: Mapping, scene_dir: Path, root: str = "results") -> list[str]:
    """Load every continuum run's scene (template + run settings + overrides) as the rule
    will, and the comparison's template; return the override settings. With
    ``continuum.parameters: dem`` the fit is made later: everything but it is checked."""
    continuum = config["continuum"]
    source = str(continuum["parameters"])
    if source not in ("paper", "dem") and not Path(source).is_file():
        raise ConfigError(f"config key continuum.parameters = '{source}': file not found "
                          "(give 'paper', 'dem' or the path of a parameter file)")
    settings = override_settings(continuum.get("overrides") or {})
    compare_slip(config)
    template = scene_dir / f"{config['compare']['scene']}.yaml"
    try:
        load_scene(template)
    except SceneError as err:
        raise ConfigError(f"config key compare.scene: {template}: {err}") from None
    size = config["dem"]["size"]
    for i, run in enumerate(continuum["runs"]):
        template = scene_dir / f"{run['scene']}.yaml"
        e_n = float(run["e_n"])
        check = load_scene
        used = source
        if source == "dem":
            check, used = check_scene, f"{root}/analysis/en{e_n:g}/{size}/fit.yaml"
        for angle in run["angles"]:
            base = [("angle", angle), ("e_n", e_n), ("parameters", used)]
            where = f"continuum.runs[{i}] (scene {run['scene']}, e_n {e_n:g}, angle {angle:g})"
            try:
                check(template, base)
            except SceneError as err:
                raise ConfigError(f"config key {where}: {err}") from None
            try:
                check(template, [*base, *settings])
            except SceneError as err:
                raise ConfigError(f"config key continuum.overrides, in {where}: {err}") from None
    return settings
