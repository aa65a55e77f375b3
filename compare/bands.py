"""Uncertainty band of one continuum prediction compared with DEM (``python -m compare band``).

The band is sampled (Monte Carlo): ``n`` perturbed copies of the comparison scene are run in
this one process and, at every report time, the 2.5, 16, 50, 84 and 97.5 % quantiles of
v_avg, I_bulk, phi_bulk, h and v_slip over the runs are written (band.csv, band.json).

What is perturbed, per sample:

* **Rheology**: every law the scene reads (its friction law, the N1 law, dilatancy) whose
  covariance the fit file holds (``covariance:`` of ``python -m analysis fit``): parameters
  ~ multivariate normal, mean = the scene's own values, covariance = the fit's. With
  ``parameters: paper`` the mean is the paper's values and the covariance that of the
  workflow's own fit of the same law (the paper gives no uncertainties): the paper's law
  with the scatter our DEM data allow. A law the fit left out (too few angles) or does not
  determine (``fit_info.<law>.poorly_determined``: a 1-sigma at least the value), or
  ``--fit none``, is held at its value and band.json says so.
* **Base slip** (exponential scenes only): (v_ss, t_s) ~ bivariate normal with steady.csv's
  v_ss_err, t_s_err and correlation ``v_ss_t_s_corr`` (independent when steady.csv has no
  such column, which band.json then says), and the measured scatter
  s = ``slip_scatter`` (95th percentile of |v_slip - fit| / v_ss) enters as one relative
  offset per sample, v_ss -> v_ss (1 + u), u ~ N(0, (s / 1.96)^2): a normal deviation
  whose 95th percentile of |u| is s, as measured. It is held over the whole run (not redrawn
  in time): the continuum sees one slip history per run, and a persistent offset of the
  measured size is the largest effect the scatter can have on v_avg (v_slip adds to it);
  fluctuations from window to window would partly average out.
* **Mass**: held at the scene's h_min phi_max (the DEM's disk area per width, compare.scene):
  a sampled phi_max changes h_min, not the mass.

A draw outside a law's domain (the registry's checks, continuum.laws) or that the scene
refuses (e.g. an N1 law without a continuous switch, t_s <= 0) is rejected, counted by
reason, and redrawn (at most ``MAX_DRAWS_PER_SAMPLE`` draws per sample): the band is that
of the normal distribution restricted to the model's domain. A sample whose run fails
(SolverError) is counted and left out; each row says how many samples it holds.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis.case_files import read_case
from analysis.fit_files import read_fit
from chuteflow.atomic_io import csv_text, write_files_atomic
from continuum.laws import LawDomainError, get_law
from continuum.outputs import timeseries_frame
from continuum.parameters import ParameterError, load_parameters
from continuum.scene import Scene, SceneError, read_scene_file, required_laws, validate_scene
from continuum.stepping import Integrator, SolverError

from .band_files import BAND_COLUMNS, QUANTILES, QUANTITIES

Z95 = 1.959963984540054  # |u| < Z95 sigma for 95 % of a normal deviation
MAX_DRAWS_PER_SAMPLE = 20
PSD_TOL = 1e-9  # relative to the largest eigenvalue: rounding in fit.yaml, not a real defect
SYMMETRY_TOL = 1e-8
TIME_TOL = 1e-9
#: steady.csv's correlation of the slip fit's (v_ss, t_s), when the analysis writes it
CORRELATION = "v_ss_t_s_corr"


@dataclass(frozen=True)
class LawUncertainty:
    """One sampled law: parameter names, centre (the scene's values) and covariance factor
    L (covariance = L L^T)."""

    law: str
    parameters: tuple[str, ...]
    centre: np.ndarray
    factor: np.ndarray


@dataclass(frozen=True)
class SlipUncertainty:
    """The exponential slip fit with its 1-sigma errors and the measured relative scatter."""

    v_ss: float
    t_s: float
    v_ss_err: float
    t_s_err: float
    scatter: float
    corr: float | None = None  # of (v_ss, t_s); None: steady.csv gives none (independent)


@dataclass
class BandPlan:
    """What is sampled for one scene, and what is not (with the reason)."""

    raw: dict
    scene: Scene
    rows: dict[str, dict[str, float]]  # every law the scene reads: its parameter row
    laws: list[LawUncertainty]
    slip: SlipUncertainty | None
    notes: dict[str, str]  # law or 'slip' -> how it is treated
    fit: str


def covariance_factor(matrix: np.ndarray, where: str) -> np.ndarray:
    """L with L L^T = matrix for a symmetric positive semi-definite matrix (eigenvalues
    below PSD_TOL of the largest, from rounding, clipped to 0); ValueError naming ``where``."""
    cov = np.asarray(matrix, dtype=float)
    if cov.ndim != 2 or cov.shape[0] != cov.shape[1] or not np.all(np.isfinite(cov)):
        raise ValueError(f"{where}: covariance must be a finite square matrix")
    scale = float(np.max(np.abs(cov))) if cov.size else 0.0
    if scale == 0.0:
        return np.zeros_like(cov)
    if np.max(np.abs(cov - cov.T)) > SYMMETRY_TOL * scale:
        raise ValueError(f"{where}: covariance is not symmetric")
    values, vectors = np.linalg.eigh(0.5 * (cov + cov.T))
    if values.min() < -PSD_TOL * max(values.max(), 0.0):
        raise ValueError(f"{where}: covariance is not positive semi-definite (eigenvalue "
                         f"{values.min():.3g})")
    return vectors * np.sqrt(np.clip(values, 0.0, None))


def _fit_covariance(fit_data: dict, fit: str, law: str, e_n: float
                    ) -> tuple[tuple[str, ...], np.ndarray] | str:
    """(parameter names, matrix) of ``law`` at ``e_n`` in the fit file, or why there is none."""
    info = (fit_data.get("fit_info") or {}).get(law)
    if isinstance(info, dict) and "skipped" in info:
        return f"not sampled: the fit left it out ({info['skipped']})"
    if isinstance(info, dict) and info.get("poorly_determined"):
        return (f"not sampled: the fit does not determine {', '.join(info['poorly_determined'])}"
                " (1-sigma at least the value: a normal law of it is mostly outside the domain)")
    table = (fit_data.get("covariance") or {}).get(law)
    entry = None
    if isinstance(table, dict):
        entry = next((v for k, v in table.items() if _same_number(k, e_n)), None)
    if entry is None:
        if law in (fit_data.get("rheology") or {}):
            raise ValueError(f"{fit}: rheology.{law} has no covariance.{law}.\"{e_n:g}\" (a fit "
                             "written before covariances were recorded? rerun analysis fit)")
        return f"not sampled: {fit} has no {law} fit"
    where = f"{fit}: covariance.{law}.\"{e_n:g}\""
    if not isinstance(entry, dict) or not {"parameters", "matrix"} <= set(entry):
        raise ValueError(f"{where}: needs 'parameters' and 'matrix'")
    names = tuple(str(p) for p in entry["parameters"])
    wanted = get_law(law).parameters
    if sorted(names) != sorted(wanted):
        raise ValueError(f"{where}: parameters {list(names)}, expected {list(wanted)}")
    try:
        matrix = np.array(entry["matrix"], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: matrix must be a list of rows of numbers") from None
    if matrix.shape != (len(names), len(names)):
        raise ValueError(f"{where}: matrix is {matrix.shape}, expected {len(names)} x "
                         f"{len(names)}")
    order = [names.index(p) for p in wanted]
    return wanted, matrix[np.ix_(order, order)]


def _same_number(key: object, value: float) -> bool:
    try:
        return math.isclose(float(str(key)), value, abs_tol=1e-12)
    except ValueError:
        return False


def _fit_data(fit: str | Path, e_n: float) -> dict:
    """The fit file ({} for ``none``), its fit_info.e_n checked against the scene's."""
    if str(fit) == "none":
        return {}
    path = Path(fit)
    if not path.is_file():
        raise FileNotFoundError(f"{fit}: fit file not found (or pass --fit none)")
    return read_fit(path, e_n, where="the scene").data


def read_slip(steady: str | Path, scene: Scene) -> tuple[SlipUncertainty | None, str]:
    """The slip uncertainty of an exponential-slip scene from steady.csv, or why none."""
    if scene.slip.kind != "exponential":
        return None, f"not sampled: the scene's slip is {scene.slip.kind}"
    columns = ("v_ss", "t_s", "v_ss_err", "t_s_err", "slip_scatter")
    row = read_case(steady, columns).steady
    values = {k: float(row[k]) for k in columns}
    bad = [k for k, v in values.items() if not (math.isfinite(v) and v >= 0)]
    if bad:
        raise ValueError(f"{steady}: {', '.join(bad)} must be finite numbers >= 0 for a scene "
                         "with exponential slip")
    corr = float(row[CORRELATION]) if CORRELATION in row.index else None
    if corr is not None and not (math.isfinite(corr) and -1 <= corr <= 1):
        raise ValueError(f"{steady}: {CORRELATION} = {corr:g}: must be a number in [-1, 1]")
    for key, mine in (("v_ss", scene.slip.v_ss), ("t_s", scene.slip.t_s)):
        if not math.isclose(values[key], mine, rel_tol=1e-6):
            raise ValueError(f"{steady}: {key} = {values[key]:g} but the scene has {key} = "
                             f"{mine:g}: steady.csv of another case?")
    slip = SlipUncertainty(scene.slip.v_ss, scene.slip.t_s, values["v_ss_err"],
                           values["t_s_err"], values["slip_scatter"], corr)
    joint = (f"correlation {corr:.3g}" if corr is not None
             else f"independently (no {CORRELATION} in steady.csv)")
    return slip, (f"sampled: v_ss = {slip.v_ss:.4g} +- {slip.v_ss_err:.2g}, t_s = "
                  f"{slip.t_s:.4g} +- {slip.t_s_err:.2g} ({joint}), scatter "
                  f"{100 * slip.scatter:.3g} %")


def plan_band(scene_path: str | Path, fit: str | Path, steady: str | Path | None) -> BandPlan:
    """Read the scene, the fit's covariances and the slip errors; decide what is sampled."""
    scene_path = Path(scene_path)
    if not scene_path.is_file():
        raise FileNotFoundError(f"{scene_path}: scene file not found")
    try:
        raw, name = read_scene_file(scene_path)
        scene = validate_scene(raw, name)
        table = load_parameters(scene.parameters)
        rows = {law: table.law(law, scene.e_n) for law in required_laws(raw)}
    except (SceneError, ParameterError) as exc:
        raise ValueError(f"scene {scene_path}: {exc}") from None
    fit_data = _fit_data(fit, scene.e_n)
    notes: dict[str, str] = {}
    laws = []
    for law, row in rows.items():
        if not fit_data:
            notes[law] = "not sampled: no fit file (--fit none)"
            continue
        found = _fit_covariance(fit_data, str(fit), law, scene.e_n)
        if isinstance(found, str):
            notes[law] = found
            continue
        names, matrix = found
        factor = covariance_factor(matrix, f"{fit}: covariance.{law}")
        laws.append(LawUncertainty(law, names, np.array([row[p] for p in names]), factor))
        centre = "the fit's values" if scene.parameters == str(fit) else \
            f"the scene's values ({scene.parameters})"
        notes[law] = f"sampled: covariance of {fit}, centred on {centre}"
    if scene.slip.kind == "exponential" and steady is None:
        raise ValueError("the scene has exponential slip: give its --steady STEADY.csv")
    slip, notes["slip"] = (read_slip(steady, scene) if steady is not None
                           else (None, f"not sampled: the scene's slip is {scene.slip.kind}"))
    return BandPlan(raw, scene, rows, laws, slip, notes, str(fit))


def _reason(text: str) -> str:
    """A rejection reason without its numbers (so equal reasons count together)."""
    return re.sub(r"[-+]?\d[\d.]*(e[-+]?\d+)?", "#", text)


def _draw_rows(plan: BandPlan, rng: np.random.Generator) -> dict[str, dict[str, float]] | str:
    """Parameter rows of one draw, or the reason it lies outside a law's domain."""
    rows = {law: dict(row) for law, row in plan.rows.items()}
    for unc in plan.laws:
        values = unc.centre + unc.factor @ rng.standard_normal(unc.centre.size)
        rows[unc.law].update(zip(unc.parameters, map(float, values), strict=True))
        try:
            get_law(unc.law).check_domain(rows[unc.law])
        except LawDomainError as err:
            return f"{unc.law}: {err.key or 'law check'} outside the domain" + (
                "" if err.key else f" ({_reason(str(err))})")
    return rows


def _draw_slip(slip: SlipUncertainty, rng: np.random.Generator) -> dict | str:
    z = rng.standard_normal(3)
    rho = slip.corr or 0.0
    v_ss = (slip.v_ss + slip.v_ss_err * z[0]) * (1.0 + slip.scatter / Z95 * z[2])
    t_s = slip.t_s + slip.t_s_err * (rho * z[0] + math.sqrt(1.0 - rho**2) * z[1])
    if v_ss < 0:
        return "slip: v_ss < 0"
    if t_s <= 0:
        return "slip: t_s <= 0"
    return {"exponential": {"v_ss": float(v_ss), "t_s": float(t_s)}}


def draw_scenes(plan: BandPlan, n: int, rng: np.random.Generator
                ) -> tuple[list[Scene], Counter, int]:
    """``n`` perturbed scenes (rejected draws redrawn), the rejections by reason, the draws."""
    scenes: list[Scene] = []
    rejected: Counter = Counter()
    mass = plan.scene.h_min * plan.scene.phi_max
    draws = 0
    with tempfile.TemporaryDirectory(prefix="band_") as tmp:
        table = Path(tmp) / "parameters.yaml"
        while len(scenes) < n and draws < MAX_DRAWS_PER_SAMPLE * n:
            draws += 1
            rows = _draw_rows(plan, rng)
            slip = _draw_slip(plan.slip, rng) if plan.slip is not None else None
            problem = rows if isinstance(rows, str) else slip if isinstance(slip, str) else None
            if problem is not None:
                rejected[problem] += 1
                continue
            raw = _sample_raw(plan, table, slip)
            table.write_text(yaml.safe_dump({"rheology": {
                law: {f"{plan.scene.e_n:g}": row} for law, row in rows.items()}}))
            try:
                scene = validate_scene(raw, plan.scene.name)
            except SceneError as exc:
                rejected[f"scene: {_reason(str(exc).replace(str(table), 'sample'))}"] += 1
                continue
            scenes.append(dataclasses.replace(
                scene, h_min=mass / scene.phi_max, parameters=f"sample {len(scenes)}"))
    return scenes, rejected, draws


def _sample_raw(plan: BandPlan, table: Path, slip: dict | None) -> dict:
    raw = {**plan.raw, "parameters": str(table),
           "outputs": {**(plan.raw.get("outputs") or {}), "progress": False}}
    if slip is not None:
        raw["effects"] = {**(plan.raw.get("effects") or {}), "slip": slip}
    return raw


def run_scenes(scenes: list[Scene], say: Callable[[str], None]
               ) -> tuple[list[pd.DataFrame], Counter]:
    """Each scene's timeseries (continuum.outputs), all in this process; failures counted."""

    frames, failed = [], Counter()
    start = time.perf_counter()
    every = max(1, len(scenes) // 8)
    for k, scene in enumerate(scenes, 1):
        try:
            frame = timeseries_frame(Integrator(scene).run(progress=False))
        except SolverError as exc:
            failed[f"solver: {_reason(str(exc))}"] += 1
            frame = None
        if frame is not None:
            if np.isfinite(frame[list(QUANTITIES)].to_numpy(dtype=float)).all():
                frames.append(frame)
            else:
                failed["non-finite output"] += 1
        if k % every == 0 or k == len(scenes):
            say(f"band: {k}/{len(scenes)} runs ({sum(failed.values())} failed), "
                f"{time.perf_counter() - start:.1f} s")
    return frames, failed


def band_frame(frames: list[pd.DataFrame], times: list[float]) -> pd.DataFrame:
    """Per report time: number of samples and the QUANTILES of every quantity. A run that
    stopped early (a model limit) counts only at the report times it reached."""
    rows = []
    for t in times:
        values = [f.loc[np.isclose(f["t"], t, rtol=0, atol=TIME_TOL * max(1.0, t))]
                  for f in frames]
        values = [v.iloc[0] for v in values if len(v)]
        if not values:
            continue
        row = {"t": t, "n_samples": len(values)}
        for q in QUANTITIES:
            data = np.array([float(v[q]) for v in values])
            for suffix, p in QUANTILES.items():
                row[f"{q}_{suffix}"] = float(np.quantile(data, p))
        rows.append(row)
    return pd.DataFrame(rows, columns=list(BAND_COLUMNS))


def band_label(plan: BandPlan) -> str:
    """What the band samples, in one short line (the figure's legend)."""
    sampled = [get_law(u.law).short for u in plan.laws]
    if sampled:
        centre = "" if plan.scene.parameters == plan.fit else f" on {plan.scene.parameters}"
        parts = [f"fit covariance of {', '.join(sampled)}{centre}"]
    else:
        parts = ["rheology held (no usable fit covariance)"]
    if plan.slip is not None:
        parts.append(f"slip errors + scatter {100 * plan.slip.scatter:.2g} %")
    else:
        parts.append(f"slip {plan.scene.slip.kind}, held")
    return "; ".join(parts)


def make_band(scene: str | Path, fit: str | Path, steady: str | Path | None, samples: int,
              seed: int, say: Callable[[str], None]) -> tuple[pd.DataFrame, dict]:
    """The band table and its summary (nothing written); see the module docstring."""
    if samples < 1:
        raise ValueError(f"--samples = {samples}: must be >= 1")
    plan = plan_band(scene, fit, steady)
    for what, note in plan.notes.items():
        say(f"band: {what}: {note}")
    scenes, rejected, draws = draw_scenes(plan, samples, np.random.default_rng(seed))
    if not scenes:
        raise ValueError(f"{scene}: none of {draws} draws lies inside the laws' domains "
                         f"({dict(rejected)}): the covariance is too wide for this scene")
    if len(scenes) < samples:
        say(f"band: WARNING only {len(scenes)} of {samples} samples inside the domains after "
            f"{draws} draws")
    frames, failed = run_scenes(scenes, say)
    if not frames:
        raise ValueError(f"{scene}: every sampled run failed ({dict(failed)})")
    table = band_frame(frames, plan.scene.numerics["report_times"])
    summary = {
        "scene": plan.scene.name, "angle": plan.scene.angle, "e_n": plan.scene.e_n,
        "parameters": plan.scene.parameters, "fit": plan.fit, "seed": seed,
        "samples_requested": samples, "samples_run": len(scenes), "samples_used": len(frames),
        "draws": draws, "rejected": dict(rejected), "failed": dict(failed),
        "sampled": plan.notes, "what": band_label(plan),
        "label": f"16-84 % (2.5-97.5 %) of {len(frames)} runs: {band_label(plan)}",
        "quantiles": QUANTILES, "quantities": list(QUANTITIES),
    }
    return table, summary


def write_band(table: pd.DataFrame, summary: dict, out: str | Path) -> list[Path]:
    """band.csv and band.json beside it, both or neither (never NaN)."""
    out = Path(out)
    return write_files_atomic({out: csv_text(table, out),
                               out.with_suffix(".json"): json.dumps(summary, indent=2) + "\n"})


def say_stderr(message: str) -> None:
    print(f"[compare] {message}", file=sys.stderr)
