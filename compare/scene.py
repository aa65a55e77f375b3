"""DEM-to-continuum bridge: the continuum scene of one DEM case (``python -m compare scene``).

Taken from the DEM case (chute ``run.json``) and its analysis (``steady.csv``, ``layer.csv``):

* ``angle`` = run.json ``theta``; ``e_n`` = run.json ``e_n`` (both cross-checked against
  steady.csv, and e_n against the fit file's ``fit_info.e_n``).
* ``parameters`` = the fit file (paper_values.yaml schema), or ``paper`` if ``fit="paper"``.
  The continuum needs, at this e_n, the scene's mu(I) law, ``normal_stress_difference`` if
  N1 is on, and ``dilatancy`` if dilatancy is on or ``bed.phi`` is not given
  (continuum/scene.py). A law missing from the fit
  (a partial fit leaves out laws with too few angles) is an error naming the law and the fit's
  reason, unless ``fallback="paper"``: then the whole scene takes the paper's table (never a
  mix of fitted and tabulated laws), with a warning written to stderr and into the scene.
* ``bed.h_min`` (``h_min="mass"``, default): the DEM layer's mass-equivalent height at rest,
  ``h_min = M / phi_max`` with ``M = h_bulk phi_bulk`` the solid area per unit width of the
  flowing disks (layer.csv; ``h_bulk = sum(pi r^2) / (L phi_bulk)`` by its definition, so
  M = sum(pi r^2) / L at every report time) and phi_max the scene's packing at rest. The
  continuum then carries exactly the DEM's mass (its h_min phi_max = M), and its
  h(t) = h_min phi_max / phi_avg(t) is the counterpart of the DEM's h_bulk.
  ``h_min="settled"``: the settled bed's free surface ``settled.h_max`` from the bed's
  run.json (max of y + r of the flowing disks at rest; includes the top roughness).
* ``effects.slip`` = ``{exponential: {v_ss, t_s}}`` from steady.csv's fit of
  v_slip(t) = v_ss (1 - exp(-t / t_s)) (the paper's BC2 with the DEM slip, Fig. 8) when
  the fit is determined (``slip_fit_ok = 1``, v_ss, t_s > 0, and the determinacy test of
  :func:`analysis.layer.slip_undetermined_reason` passes again on the file's values);
  otherwise ``none`` with a warning giving steady.csv's ``slip_fit_reason``. steady.csv's
  fit is the one of the dense base-strip series when the DEM wrote it (``slip_fit_source``).
  ``slip="series"``: ``effects.slip = {series: {file: <analysis>/timeseries.csv, bin: 1}}``,
  the DEM's dense v_slip(t) itself (every 0.1, rows without a disk in the strip left out),
  averaged by the continuum over bins of :data:`SLIP_SERIES_BIN` = 1 time unit (10 samples:
  the per-snapshot scatter of a strip of ~20 disks drops about 3 times, a rise over t_s of a
  few time units stays resolved) and interpolated linearly as the base velocity; after the
  series' end (t_final of the DEM) it holds the last bin's value (continuum/slip.py). An
  analysis without the v_slip column (a DEM run older than it) is an error naming the file.
* ``numerics.t_final`` = run.json ``t_final``; ``report_times`` = the DEM report times plus
  ``n_dense`` evenly spaced times in (0, t_final] (smooth lines in the comparison figure).

Everything else (effects, other numerics, outputs) comes from the template. The scene text
is loaded back through the continuum's own ``validate_scene`` before it is written atomically.
"""

from __future__ import annotations

import copy
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis.case_files import AnalysedCase, read_case
from analysis.fit_files import read_fit
from analysis.layer import slip_undetermined_reason
from chuteflow.atomic_io import write_text_atomic
from chuteflow.dem_files import ChuteCase, read_bed, read_chute
from chuteflow.yaml_text import strict_load
from continuum.parameters import ParameterError, load_parameters
from continuum.scene import (
    Scene,
    SceneError,
    load_scene,
    read_scene_file,
    required_laws,
    validate_scene,
)
from continuum.slip import read_series_file

FALLBACKS = ("error", "paper")
H_MIN_DEFINITIONS = ("mass", "settled")
SLIP_SOURCES = ("dem", "series", "none")
#: width (sqrt(d/g)) of the time bins over which the continuum averages the dense slip series
SLIP_SERIES_BIN = 1.0
TIMESERIES = "timeseries.csv"
MASS_RTOL = 1e-6  # layer.csv rows must agree on h_bulk * phi_bulk (no disk is ever lost)


@dataclass
class BridgeResult:
    """The composed scene (mapping and YAML text), its validated form and the warnings."""

    raw: dict
    text: str
    scene: Scene
    warnings: list[str] = field(default_factory=list)


