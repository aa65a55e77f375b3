"""The inputs and the table of a fit forecast (its numerics: analysis.fit_design): the steady
I the paper's model reaches at each planned angle, the paper's parameters, each point's
1-sigma (given or measured), and the forecast beside what a real fit (fit.yaml) got.

``python -m reproduce fit-design`` reads and writes them. It lives here, not in analysis: the
paper model's steady state needs the continuum's scenes, and the DEM analysis' code (what
reruns every analysis job when it changes) must not depend on them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.case_files import read_steady_files
from analysis.fits import KIND_COLUMNS, KIND_COVARIANCES
from continuum.laws import LAWS
from continuum.parameters import ParameterError, load_parameters

from .steady_bulk import paper_steady

#: the kind name of I's own 1-sigma (``--sigma I=...``; the measured ``I_bulk_err``)
INERTIAL_KIND = "I"
#: every kind a 1-sigma can be given for
SIGMA_KINDS = (*KIND_COLUMNS, INERTIAL_KIND)

#: the continuum twin's scene: MK + N1 + dilatancy (the paper's full model)
DEFAULT_SCENE = Path(__file__).resolve().parents[1] / "config" / "scenes" / "mk_n1.yaml"


def paper_steady_states(theta_deg: Sequence[float], e_n: float,
                        scene_path: str | Path = DEFAULT_SCENE
                        ) -> tuple[dict[float, float], dict[float, str]]:
    """The uniform steady I of the paper's model at each angle (Eq. 16 with Tables II-IV;
    :func:`reproduce.steady_bulk.paper_steady`), as {angle: I}, and {angle: why there is
    none} for the angles without a steady state."""
    found, missing = {}, {}
    for theta in theta_deg:
        state, reason = paper_steady(scene_path, float(theta), e_n)
        if state is None:
            missing[float(theta)] = reason
        else:
            found[float(theta)] = state["I"]
    return found, missing


def paper_steady_inertial(theta_deg: Sequence[float], e_n: float,
                          scene_path: str | Path = DEFAULT_SCENE) -> np.ndarray:
    """:func:`paper_steady_states` at every angle; an angle without a steady state is an
    error that names it."""
    found, missing = paper_steady_states(theta_deg, e_n, scene_path)
    if missing:
        raise ValueError(f"e_n {e_n:g}: {next(iter(missing.values()))}")
    return np.asarray([found[float(t)] for t in theta_deg])


def paper_laws(e_n: float) -> tuple[dict[str, dict[str, float]], list[str]]:
    """The paper's parameters of every registered law at ``e_n``, and the laws it has none
    for (e.g. JFP and linear exist for e_n 0.5 only)."""
    table = load_parameters("paper")
    found, absent = {}, []
    for name in LAWS:
        try:
            found[name] = table.law(name, e_n)
        except ParameterError:
            absent.append(name)
    return found, absent


def parse_sigmas(pairs: Iterable[str]) -> dict[str, float]:
    """``mu=0.004 phi=0.002 n1=0.01 I=0.005`` as kind -> 1-sigma (each > 0, each kind
    known; I: each point's I, for effective sigmas)."""
    out = {}
    for pair in pairs:
        kind, sep, text = pair.partition("=")
        if not sep or kind not in SIGMA_KINDS:
            raise ValueError(f"--sigma {pair!r}: expected KIND=VALUE with KIND one of "
                             f"{', '.join(SIGMA_KINDS)}")
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"--sigma {pair!r}: {text!r} is not a number") from None
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"--sigma {pair!r}: must be finite and > 0")
        out[kind] = value
    return out


def measured_sigmas(paths: Iterable[str | Path], e_n: float, steady_only: bool = True
                    ) -> pd.DataFrame:
    """Per case of ``e_n`` in the steady.csv files: its angle and the standard error of each
    kind's bulk value (``mu``, ``phi``, ``n1`` columns), and where the files have them I's
    (``I``) and its covariance with each kind (``<kind>_I_cov``). Cases without bulk rheology
    or without a positive error are left out, and (``steady_only``) those not steady; none
    left is an error."""
    paths = list(paths)
    data = read_steady_files(paths)
    if "e_n" in data.columns:
        data = data[abs(data["e_n"] - e_n) < 1e-9]
    if steady_only and "is_steady" in data.columns:
        data = data[data["is_steady"] == 1]
    data = data[data["left_out"] == ""]
    for kind, column in KIND_COLUMNS.items():
        err = f"{column}_err"
        if err not in data.columns:
            raise ValueError(f"steady files lack {err}: cannot measure the {kind} sigmas")
    frame = pd.DataFrame({"theta_deg": data["theta_deg"].to_numpy(dtype=float),
                          **{kind: data[f"{c}_err"].to_numpy(dtype=float)
                             for kind, c in KIND_COLUMNS.items()}})
    if "I_bulk_err" in data.columns:
        frame[INERTIAL_KIND] = data["I_bulk_err"].to_numpy(dtype=float)
        for kind, column in KIND_COVARIANCES.items():
            if column in data.columns:
                frame[f"{kind}_I_cov"] = data[column].to_numpy(dtype=float)
    frame = frame[(frame[list(KIND_COLUMNS)] > 0).all(axis=1)]
    frame = frame.dropna(axis=1)  # a column blank in some case is not measured
    if frame.empty:
        which = "steady case" if steady_only else "case"
        raise ValueError(f"no {which} of e_n {e_n:g} with positive standard errors in "
                         f"{', '.join(map(str, paths))}")
    return frame.sort_values("theta_deg").reset_index(drop=True)


