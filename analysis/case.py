"""Analysis of one DEM case folder (one bed, one angle): the I/O glue between the modules.

Reads ``dumps/window_t<T>.lammpstrj[.gz]``, ``series.dat``, ``density_series.dat`` (if there:
the dense h_bulk(t), see bulk_series.py) and ``run.json`` (data contract in
lammps_inputs/OUTPUTS.md) and builds five tables: profiles, layer, timeseries, spectrum,
steady (columns documented in analysis/OUTPUTS.md). Nothing is written until every table is
computed, and every file goes through ``write_csv_atomic``.
"""

from __future__ import annotations

import json
import math
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from . import bulk_series, chunks, layer, series
from .atomic_io import write_csv_atomic
from .dumps import REQUIRED_COLUMNS, STRESS_COLUMNS, DumpError, read_dump
from .profiles import n_strips_for, strip_profile
from .reynolds import reynolds_number

_WINDOW = re.compile(r"^window_t(?P<t>[0-9.eE+-]+)\.lammpstrj(\.gz)?$")
FLOWING_TYPE = 1


@dataclass
class CaseSettings:
    """Knobs of one case analysis (CLI flags; run.json fills what is left as None)."""

    theta_deg: float | None = None
    e_n: float | None = None
    y0: float | None = None  # profile origin in dump coordinates (top of the base)
    dt: float | None = None  # MD time step, only needed if dumps lack ITEM: TIME
    rho_p: float = 1.0
    thickness: float = 1.0
    snapshots: int = 60
    bulk: tuple[float, float] = layer.BULK_RANGE
    steady_block: float = 20.0
    steady_tol: float = 0.05


@dataclass
class CaseTables:
    profiles: pd.DataFrame
    layer: pd.DataFrame
    timeseries: pd.DataFrame
    spectrum: pd.DataFrame
    steady: pd.DataFrame
    chunk_check: pd.DataFrame | None = None  # only when the case has chunks.dat


def _run_info(case_dir: Path) -> dict:
    path = case_dir / "run.json"
    if not path.exists():
        return {}
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc


def _first(info: dict, *keys: str) -> float | None:
    for key in keys:
        if key in info and info[key] is not None:
            return float(info[key])
    return None


def resolve_settings(case_dir: Path, settings: CaseSettings) -> CaseSettings:
    """Fill unset knobs from run.json; validate every knob, naming it and its range."""
    info = _run_info(case_dir)
    s = CaseSettings(**vars(settings))
    if s.theta_deg is None:
        s.theta_deg = _first(info, "theta_deg", "theta")
    if s.e_n is None:
        s.e_n = _first(info, "e_n", "restitution")
    if s.y0 is None:
        s.y0 = _first(info, "y_origin", "base_top", "base_origin")
        s.y0 = 0.0 if s.y0 is None else s.y0
    if s.dt is None:
        s.dt = _first(info, "dt", "timestep")
    if s.theta_deg is None or not (0.0 <= s.theta_deg < 90.0):
        raise ValueError(f"theta_deg must be in [0, 90) degrees (flag --theta or run.json), "
                         f"got {s.theta_deg!r}")
    if s.e_n is None or not (0.0 < s.e_n <= 1.0):
        raise ValueError(f"e_n must be in (0, 1] (flag --e-n or run.json), got {s.e_n!r}")
    if not s.thickness > 0:
        raise ValueError(f"strip thickness must be > 0 (in d), got {s.thickness!r}")
    if s.snapshots < 1:
        raise ValueError(f"snapshots per window must be >= 1, got {s.snapshots!r}")
    if not s.rho_p > 0:
        raise ValueError(f"rho_p must be > 0, got {s.rho_p!r}")
    layer.check_bulk_range(*s.bulk)
    return s


def window_files(case_dir: Path) -> list[tuple[float, Path]]:
    """All ``dumps/window_t<T>.lammpstrj[.gz]`` sorted by report time T."""
    folder = case_dir / "dumps"
    found = []
    if folder.is_dir():
        for path in folder.iterdir():
            match = _WINDOW.match(path.name)
            if match:
                found.append((float(match["t"]), path))
    if not found:
        raise FileNotFoundError(f"{folder}: no window_t<T>.lammpstrj[.gz] dump files")
    return sorted(found)