def mass_per_width(layer: pd.DataFrame, where: str = "layer.csv") -> float:
    """Solid area per unit width of the flowing disks, h_bulk phi_bulk (same at every row).

    Rows whose h_bulk is undefined (``bulk_defined = 0`` and an empty h_bulk: no disk in the
    bulk band of a thinned-out layer) carry no mass measure and are left out.
    """
    mass = (layer["h_bulk"] * layer["phi_bulk"]).to_numpy(dtype=float)
    if "bulk_defined" in layer.columns:
        mass = mass[~((layer["bulk_defined"] == 0) & layer["h_bulk"].isna()).to_numpy()]
        if mass.size == 0:
            raise ValueError(f"{where}: h_bulk undefined at every report time (no disk in the "
                             "bulk band): no mass-equivalent height; use --h-min settled")
    if not np.all(np.isfinite(mass)) or np.any(mass <= 0):
        raise ValueError(f"{where}: h_bulk * phi_bulk must be finite and > 0")
    spread = float(mass.max() - mass.min()) / float(mass.mean())
    if spread > MASS_RTOL:
        raise ValueError(f"{where}: h_bulk * phi_bulk varies by {spread:.2g} (relative) between "
                         f"report times; it is the constant disk area per width (tolerance "
                         f"{MASS_RTOL:g}): were disks lost, or are rows from different cases?")
    return float(mass.mean())


def slip_problem(row: pd.Series, t_last: float) -> str | None:
    """Why steady.csv's slip fit cannot be the scene's slip, or None if it can.

    The fit must be determined (``slip_fit_ok = 1``; its cells are empty otherwise) and give
    v_ss, t_s > 0; the determinacy test is applied again when steady.csv carries the errors,
    so a file from an older analysis (t_s = 1e6 and slip_fit_ok = 1) is refused too.
    """
    def number(key: str) -> float:
        try:
            return float(row[key])
        except (KeyError, TypeError, ValueError):
            return math.nan

    if number("slip_fit_ok") != 1:
        why = row.get("slip_fit_reason")
        if isinstance(why, str) and why:
            return why
        return f"slip_fit_ok = {row.get('slip_fit_ok')}"
    v_ss, t_s = number("v_ss"), number("t_s")
    if not (math.isfinite(v_ss) and math.isfinite(t_s) and v_ss > 0 and t_s > 0):
        return f"v_ss = {v_ss:g}, t_s = {t_s:g}: need finite v_ss > 0 and t_s > 0"
    if "v_ss_err" in row and "t_s_err" in row:
        return slip_undetermined_reason(v_ss, t_s, number("v_ss_err"), number("t_s_err"),
                                        t_last)
    return None


def report_times(dem_times: list[float], t_final: float, n_dense: int) -> list[float]:
    """DEM report times plus n_dense evenly spaced times in (0, t_final], sorted, unique."""
    dense = [t_final * k / n_dense for k in range(1, n_dense + 1)] if n_dense > 0 else []
    times = sorted({float(f"{t:.6g}") for t in [*dem_times, *dense] if 0 < t <= t_final})
    return times


def _missing_laws(source: str, needed: list[str], e_n: float, fit: dict) -> list[str]:
    table = load_parameters(source)
    problems = []
    for law in needed:
        try:
            table.law(law, e_n)
        except ParameterError as exc:
            reason = ((fit.get("fit_info") or {}).get(law) or {})
            why = reason.get("skipped") if isinstance(reason, dict) else None
            problems.append(f"{law}: {exc}" + (f" (fit: skipped: {why})" if why else ""))
    return problems


@dataclass
class DemCaseInputs:
    """What the scene takes from one DEM case: its run.json and its analysis tables."""

    chute: ChuteCase
    theta: float
    e_n: float
    t_final: float
    report_times: list[float]
    analysis: AnalysedCase  # steady.csv's row, layer.csv
    mass: float  # h_bulk phi_bulk of layer.csv

    @property
    def steady(self) -> pd.Series:
        return self.analysis.steady

    @property
    def steady_path(self) -> Path:
        return self.analysis.folder / "steady.csv"

    @property
    def layer(self) -> pd.DataFrame:
        return self.analysis.layer

    @property
    def timeseries_path(self) -> Path:
        """The analysis' timeseries.csv (read only for slip "series")."""
        return self.analysis.folder / TIMESERIES


def _check_options(fallback: str, h_min: str, slip: str, n_dense: int) -> None:
    for name, value, allowed in (("--fallback", fallback, FALLBACKS),
                                 ("--h-min", h_min, H_MIN_DEFINITIONS),
                                 ("--slip", slip, SLIP_SOURCES)):
        if value not in allowed:
            raise ValueError(f"{name} = {value!r}: allowed {', '.join(allowed)}")
    if n_dense < 0:
        raise ValueError(f"--dense-times = {n_dense}: must be >= 0")