#: sigma_source when no case has a standard error to take (e.g. runs of one window each)
NO_SIGMA = "none: no case has a positive standard error (runs too short); no forecast"


def choose_sigmas(paths: Sequence[str | Path], e_n: float, unsteady_fallback: bool
                  ) -> tuple[pd.DataFrame | None, str]:
    """The measured sigmas and where they come from: the steady cases; with
    ``unsteady_fallback``, else all cases, else none (:data:`NO_SIGMA`)."""
    try:
        return measured_sigmas(paths, e_n), "steady cases"
    except ValueError:
        if not unsteady_fallback:
            raise
    try:
        return (measured_sigmas(paths, e_n, steady_only=False),
                "all cases (none steady: their bulk means drift)")
    except ValueError:
        return None, NO_SIGMA


def _nearest(theta: np.ndarray, measured: pd.DataFrame) -> np.ndarray:
    """The row of ``measured`` whose angle is nearest each planned angle."""
    angles = measured["theta_deg"].to_numpy()
    return np.abs(theta[:, None] - angles[None, :]).argmin(axis=1)


def sigmas_at(theta_deg: Sequence[float], measured: pd.DataFrame | None,
              given: Mapping[str, float]) -> dict[str, np.ndarray]:
    """Each kind's 1-sigma at each planned angle: ``given`` (one value for every angle) where
    set, else the measured standard error of the nearest measured angle."""
    theta = np.asarray(theta_deg, dtype=float)
    out = {}
    for kind in KIND_COLUMNS:
        if kind in given:
            out[kind] = np.full(theta.size, given[kind])
        elif measured is not None:
            out[kind] = measured[kind].to_numpy()[_nearest(theta, measured)]
        else:
            raise ValueError(f"no sigma for kind {kind!r}: give --sigma {kind}=VALUE or "
                             "--measured steady.csv files")
    return out


def inertial_errors_at(theta_deg: Sequence[float], measured: pd.DataFrame | None,
                       given: Mapping[str, float]
                       ) -> tuple[np.ndarray | None, dict[str, np.ndarray]]:
    """I's 1-sigma at each planned angle (``given["I"]``, else the nearest measured angle's,
    else None: no effective sigmas) and its covariance with each kind, measured at the same
    angle, for the kinds whose sigma and I's are both measured (else none: taken as 0)."""
    theta = np.asarray(theta_deg, dtype=float)
    if INERTIAL_KIND in given:
        return np.full(theta.size, given[INERTIAL_KIND]), {}
    if measured is None or INERTIAL_KIND not in measured.columns:
        return None, {}
    nearest = _nearest(theta, measured)
    covariances = {kind: measured[f"{kind}_I_cov"].to_numpy()[nearest] for kind in KIND_COLUMNS
                   if kind not in given and f"{kind}_I_cov" in measured.columns}
    return measured[INERTIAL_KIND].to_numpy()[nearest], covariances


def fitted(fit: Mapping | None, law: str, e_n_key: str) -> tuple[dict, dict, str]:
    """A fit.yaml's values and 1-sigmas of ``law`` at ``e_n_key``, or why it has none."""
    if fit is None:
        return {}, {}, "no fit given"
    value = (fit.get("rheology") or {}).get(law, {}).get(e_n_key)
    error = (fit.get("uncertainty") or {}).get(law, {}).get(e_n_key)
    if value is None or error is None:
        info = (fit.get("fit_info") or {}).get(law)
        why = info.get("skipped") if isinstance(info, dict) else None
        return {}, {}, f"not fitted: {why}" if why else "not fitted"
    return dict(value), dict(error), ""


def forecast_table(rows: Sequence, e_n: float, fit: Mapping | None, sigma_source: str,
                   angles: Sequence[float]) -> pd.DataFrame:
    """One row per law parameter: the paper's value, the forecast 1-sigma and verdict, and
    what the fit got (value, 1-sigma, verdict, or why there is none). A NaN forecast sigma
    means no forecast was made (no sigma to make it with), an infinite one that the points
    cannot fix the parameter. Undefined cells are empty strings, never NaN."""
    key = f"{e_n:g}"
    out = []
    for r in rows:
        forecast = np.isfinite(r.sigma)
        value, error, note = fitted(fit, r.law, key)
        fit_value, fit_sigma = value.get(r.parameter), error.get(r.parameter)
        out.append({
            "e_n": e_n, "law": r.law, "parameter": r.parameter, "paper_value": r.value,
            "forecast_sigma": r.sigma if forecast else "",
            "forecast_relative": r.relative if np.isfinite(r.relative) else "",
            "forecast_determined": int(r.determined) if forecast or np.isinf(r.sigma) else "",
            "n_points": r.n_points,
            "fit_value": "" if fit_value is None else float(fit_value),
            "fit_sigma": "" if fit_sigma is None else float(fit_sigma),
            "fit_determined": "" if fit_sigma is None else
            int(bool(np.isfinite(fit_sigma) and fit_sigma < abs(fit_value))),
            "fit_note": note, "sigma_source": sigma_source,
            "angles": " ".join(f"{a:g}" for a in angles),
        })
    return pd.DataFrame(out)
