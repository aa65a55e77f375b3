"""Scene: what to compute (angle, e_n, parameter source, effects, numerics, outputs), validated.

A scene is a YAML file or a dict. Every check runs before any work, and every error names the
key and the allowed range. ``--set key=value`` overrides (dotted keys) let one template serve
every angle and restitution coefficient.

Schema (defaults in brackets)::

    angle: 36                 # degrees, in (0, 90)
    e_n: 0.5                  # restitution coefficient, in (0, 1]
    parameters: paper         # 'paper' or a fitted file in the paper_values.yaml schema
    bed: {h_min: 25, phi: <dilatancy phi_max>}   # layer at rest; phi = constant solids fraction
    effects:
      rheology: mk            # a friction law of continuum.laws: linear | jfp | mk
      n1: true                # normal-stress difference f(I) (Eq. 13) on/off
      n1_continuous: true     # single-valued I(gdot) (inertial.py) or the literal switch
      dilatancy: true         # phi(I) (Eq. 10) or constant bed.phi
      dilation: true          # h(t) = h_min phi_max / phi_avg(t) (Algorithm 1) or h = h_min
      slip: none              # none | {exponential: {v_ss, t_s}} | {series: {t: [...], v: [...]}}
                              # | {series: {file: timeseries.csv, bin: 1.0}} (columns t, v_slip
                              # [, n_slip]: continuum/slip.py; bin: width of the time bins
                              # averaged, 0 = as is [0]; the path as given, from the cwd)
    numerics: {elements: 50, rtol: 1e-4, atol: 1e-6, t_final: 1000, report_times: [...],
               regularisation: 1e-6, dt_initial: 1e-4, steady_tol: min(1e-5, rtol),
               stop_at_steady: true,
               max_steps: 20000, newton_tol: 1e-10, max_newton: 15,
               order: 5}   # largest BDF order 1-5: the order varies up to it (NUMERICS.md);
                           # dt_initial is the first step tried: the run starts again with a
                           # smaller one when the second step shows it over the tolerance
    outputs: {profiles: true, progress: true}
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path

import yaml

from chuteflow.yaml_text import strict_load

from .laws import law_names
from .parameters import ParameterError, load_parameters
from .rheology import n1_switch_point
from .slip import Slip, bin_series, read_series_file
from .yaml_files import read_mapping

TOP_KEYS = ("angle", "e_n", "parameters", "bed", "effects", "numerics", "outputs", "name")
EFFECT_DEFAULTS = {
    "rheology": "mk",
    "n1": True,
    "n1_continuous": True,
    "dilatancy": True,
    "dilation": True,
    "slip": "none",
}
MIN_DT = 1e-12  # the smallest step at t <= 1: below it the integrator reports a collapse
NUMERIC_DEFAULTS = {
    "elements": 50,
    "rtol": 1e-4,
    "atol": 1e-6,
    "t_final": 1000.0,
    "report_times": None,
    "regularisation": 1e-6,
    "dt_initial": 1e-4,
    "steady_tol": None,  # min(STEADY_TOL, rtol): a stop never coarser than the steps
    "stop_at_steady": True,
    "max_steps": 20000,
    "newton_tol": 1e-10,
    "max_newton": 15,
    "order": 5,
}
#: The steady-state stop's tolerance at rtol >= 1e-5 (below, rtol itself: at 1e-5 the stop
#: left errors of 2-3.5e-6 in v_avg at 24 deg that no tighter rtol removed, NUMERICS.md).
STEADY_TOL = 1e-5
OUTPUT_DEFAULTS = {"profiles": True, "progress": True}
BED_DEFAULTS = {"h_min": 25.0, "phi": None}


class SceneError(ValueError):
    """Invalid scene: the message names the key and the allowed range."""


@dataclass(frozen=True)
class Scene:
    """A validated scene with its rheology parameters resolved from the parameter source."""

    name: str
    angle: float
    e_n: float
    parameters: str
    h_min: float
    phi_constant: float
    rheology: str
    n1: bool
    n1_continuous: bool
    dilatancy: bool
    dilation: bool
    slip: Slip
    numerics: dict
    outputs: dict
    laws: dict = field(default_factory=dict)  # law name -> parameter dict (only switched-on laws)

    @property
    def mu_params(self) -> dict[str, float]:
        return self.laws[self.rheology]

    @property
    def n1_params(self) -> dict | None:
        """Argument ``n1`` of the inertial-number functions: None when N1 is off."""
        if not self.n1:
            return None
        return dict(self.laws["normal_stress_difference"], continuous=self.n1_continuous)

    @property
    def phi_max(self) -> float:
        return self.laws["dilatancy"]["phi_max"] if self.dilatancy else self.phi_constant


def parse_override(text: str) -> tuple[str, object]:
    """``'numerics.elements=100'`` -> ``('numerics.elements', 100)`` (value parsed as YAML)."""
    if "=" not in text:
        raise SceneError(f"--set '{text}': expected key=value, e.g. --set angle=36")
    key, value = text.split("=", 1)
    key = key.strip()
    if not key:
        raise SceneError(f"--set '{text}': empty key")
    if not value.strip():
        return key, ""
    try:
        return key, strict_load(value)
    except yaml.YAMLError as err:
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise SceneError(f"--set {key}: value '{value}' is not valid YAML ({problem})") from None


def apply_overrides(raw: dict, overrides: Iterable[str | tuple[str, object]]) -> dict:
    """Return a copy of ``raw`` with dotted-key overrides applied."""
    out = copy.deepcopy(raw)
    for item in overrides:
        key, value = parse_override(item) if isinstance(item, str) else item
        parts = key.split(".")
        node = out
        for part in parts[:-1]:
            child = node.get(part)
            if not isinstance(child, dict):
                child = {} if child in (None, "none") else child
                if not isinstance(child, dict):
                    raise SceneError(f"--set {key}: '{part}' is not a mapping")
                node[part] = child
            node = child
        node[parts[-1]] = value
    return out


def load_scene(source: str | Path | Mapping, overrides: Iterable = ()) -> Scene:
    """Read (YAML path or dict), apply overrides, validate everything, resolve parameters.

    The public entry point (the CLI and the workflow's config check use it): ``overrides`` are
    ``"key=value"`` strings as given to ``--set`` (value parsed as YAML, dotted keys) or
    ``(key, value)`` pairs. Every problem raises :class:`SceneError` naming the key (and the
    file for a scene or parameter file), before any work.
    """
    raw, name = _read(source, overrides)
    return validate_scene(raw, name)


def read_scene_file(path: str | Path) -> tuple[dict, str]:
    """A scene file's raw mapping (as written, nothing resolved) and its name: for composing a
    scene from a template (compare.scene) or reading what a scene asks for (compare.bands)."""
    return _read(path, ())


def _read(source: str | Path | Mapping, overrides: Iterable) -> tuple[dict, str]:
    """The raw scene (file or mapping) with the overrides applied, and its name."""
    if isinstance(source, Mapping):
        raw = dict(source)
        default_name = "scene"
    else:
        path = Path(source)
        raw = read_mapping(path, "scene file", SceneError)
        default_name = path.stem
    raw = apply_overrides(raw, overrides)
    name = raw.get("name", default_name)
    if not isinstance(name, str) or not name or "/" in name:
        raise SceneError(f"name = {name!r}: must be a non-empty text without '/'")
    return raw, name


def _section(raw: Mapping, key: str) -> Mapping:
    """A sub-mapping of the scene (absent or null: empty); anything else is an error."""
    value = raw.get(key)
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise SceneError(f"{key}: must be a mapping (key: value), got {value!r}")
    return value


def _number(raw: Mapping, key: str, where: str, default: object = None) -> float:
    value = raw.get(key, default)
    if value is None:
        raise SceneError(f"{where}{key}: missing (required)")
    if isinstance(value, bool):
        raise SceneError(f"{where}{key}: expected a number, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise SceneError(f"{where}{key}: expected a number, got {value!r}") from None
    if not math.isfinite(out):
        raise SceneError(f"{where}{key}: must be finite, got {value!r}")
    return out


def _bool(raw: Mapping, key: str, where: str) -> bool:
    value = raw[key]
    if not isinstance(value, bool):
        raise SceneError(f"{where}{key}: expected true or false, got {value!r}")
    return value


def _unknown(raw: Mapping, allowed: Iterable[str], where: str, what: str) -> None:
    extra = sorted(set(raw) - set(allowed))
    if extra:
        raise SceneError(
            f"{where}{extra[0]}: unknown {what}; allowed: {', '.join(sorted(allowed))}"
        )


def _slip(value: object) -> Slip:
    if value in (None, "none", False):
        return Slip()
    if not isinstance(value, Mapping) or len(value) != 1:
        raise SceneError(
            f"effects.slip: got {value!r}; allowed: none | {{exponential: {{v_ss, t_s}}}} | "
            "{series: {t: [...], v: [...]}}"
        )
    (kind, spec), = value.items()
    where = f"effects.slip.{kind}."
    if kind in ("exponential", "series") and not isinstance(spec, Mapping):
        raise SceneError(f"effects.slip.{kind}: must be a mapping, got {spec!r}")
    if kind == "exponential":
        _unknown(spec or {}, ("v_ss", "t_s"), where, "slip key")
        v_ss = _number(spec, "v_ss", where)
        t_s = _number(spec, "t_s", where)
        if v_ss < 0:
            raise SceneError(f"{where}v_ss = {v_ss:g}: must be >= 0")
        if t_s <= 0:
            raise SceneError(f"{where}t_s = {t_s:g}: must be > 0")
        return Slip(kind="exponential", v_ss=v_ss, t_s=t_s)
    if kind == "series" and "file" in spec:
        return _slip_series_file(spec, where)
    if kind == "series":
        _unknown(spec or {}, ("t", "v"), where, "slip key (a table t, v or a file)")
        try:
            t = tuple(float(x) for x in spec["t"])
            v = tuple(float(x) for x in spec["v"])
        except (KeyError, TypeError, ValueError):
            raise SceneError(f"{where}t and {where}v: lists of numbers required") from None
        if len(t) < 1 or len(t) != len(v):
            raise SceneError(f"{where}t and v: equal, non-zero lengths required")
        if any(b <= a for a, b in zip(t, t[1:], strict=False)) or t[0] < 0:
            raise SceneError(f"{where}t: must be >= 0 and strictly increasing")
        if not all(math.isfinite(x) for x in t + v):
            raise SceneError(f"{where}: values must be finite")
        return Slip(kind="series", t=t, v=v)
    raise SceneError(f"effects.slip: unknown slip '{kind}'; allowed: none, exponential, series")


def _slip_series_file(spec: Mapping, where: str) -> Slip:
    """``{series: {file, bin}}``: the table of a CSV file (continuum/slip.py), binned."""
    _unknown(spec, ("file", "bin"), where, "slip key (a file: file, bin)")
    file = spec["file"]
    if not isinstance(file, str) or not file:
        raise SceneError(f"{where}file = {file!r}: expected the path of a CSV file")
    width = _number(spec, "bin", where, default=0.0)
    if width < 0:
        raise SceneError(f"{where}bin = {width:g}: must be >= 0 (0: the rows as they are)")
    try:
        t, v = bin_series(*read_series_file(file), width)
    except ValueError as err:
        raise SceneError(f"{where}file: {err}") from None
    return Slip(kind="series", t=tuple(map(float, t)), v=tuple(map(float, v)), file=file,
                bin=width)


def _check_continuous_switch(n1: dict, source: str, e_n: float) -> None:
    """effects.n1_continuous needs a point where the quadratic of Eq. 13 meets K."""
    try:
        n1_switch_point(n1["A"], n1["B"], n1["C"], n1["K"], n1["I_star"], continuous=True)
    except ValueError as err:
        raise SceneError(f"{source}: rheology.normal_stress_difference.\"{e_n:g}\" with "
                         f"effects.n1_continuous = true: {err}") from None


def validate_scene(raw: Mapping, name: str = "scene") -> Scene:
    """Check every key and range; resolve the rheology parameters of the switched-on laws."""
    scene = _validate(raw, name, resolve=True)
    assert scene is not None
    return scene


def check_scene(source: str | Path | Mapping, overrides: Iterable = ()) -> None:
    """Every check of :func:`load_scene` except reading the parameter source.

    For a workflow that validates a template and its overrides before the fit file the scene
    names exists: the keys, types and ranges of the scene and of ``overrides`` (as given to
    ``--set``) are checked, ``parameters`` only for being text. Raises :class:`SceneError`.
    """
    raw, name = _read(source, overrides)
    _validate(raw, name, resolve=False)


def _validate(raw: Mapping, name: str, resolve: bool) -> Scene | None:
    """validate_scene; with ``resolve`` false the parameter source is not read (None returned)."""
    _unknown(raw, TOP_KEYS, "", "scene key")
    angle = _number(raw, "angle", "")
    if not 0.0 < angle < 90.0:
        raise SceneError(f"angle = {angle:g} deg: must be in (0, 90)")
    e_n = _number(raw, "e_n", "")
    if not 0.0 < e_n <= 1.0:
        raise SceneError(f"e_n = {e_n:g}: must be in (0, 1]")
    source = raw.get("parameters", "paper")
    if not isinstance(source, str) or not source:
        raise SceneError(f"parameters = {source!r}: expected 'paper' or the path of a file")
    effects = _effects(raw)
    numerics = _numerics(raw)
    outputs = dict(OUTPUT_DEFAULTS)
    given = _section(raw, "outputs")
    _unknown(given, OUTPUT_DEFAULTS, "outputs.", "output key")
    outputs.update(given)
    for key in OUTPUT_DEFAULTS:
        _bool(outputs, key, "outputs.")
    bed = dict(BED_DEFAULTS)
    given = _section(raw, "bed")
    _unknown(given, BED_DEFAULTS, "bed.", "bed key")
    bed.update(given)
    h_min = _number(bed, "h_min", "bed.")
    if h_min <= 0:
        raise SceneError(f"bed.h_min = {h_min:g}: must be > 0")
    if not resolve:
        if bed["phi"] is not None and not 0 < _number(bed, "phi", "bed.") <= 1:
            raise SceneError(f"bed.phi = {bed['phi']}: must be in (0, 1]")
        return None
    laws = _resolve_laws(source, e_n, effects, bed)
    phi_constant = (
        _number(bed, "phi", "bed.") if bed["phi"] is not None else laws["dilatancy"]["phi_max"]
    )
    if not 0 < phi_constant <= 1:
        raise SceneError(f"bed.phi = {phi_constant:g}: must be in (0, 1]")
    if not effects["dilatancy"]:
        laws.pop("dilatancy", None)
    return Scene(
        name=name, angle=angle, e_n=e_n, parameters=source, h_min=h_min,
        phi_constant=phi_constant, numerics=numerics, outputs=outputs, laws=laws, **effects,
    )


def _effects(raw: Mapping) -> dict:
    """The ``effects:`` section checked, with its defaults: the Scene fields it sets."""
    effects = dict(EFFECT_DEFAULTS)
    given = _section(raw, "effects")
    _unknown(given, EFFECT_DEFAULTS, "effects.", "effect")
    effects.update(given)
    rheology = str(effects["rheology"])
    friction_laws = law_names("mu")
    if rheology not in friction_laws:
        raise SceneError(f"effects.rheology = '{rheology}': allowed {', '.join(friction_laws)}")
    checked = {"rheology": rheology}
    for key in ("n1", "n1_continuous", "dilatancy", "dilation"):
        checked[key] = _bool(effects, key, "effects.")
    if checked["dilation"] and not checked["dilatancy"]:
        raise SceneError("effects.dilation = true needs effects.dilatancy = true (phi(I))")
    checked["slip"] = _slip(effects["slip"])
    return checked


def _numerics(raw: Mapping) -> dict:
    """The ``numerics:`` section checked, with its defaults (report times sorted)."""
    numerics = dict(NUMERIC_DEFAULTS)
    given = _section(raw, "numerics")
    _unknown(given, NUMERIC_DEFAULTS, "numerics.", "numerics key")
    numerics.update(given)
    elements = numerics["elements"]
    if isinstance(elements, bool) or not isinstance(elements, int) or elements <= 0:
        raise SceneError(f"numerics.elements = {elements!r}: must be an integer >= 1")
    if numerics["steady_tol"] is None:  # a bad rtol is refused just below, before it
        numerics["steady_tol"] = min(STEADY_TOL, _number(numerics, "rtol", "numerics."))
    for key in ("rtol", "atol", "t_final", "regularisation", "dt_initial", "steady_tol",
                "newton_tol"):
        value = _number(numerics, key, "numerics.")
        if value <= 0:
            raise SceneError(f"numerics.{key} = {value:g}: must be > 0")
        numerics[key] = value
    if numerics["rtol"] >= 1:
        raise SceneError(f"numerics.rtol = {numerics['rtol']:g}: must be in (0, 1)")
    if numerics["dt_initial"] < MIN_DT:
        raise SceneError(f"numerics.dt_initial = {numerics['dt_initial']:g}: must be >= "
                         f"{MIN_DT:g} (a step below it counts as collapsed)")
    if numerics["order"] not in (1, 2, 3, 4, 5) or isinstance(numerics["order"], bool):
        raise SceneError(f"numerics.order = {numerics['order']!r}: allowed 1 to 5 (BDF order)")
    for key in ("max_steps", "max_newton"):
        value = numerics[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise SceneError(f"numerics.{key} = {value!r}: must be an integer >= 1")
    numerics["stop_at_steady"] = _bool(numerics, "stop_at_steady", "numerics.")
    numerics["report_times"] = _report_times(numerics["report_times"], numerics["t_final"])
    return numerics


def _report_times(times: object, t_final: float) -> list[float]:
    """The report times as given: numbers in [0, t_final], strictly increasing (as the DEM's
    report times are); a time given twice or out of order is refused, not sorted away."""
    if times is None:
        times = [t_final * k / 10 for k in range(1, 11)]
    if isinstance(times, (str, bytes, Mapping)) or not isinstance(times, Iterable):
        raise SceneError(f"numerics.report_times = {times!r}: must be a list of numbers")
    try:
        times = [float(t) for t in times]
    except (TypeError, ValueError):
        raise SceneError("numerics.report_times: must be a list of numbers") from None
    if not times:
        raise SceneError("numerics.report_times: empty; give at least one time")
    for before, t in pairwise(times):
        if t == before:
            raise SceneError(f"numerics.report_times: {t:g} is given twice")
        if t < before:
            raise SceneError(f"numerics.report_times must increase: {t:g} comes after "
                             f"{before:g}")
    for t in times:
        if not 0.0 <= t <= t_final * (1 + 1e-12):
            inside = [f"{x:g}" for x in times if 0.0 <= x < t_final] + [f"{t_final:g}"]
            raise SceneError(
                f"numerics.report_times: {t:g} outside [0, t_final = {t_final:g}]; with a "
                f"shorter t_final set the report times too, e.g. --set "
                f"'numerics.report_times=[{', '.join(inside)}]'")
    return times


def required_laws(raw: Mapping) -> list[str]:
    """The laws a scene (raw mapping, defaults applied) reads from its parameter source: its
    friction law, the N1 law if N1 is on, dilatancy if it is on or bed.phi is not given."""
    effects = {**EFFECT_DEFAULTS, **(_section(raw, "effects"))}
    needed = [str(effects["rheology"])]
    if effects["n1"]:
        needed.append("normal_stress_difference")
    if effects["dilatancy"] or _section(raw, "bed").get("phi") is None:
        needed.append("dilatancy")
    return needed


def _resolve_laws(source: str, e_n: float, effects: dict, bed: dict) -> dict:
    """The parameters of every law the scene needs (:func:`required_laws`), checked."""
    try:
        table = load_parameters(source)
        laws = {}
        for law in required_laws({"effects": effects, "bed": bed}):
            laws[law] = table.law(law, e_n)
            if law == "normal_stress_difference" and effects["n1_continuous"]:
                _check_continuous_switch(laws[law], table.source, e_n)
    except ParameterError as err:
        raise SceneError(str(err)) from None
    return laws