def window_profile(
    path: Path, report_time: float, s: CaseSettings, with_centre: bool = False
) -> tuple[pd.DataFrame, dict, pd.DataFrame | None]:
    """Strip profile and layer measures of one dump window (+ centre-binned table if asked)."""
    dump = read_dump(path, REQUIRED_COLUMNS, expected_snapshots=s.snapshots)
    flowing = dump.column("type")[0] == FLOWING_TYPE
    if not flowing.any():
        raise DumpError(f"{path}: empty window: no flowing (type {FLOWING_TYPE}) disks")
    if dump.times is not None:
        times = dump.times
    elif s.dt is not None:
        times = dump.timesteps * s.dt
    else:
        raise DumpError(f"{path}: no ITEM: TIME and no dt (run.json or --dt) to convert steps")
    if abs(times[-1] - report_time) > 1e-6 * max(1.0, abs(report_time)):
        raise DumpError(
            f"{path}: last snapshot at t = {times[-1]:g}, file name says {report_time:g}"
        )
    pick = (slice(None), flowing)
    y = dump.column("y")[pick] - s.y0
    radius = dump.column("radius")[pick]
    stress = None
    if all(dump.has(c) for c in STRESS_COLUMNS):
        stress = np.stack([dump.column(c)[pick] for c in STRESS_COLUMNS], axis=-1)
    box_length = dump.box_length_x()
    top = layer.h_max_of_snapshots(y, radius)
    n_strips = n_strips_for(float(top.max()), 0.0, s.thickness)
    prof = strip_profile(
        y, radius, dump.column("vx")[pick], dump.column("vy")[pick], box_length, stress,
        y0=0.0, thickness=s.thickness, n_strips=n_strips, rho_p=s.rho_p,
    )
    h_max = float(top.mean())
    total_area = float(np.sum(math.pi * radius[0] ** 2))
    phi_bulk = layer.bulk_average(prof, "phi", h_max, s.bulk)
    h_bulk = layer.bulk_height(total_area, box_length, phi_bulk)
    v_avg = layer.layer_average_velocity(prof, h_max)
    mask = layer.bulk_mask(prof, h_max, s.bulk)
    ok = mask & (prof["rheology_defined"].to_numpy() == 1)
    if not ok.any():
        raise ValueError(f"{path}: no bulk strip with P > 0 and gdot != 0 (is the layer flowing?)")
    bulk = prof.loc[ok]
    p_bulk = float(bulk["P"].mean())
    eta_bulk = float(bulk["eta"].mean())
    rho_avg = s.rho_p * phi_bulk
    measures = {
        "t": report_time,
        "h_max": h_max,
        "h_bulk": h_bulk,
        "v_avg": v_avg,
        "v_slip": layer.slip_velocity(prof),
        "phi_bulk": phi_bulk,
        "I_bulk": float(bulk["I"].mean()),
        "mu_bulk": float(bulk["mu"].mean()),
        "P_bulk": p_bulk,
        "N1_over_P_bulk": float((bulk["N1"] / bulk["P"]).mean()),
        "eta_bulk": eta_bulk,
        "Re_hmax": reynolds_number(rho_avg, v_avg, h_max, eta_bulk) if eta_bulk > 0 else 0.0,
        "Re_hbulk": reynolds_number(rho_avg, v_avg, h_bulk, eta_bulk) if eta_bulk > 0 else 0.0,
        "n_bulk_strips": int(ok.sum()),
        "has_contact_stress": int(stress is not None),
    }
    measures["area_per_length"] = total_area / box_length  # popped: for h_bulk(t), not a column
    centre = None
    if with_centre:
        centre = chunks.centre_binned_number_profile(
            y, radius, dump.column("vx")[pick], box_length, n_strips, s.rho_p
        )
    prof.insert(0, "t", report_time)
    return prof, measures, centre


def _dense_series(case_dir: Path, area_per_length: float,
                  bulk: tuple[float, float] = layer.BULK_RANGE) -> pd.DataFrame:
    """series.dat with h_bulk(t): from density_series.dat when the case has it, else 2 com_y."""
    frame = series.read_series(case_dir / "series.dat", ("time", "ke", "com_y", "h_max"))
    out = pd.DataFrame({"t": frame["time"], "ke": frame["ke"], "com_y": frame["com_y"],
                        "h_max": frame["h_max"]})
    two_com_y = 2.0 * frame["com_y"].to_numpy()  # uniform-layer equivalent height
    dense = bulk_series.h_bulk_series(case_dir, area_per_length, two_com_y, len(frame), bulk)
    if dense is not None:
        out["h_bulk"] = dense.h_bulk
        out["phi_bulk"] = dense.phi_bulk
        source = bulk_series.DENSITY_FILE
    else:  # old case folders: no dense profile, the proxy (com/h_bulk ratio 1/2 by design)
        out["h_bulk"] = two_com_y
        source = "2*com_y"
    for extra in ("vcom_x", "n_flow"):
        if extra in frame.columns:
            out[extra] = frame[extra]
    out.attrs["h_bulk_source"] = source
    return out