def _read_template(template: Path) -> dict:
    if not template.is_file():
        raise FileNotFoundError(f"{template}: scene template not found")
    try:
        base, _ = read_scene_file(template)
        load_scene(template)  # the template itself must be a valid scene
    except SceneError as exc:
        raise ValueError(f"scene template {template}: {exc}") from None
    return base


def read_case_inputs(dem_case: Path, analysis: Path) -> DemCaseInputs:
    """run.json of the chute case and its analysis' steady.csv and layer.csv, cross-checked."""
    chute = read_chute(dem_case)
    theta, e_n, t_final = chute.theta, chute.e_n, chute.t_final
    case = read_case(analysis, ("slip_fit_ok", "v_ss", "t_s"), layer=("t", "h_bulk", "phi_bulk"))
    steady_path = case.folder / "steady.csv"
    if not math.isclose(case.theta, theta, abs_tol=1e-6):
        raise ValueError(f"{steady_path}: theta_deg = {case.theta:g} but {chute.where} has "
                         f"theta = {theta:g}: analysis of another case?")
    if not math.isclose(case.e_n, e_n, abs_tol=1e-9):
        raise ValueError(f"{steady_path}: e_n = {case.e_n:g} but {chute.where} has "
                         f"e_n = {e_n:g}")
    mass = mass_per_width(case.layer, str(case.folder / "layer.csv"))
    return DemCaseInputs(chute, theta, e_n, t_final, chute.report_times, case, mass)


def _read_fit(fit: Path, e_n: float) -> dict:
    """The fit file ({} for ``paper``), its fit_info.e_n checked against the case's."""
    if str(fit) == "paper":  # the paper's table on purpose (e.g. too few angles to fit)
        return {}
    if not fit.is_file():
        raise FileNotFoundError(f"{fit}: fit file not found (or pass --fit paper)")
    return read_fit(fit, e_n, where="the DEM case").data


def _parameter_source(raw: dict, template: Path, fit: Path, fit_data: dict, fallback: str,
                      warnings: list[str]) -> str:
    """The fit file, or (``fallback = paper``, with a warning) the paper's table when the fit
    lacks a law the scene needs; never a mix of the two."""
    source, e_n = str(fit), raw["e_n"]
    missing = _missing_laws(source, required_laws(raw), e_n, fit_data)
    if not missing:
        return source
    if source == "paper":
        raise ValueError(f"the paper's table lacks what scene {template} needs at e_n = "
                         f"{e_n:g}: " + "; ".join(missing))
    if fallback == "error":
        raise ValueError(f"{fit} lacks what scene {template} needs at e_n = {e_n:g}: "
                         + "; ".join(missing)
                         + ". Fit more angles, or pass --fallback paper to use the paper's "
                         "table for the whole scene")
    warnings.append(f"WARNING: {fit} lacks {'; '.join(missing)}: the whole scene uses the "
                    "paper's table (parameters: paper), not the DEM fit")
    return "paper"


def _slip_effect(case: DemCaseInputs, slip: str, warnings: list[str]) -> object:
    """effects.slip: the DEM's exponential slip fit when it is usable, else none; or the
    dense series itself (``slip = "series"``)."""
    if slip == "none":
        warnings.append("slip: none (--slip none)")
        return "none"
    if slip == "series":
        return _slip_series(case)
    reason = slip_problem(case.steady, float(case.layer["t"].max()))
    if reason is None:
        return {"exponential": {"v_ss": float(case.steady["v_ss"]),
                                "t_s": float(case.steady["t_s"])}}
    warnings.append(f"WARNING: no usable DEM slip fit in {case.steady_path} ({reason}): "
                    "slip none")
    return "none"


def _slip_series(case: DemCaseInputs) -> dict:
    """``{series: {file, bin}}`` of the analysis' timeseries.csv, checked as the continuum
    will read it (columns t, v_slip, finite, increasing times)."""
    path = case.timeseries_path
    try:
        t, _ = read_series_file(path)
    except ValueError as err:
        raise ValueError(f"--slip series: {err}" + (
            " (an analysis of a DEM run without the dense v_slip column: rerun the DEM and "
            "its analysis, or use --slip dem)" if "lacks column" in str(err) else "")) from None
    if t[-1] < case.t_final * (1 - 1e-9) - SLIP_SERIES_BIN:
        raise ValueError(f"--slip series: {path} ends at t = {t[-1]:g}, the DEM case at "
                         f"t_final = {case.t_final:g}: a timeseries.csv of another run?")
    return {"series": {"file": str(path), "bin": SLIP_SERIES_BIN}}


