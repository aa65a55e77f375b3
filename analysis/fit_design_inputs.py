"""The inputs of a fit forecast (analysis.fit_design): the steady I the paper's model reaches at
each planned angle, the paper's parameters, and each point's 1-sigma, given or measured.

``python -m analysis fit-design`` reads them; the forecast itself is plain numerics.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from continuum.laws import LAWS

from .fits import KIND_COLUMNS
from .readers import read_steady_files

#: the continuum twin's scene: MK + N1 + dilatancy (the paper's full model)
DEFAULT_SCENE = Path(__file__).resolve().parents[1] / "config" / "scenes" / "mk_n1.yaml"


def paper_steady_inertial(theta_deg: Sequence[float], e_n: float,
                          scene_path: str | Path = DEFAULT_SCENE) -> np.ndarray:
    """The uniform steady I of the paper's model at each angle (Eq. 16 with Tables II-IV);
    an angle without a steady state is an error that names it."""
    from continuum.references import exact_steady
    from continuum.scene import load_scene

    out = []
    for theta in theta_deg:
        scene = load_scene(scene_path, [("angle", float(theta)), ("e_n", e_n),
                                        ("parameters", "paper"), ("effects.slip", "none")])
        state, reason = exact_steady(scene)
        if state is None:
            raise ValueError(f"the paper's model has no steady state at {theta:g} deg, "
                             f"e_n {e_n:g}: {reason}")
        out.append(state.I)
    return np.asarray(out)


def paper_laws(e_n: float) -> tuple[dict[str, dict[str, float]], list[str]]:
    """The paper's parameters of every registered law at ``e_n``, and the laws it has none
    for (e.g. JFP and linear exist for e_n 0.5 only)."""
    from continuum.parameters import ParameterError, load_parameters

    table = load_parameters("paper")
    found, absent = {}, []
    for name in LAWS:
        try:
            found[name] = table.law(name, e_n)
        except ParameterError:
            absent.append(name)
    return found, absent


def parse_sigmas(pairs: Iterable[str]) -> dict[str, float]:
    """``mu=0.004 phi=0.002 n1=0.01`` as kind -> 1-sigma (each > 0, each kind known)."""
    out = {}
    for pair in pairs:
        kind, sep, text = pair.partition("=")
        if not sep or kind not in KIND_COLUMNS:
            raise ValueError(f"--sigma {pair!r}: expected KIND=VALUE with KIND one of "
                             f"{', '.join(KIND_COLUMNS)}")
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"--sigma {pair!r}: {text!r} is not a number") from None
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"--sigma {pair!r}: must be finite and > 0")
        out[kind] = value
    return out


def measured_sigmas(paths: Iterable[str | Path], e_n: float) -> pd.DataFrame:
    """Per steady case of ``e_n`` in the steady.csv files: its angle and the standard error of
    each kind's bulk value (``mu``, ``phi``, ``n1`` columns). Cases not steady, without bulk
    rheology or without a positive error are left out; none left is an error."""
    data = read_steady_files(paths)
    if "e_n" in data.columns:
        data = data[abs(data["e_n"] - e_n) < 1e-9]
    if "is_steady" in data.columns:
        data = data[data["is_steady"] == 1]
    data = data[data["left_out"] == ""]
    for kind, column in KIND_COLUMNS.items():
        err = f"{column}_err"
        if err not in data.columns:
            raise ValueError(f"steady files lack {err}: cannot measure the {kind} sigmas")
    frame = pd.DataFrame({"theta_deg": data["theta_deg"].to_numpy(dtype=float),
                          **{kind: data[f"{c}_err"].to_numpy(dtype=float)
                             for kind, c in KIND_COLUMNS.items()}})
    frame = frame[(frame[list(KIND_COLUMNS)] > 0).all(axis=1)]
    if frame.empty:
        raise ValueError(f"no steady case of e_n {e_n:g} with positive standard errors in "
                         f"{', '.join(map(str, paths))}")
    return frame.sort_values("theta_deg").reset_index(drop=True)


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
            angles = measured["theta_deg"].to_numpy()
            nearest = np.abs(theta[:, None] - angles[None, :]).argmin(axis=1)
            out[kind] = measured[kind].to_numpy()[nearest]
        else:
            raise ValueError(f"no sigma for kind {kind!r}: give --sigma {kind}=VALUE or "
                             "--measured steady.csv files")
    return out