def _mean_err(values: pd.Series) -> tuple[float, float]:
    n = len(values)
    mean = float(values.mean())
    err = float(values.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
    return mean, err


def analyse_case(
    case_dir: str | Path, settings: CaseSettings, progress: Callable[[str], None] | None = None
) -> CaseTables:
    """Compute every table of one case (nothing written)."""
    case_dir = Path(case_dir)
    say = progress or (lambda msg: print(msg, file=sys.stderr, flush=True))
    s = resolve_settings(case_dir, settings)
    windows = window_files(case_dir)
    profiles, measures, checks = [], [], []
    chunk_path = case_dir / "chunks.dat"
    blocks = chunks.read_ave_chunk(chunk_path) if chunk_path.exists() else None
    if blocks is not None and s.thickness != 1.0:
        say("[analysis] chunks.dat skipped: LAMMPS bins are 1 d, strips are not")
        blocks = None
    for k, (report_time, path) in enumerate(windows, 1):
        prof, meas, centre = window_profile(path, report_time, s, blocks is not None)
        profiles.append(prof)
        measures.append(meas)
        if blocks is not None:
            steps = sorted(blocks)
            step = (int(round(report_time / s.dt)) if s.dt else None)
            block = blocks.get(step) if step is not None else None
            if block is None and len(steps) == len(windows):
                block = blocks[steps[k - 1]]  # one block per window, in order
            if block is None:
                raise ValueError(f"{chunk_path}: no block for the window ending at t = "
                                 f"{report_time:g}")
            check = chunks.chunk_check(block, prof, centre)
            check.insert(0, "t", report_time)
            checks.append(check)
        say(f"[analysis] window {k}/{len(windows)} t={report_time:g}: "
            f"I_bulk={meas['I_bulk']:.3g} phi_bulk={meas['phi_bulk']:.3g}")
    area_per_length = measures[0]["area_per_length"]
    for meas in measures:
        meas.pop("area_per_length")
    layer_table = pd.DataFrame(measures)
    dense = _dense_series(case_dir, area_per_length, s.bulk)
    say(f"[analysis] h_bulk(t) from {dense.attrs['h_bulk_source']}")
    t = dense["t"].to_numpy()
    dt_series = float(np.median(np.diff(t)))
    steady = series.detect_steady(t, dense["ke"].to_numpy(), s.steady_block, s.steady_tol)
    t_spec = steady.t_start if steady.is_steady else float(t[-1] - 0.25 * (t[-1] - t[0]))
    window = dense[dense["t"] >= t_spec]
    spectrum = {}
    peaks = {}
    for name in ("com_y", "h_bulk", "ke"):
        freq, amp = series.amplitude_spectrum(window[name].to_numpy(), dt_series)
        spectrum["f"] = freq
        spectrum[f"A_{name}"] = amp
        peaks[name] = series.dominant_peak(window[name].to_numpy(), dt_series)
    spectrum_table = pd.DataFrame(spectrum)

    in_steady = layer_table[layer_table["t"] >= steady.t_start] if steady.is_steady else []
    if len(in_steady) == 0:
        in_steady = layer_table.iloc[[-1]]  # not steady: report the last window, flagged
    row: dict = {"theta_deg": s.theta_deg, "e_n": s.e_n, "is_steady": int(steady.is_steady),
                 "t_steady": steady.t_start, "steady_reason": steady.reason,
                 "n_windows": len(in_steady), "ke_steady": steady.mean}
    for col in ("I_bulk", "mu_bulk", "phi_bulk", "N1_over_P_bulk"):
        row[col], row[f"{col}_err"] = _mean_err(in_steady[col])
    for col in ("P_bulk", "eta_bulk", "v_avg", "h_max", "h_bulk", "Re_hmax", "Re_hbulk",
                "v_slip"):
        row[col] = float(in_steady[col].mean())
    try:
        slip = layer.fit_slip(layer_table["t"].to_numpy(), layer_table["v_slip"].to_numpy())
        row.update(v_ss=slip.v_ss, v_ss_err=slip.v_ss_err, t_s=slip.t_s, t_s_err=slip.t_s_err,
                   slip_scatter=slip.scatter, slip_fit_ok=1)
    except (ValueError, RuntimeError) as exc:
        say(f"[analysis] slip fit skipped: {exc}")
        row.update(v_ss=row["v_slip"], v_ss_err=0.0, t_s=0.0, t_s_err=0.0, slip_scatter=0.0,
                   slip_fit_ok=0)
    row["spectrum_t_start"] = t_spec
    row["h_bulk_series_source"] = dense.attrs["h_bulk_source"]
    row["delta_h_bulk"] = float(window["h_bulk"].max() - window["h_bulk"].min())
    for name, peak in peaks.items():
        row[f"{name}_verdict"] = peak.verdict
        row[f"{name}_f_peak"] = peak.frequency
        row[f"{name}_A_peak"] = peak.amplitude
        row[f"{name}_peak_power_ratio"] = peak.power_ratio
    say(f"[analysis] steady={steady.is_steady} from t={steady.t_start:g}; com_y: "
        f"{peaks['com_y'].verdict} f={peaks['com_y'].frequency:.3g}")
    return CaseTables(
        profiles=pd.concat(profiles, ignore_index=True),
        layer=layer_table,
        timeseries=dense,
        spectrum=spectrum_table,
        steady=pd.DataFrame([row]),
        chunk_check=pd.concat(checks, ignore_index=True) if checks else None,
    )


def write_case(tables: CaseTables, out_dir: str | Path) -> list[Path]:
    """Write the five CSVs (and chunk_check.csv when there is one) atomically into out_dir."""
    out_dir = Path(out_dir)
    names = ["profiles", "layer", "timeseries", "spectrum", "steady"]
    if tables.chunk_check is not None:
        names.append("chunk_check")
    return [write_csv_atomic(getattr(tables, name), out_dir / f"{name}.csv") for name in names]