def _bed_height(raw: dict, case: DemCaseInputs, h_min: str) -> tuple[float, str]:
    """bed.h_min (mass-equivalent or the settled height) and how it was found."""
    raw["bed"]["h_min"] = 1.0  # placeholder: phi_max comes from the resolved scene
    phi_max = validate_scene(raw, raw["name"]).phi_max
    if h_min == "mass":
        return case.mass / phi_max, (f"mass-equivalent: h_bulk*phi_bulk = {case.mass:.6g} "
                                     f"(layer.csv) / phi_max = {phi_max:.6g}")
    return read_bed(case.chute.bed_folder()).settled_height, (
        f"settled.h_max of the bed (run.json); mass / phi_max would be "
        f"{case.mass / phi_max:.6g}")


def compose_scene(
    template: str | Path, dem_case: str | Path, analysis: str | Path, fit: str | Path,
    fallback: str = "error", h_min: str = "mass", slip: str = "dem", n_dense: int = 100,
) -> BridgeResult:
    """Build and validate the scene of one DEM case (nothing written); see module docstring."""
    _check_options(fallback, h_min, slip, n_dense)
    template, fit = Path(template), Path(fit)
    dem_case, analysis = (p.parent if p.is_file() else p for p in map(Path, (dem_case, analysis)))
    base = _read_template(template)
    case = read_case_inputs(dem_case, analysis)
    fit_data = _read_fit(fit, case.e_n)

    warnings: list[str] = []
    raw = {"name": f"{template.stem}_dem_en{case.e_n:g}_theta{case.theta:g}",
           **{k: v for k, v in copy.deepcopy(base).items() if k != "name"}}
    raw["angle"] = case.theta
    raw["e_n"] = case.e_n
    raw["parameters"] = _parameter_source(raw, template, fit, fit_data, fallback, warnings)
    raw.setdefault("effects", {})["slip"] = _slip_effect(case, slip, warnings)
    numerics = dict(raw.get("numerics") or {})
    numerics["t_final"] = case.t_final
    numerics["report_times"] = report_times(case.report_times or case.layer["t"].tolist(),
                                            case.t_final, n_dense)
    raw["numerics"] = numerics
    raw["bed"] = dict(raw.get("bed") or {})
    try:
        height, how = _bed_height(raw, case, h_min)
        raw["bed"]["h_min"] = round(height, 6)
        text = _scene_text(raw, template, dem_case, analysis, fit, how, warnings)
        scene = validate_scene(strict_load(text), raw["name"])
    except SceneError as exc:
        raise ValueError(f"composed scene is invalid: {exc}") from None
    _check_round_trip(scene, raw)
    return BridgeResult(raw=raw, text=text, scene=scene, warnings=warnings)


def _scene_text(raw: dict, template: Path, dem_case: Path, analysis: Path, fit: Path, how: str,
                warnings: list[str]) -> str:
    header = [
        "# Continuum scene composed by `python -m compare scene` (compare/scene.py)",
        f"# template: {template}",
        f"# DEM case: {dem_case} (angle, e_n, t_final, report times from run.json)",
        f"# analysis: {analysis} (slip: {_slip_words(raw['effects']['slip'])}; mass from "
        "layer.csv)",
        f"# parameters: {raw['parameters']} (fit file given: {fit})",
        f"# bed.h_min: {how}",
        *[f"# {w}" for w in warnings],
    ]
    return "\n".join(header) + "\n" + yaml.safe_dump(raw, sort_keys=False)


def _slip_words(slip: object) -> str:
    if isinstance(slip, dict) and "series" in slip:
        return (f"the dense series of {TIMESERIES}, {slip['series']['bin']:g}-unit bins, "
                "last value held after its end")
    if isinstance(slip, dict):
        return "steady.csv's fit v_ss (1 - exp(-t / t_s))"
    return "none"


def _check_round_trip(scene: Scene, raw: dict) -> None:
    """The loaded scene must carry exactly the composed angle, e_n, h_min and slip."""
    slip = raw["effects"]["slip"]
    ok = (scene.angle == raw["angle"] and scene.e_n == raw["e_n"]
          and scene.h_min == raw["bed"]["h_min"])
    if isinstance(slip, dict) and "series" in slip:
        ok = ok and scene.slip.kind == "series" and scene.slip.file == slip["series"]["file"]
    elif isinstance(slip, dict):
        ok = ok and scene.slip.kind == "exponential" and scene.slip.v_ss == slip[
            "exponential"]["v_ss"] and scene.slip.t_s == slip["exponential"]["t_s"]
    else:
        ok = ok and scene.slip.kind == "none"
    if not ok:
        raise ValueError("composed scene did not survive the YAML round trip unchanged")


def write_scene(result: BridgeResult, out: str | Path) -> Path:
    """Write the validated scene text atomically; warnings to stderr."""
    for warning in result.warnings:
        print(f"[compare] scene: {warning}", file=sys.stderr)
    return write_text_atomic(out, result.text)
