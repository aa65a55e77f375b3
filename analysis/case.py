"""Analysis of one DEM case folder (one bed, one angle): the I/O glue between the modules.

Reads ``dumps/window_t<T>.lammpstrj[.gz]``, ``series.dat``, ``density_series.dat`` (if there:
the dense h_bulk(t), see bulk_series.py) and ``run.json`` (data contract in
lammps_inputs/OUTPUTS.md) and builds five tables: profiles, layer, timeseries, spectrum,
steady (columns documented in analysis/OUTPUTS.md). Nothing is written until every table is
computed, and every file goes through ``write_csv_atomic``.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from chuteflow.atomic_io import blank_undefined, csv_text, write_files_atomic
from chuteflow.definitions import SNAPSHOTS_PER_WINDOW
from chuteflow.dem_files import DENSITY_SERIES, RUN_INFO, read_chute
from chuteflow.dumps import REQUIRED_COLUMNS, STRESS_COLUMNS, DumpError, read_dump
from chuteflow.observables import analysis_columns
from chuteflow.readers import first_number

from . import bulk_series, chunks, layer, series, uncertainty
from .case_files import (
    CASE_TABLES,
    SPECTRUM_QUANTITIES,
    WINDOW_ERROR_COLUMNS,
    check_written_columns,
)
from .profiles import n_strips_for, strip_profile
from .reynolds import reynolds_number

#: the series.dat columns the analysis reads, and those it copies to timeseries.csv
SERIES_READ = analysis_columns("required")
SERIES_PASSED = analysis_columns("passed")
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
    snapshots: int = SNAPSHOTS_PER_WINDOW
    bulk: tuple[float, float] = layer.BULK_RANGE
    steady_alpha: float = series.STEADY_ALPHA
    rest_ke: float = series.REST_KE
    stress: bool | None = None  # run.json 'stress': the dumps must then carry sxx syy sxy
    n_atoms: int | None = None  # run.json n_flow + n_base: every dump snapshot holds them all


@dataclass
class CaseTables:
    profiles: pd.DataFrame
    layer: pd.DataFrame
    timeseries: pd.DataFrame
    spectrum: pd.DataFrame
    steady: pd.DataFrame
    chunk_check: pd.DataFrame | None = None  # only when the case has chunks.dat


def _check_finite(name: str, value: float | None, allow_none: bool = True) -> None:
    if value is None and allow_none:
        return
    if value is None or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")


def _need(value: float | None, name: str, flag: str, keys: str, run_json: Path) -> None:
    """A knob with no flag and no run.json key: say which key or flag is missing."""
    if value is not None:
        return
    if run_json.exists():
        raise ValueError(f"{run_json}: no key {keys} (and no {flag}) for {name}")
    raise ValueError(f"{name}: no {flag} and no run.json in {run_json.parent}")


def resolve_settings(case_dir: Path, settings: CaseSettings) -> CaseSettings:
    """Fill unset knobs from run.json; validate every knob, naming it and its range."""
    case_dir = Path(case_dir)
    if not case_dir.is_dir():
        raise FileNotFoundError(f"case folder not found: {case_dir}")
    run_json = case_dir / RUN_INFO
    info = read_chute(case_dir, missing_ok=True).info
    where = str(run_json)
    s = CaseSettings(**vars(settings))
    if s.theta_deg is None:
        s.theta_deg = first_number(info, ("theta_deg", "theta",), where)
        _need(s.theta_deg, "theta", "--theta", "'theta' or 'theta_deg'", run_json)
    if s.e_n is None:
        s.e_n = first_number(info, ("e_n", "restitution",), where)
        _need(s.e_n, "e_n", "--e-n", "'e_n'", run_json)
    if s.y0 is None:
        s.y0 = first_number(info, ("y_origin", "base_top", "base_origin",), where)
        s.y0 = 0.0 if s.y0 is None else s.y0
    if s.dt is None:
        s.dt = first_number(info, ("dt", "timestep",), where)
    if s.stress is None:
        stress = info.get("stress")
        if stress is not None and not isinstance(stress, bool):
            raise ValueError(f"{where}: key 'stress' = {stress!r} must be true or false")
        s.stress = bool(stress)
    if s.n_atoms is None:
        counts = [first_number(info, (key,), where) for key in ("n_flow", "n_base")]
        s.n_atoms = None if None in counts else int(sum(counts))
    if not (0.0 <= s.theta_deg < 90.0):
        raise ValueError(f"theta_deg must be in [0, 90) degrees (flag --theta or run.json), "
                         f"got {s.theta_deg!r}")
    if not (0.0 < s.e_n <= 1.0):
        raise ValueError(f"e_n must be in (0, 1] (flag --e-n or run.json), got {s.e_n!r}")
    _check_finite("y0 (--y0 or run.json y_origin)", s.y0)
    if s.dt is not None and not (math.isfinite(s.dt) and s.dt > 0):
        raise ValueError(f"dt (--dt or run.json) must be > 0 and finite, got {s.dt!r}")
    if not (math.isfinite(s.thickness) and s.thickness > 0):
        raise ValueError(f"strip thickness must be > 0 (in d), got {s.thickness!r}")
    if s.snapshots < 1:
        raise ValueError(f"snapshots per window must be >= 1, got {s.snapshots!r}")
    if not (math.isfinite(s.rho_p) and s.rho_p > 0):
        raise ValueError(f"rho_p must be > 0 and finite, got {s.rho_p!r}")
    layer.check_bulk_range(*s.bulk)
    series.check_steady_knobs(s.steady_alpha, s.rest_ke)
    return s


def _check_window_times(dump, path: Path, report_time: float, s: CaseSettings) -> None:
    """The window ends at the report time its file name says (times from the dump or dt)."""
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


def _contact_stress(dump, path: Path, pick: tuple, s: CaseSettings) -> np.ndarray | None:
    """The flowing disks' sxx, syy, sxy (None without stress); all three or an error."""
    present = [c for c in STRESS_COLUMNS if dump.has(c)]
    if s.stress and len(present) < len(STRESS_COLUMNS) or 0 < len(present) < len(
            STRESS_COLUMNS):
        missing = [c for c in STRESS_COLUMNS if c not in present]
        raise DumpError(f"{path}: no stress column(s) {', '.join(missing)} although "
                        f"{'run.json says stress: true' if s.stress else 'some are there'}; "
                        f"the dump has {', '.join(dump.columns)} (without them P would be "
                        "the kinetic part only)")
    if not present:
        return None
    return np.stack([dump.column(c)[pick] for c in STRESS_COLUMNS], axis=-1)


def _layer_measures(prof: pd.DataFrame, report_time: float, h_max: float, total_area: float,
                    box_length: float, s: CaseSettings, has_stress: bool) -> dict:
    """One layer.csv row: heights, v_avg, slip and the bulk averages of the profile."""
    # a layer thinned out at a steep angle (or a layer of a few disks) can leave the bulk band
    # of h_max without a strip centre or a disk (phi_bulk = 0: h_bulk undefined) or without a
    # strip where mu, I are defined: then the bulk measures are undefined (empty in layer.csv,
    # bulk_defined = 0), not an error
    mask = layer.bulk_mask(prof, h_max, s.bulk, allow_empty=True)
    phi_bulk = float(prof.loc[mask, "phi"].mean()) if mask.any() else 0.0
    h_bulk = layer.bulk_height(total_area, box_length, phi_bulk) if phi_bulk > 0 else math.nan
    v_avg = layer.layer_average_velocity(prof, h_max)
    ok = mask & (prof["rheology_defined"].to_numpy() == 1) & (phi_bulk > 0)
    bulk = prof.loc[ok]
    defined = bool(ok.any())
    nan = math.nan
    p_bulk = float(bulk["P"].mean()) if defined else nan
    eta_bulk = float(bulk["eta"].mean()) if defined else nan
    rho_avg = s.rho_p * phi_bulk

    def reynolds(h: float) -> float:
        if not defined:
            return nan
        return reynolds_number(rho_avg, v_avg, h, eta_bulk) if eta_bulk > 0 else 0.0

    return {
        "t": report_time,
        "h_max": h_max,
        "h_bulk": h_bulk,
        "v_avg": v_avg,
        "v_slip": layer.slip_velocity(prof),
        "phi_bulk": phi_bulk,
        "I_bulk": float(bulk["I"].mean()) if defined else nan,
        "mu_bulk": float(bulk["mu"].mean()) if defined else nan,
        "P_bulk": p_bulk,
        "N1_over_P_bulk": float((bulk["N1"] / bulk["P"]).mean()) if defined else nan,
        "eta_bulk": eta_bulk,
        "Re_hmax": reynolds(h_max),
        "Re_hbulk": reynolds(h_bulk),
        "n_bulk_strips": int(ok.sum()),
        "bulk_defined": int(defined),
        "bulk_sparse": int(layer.has_sparse_strip(prof, mask)),
        "has_contact_stress": int(has_stress),
    }


def window_profile(
    path: Path, report_time: float, s: CaseSettings, with_centre: bool = False
) -> tuple[pd.DataFrame, dict, pd.DataFrame | None]:
    """Strip profile and layer measures of one dump window (+ centre-binned table if asked)."""
    dump = read_dump(path, REQUIRED_COLUMNS, expected_snapshots=s.snapshots,
                     expected_atoms=s.n_atoms)
    flowing = dump.column("type")[0] == FLOWING_TYPE
    if not flowing.any():
        raise DumpError(f"{path}: empty window: no flowing (type {FLOWING_TYPE}) disks")
    _check_window_times(dump, path, report_time, s)
    pick = (slice(None), flowing)
    y = dump.column("y")[pick] - s.y0
    radius = dump.column("radius")[pick]
    stress = _contact_stress(dump, path, pick, s)
    box_length = dump.box_length_x()
    top = layer.h_max_of_snapshots(y, radius)
    n_strips = n_strips_for(float(top.max()), 0.0, s.thickness)
    prof = strip_profile(
        y, radius, dump.column("vx")[pick], dump.column("vy")[pick], box_length, stress,
        y0=0.0, thickness=s.thickness, n_strips=n_strips, rho_p=s.rho_p,
    )
    total_area = float(np.sum(math.pi * radius[0] ** 2))
    measures = _layer_measures(prof, report_time, float(top.mean()), total_area, box_length, s,
                               stress is not None)
    measures["area_per_length"] = total_area / box_length  # popped: for h_bulk(t), not a column
    centre = None
    if with_centre:
        centre = chunks.centre_binned_number_profile(
            y, radius, dump.column("vx")[pick], box_length, n_strips, s.rho_p
        )
    prof.insert(0, "t", report_time)
    return prof, measures, centre


def _dense_series(case_dir: Path, frame: pd.DataFrame, area_per_length: float,
                  bulk: tuple[float, float] = layer.BULK_RANGE) -> pd.DataFrame:
    """series.dat (``frame``) with h_bulk(t): from density_series.dat when the case has it,
    else (or where its fixed point is undefined) 2 com_y."""
    out = pd.DataFrame({("t" if name == "time" else name): frame[name]
                        for name in SERIES_READ})
    two_com_y = 2.0 * frame["com_y"].to_numpy()  # uniform-layer equivalent height
    try:
        dense = bulk_series.h_bulk_series(case_dir, area_per_length, two_com_y, len(frame), bulk)
        why = ""
    except bulk_series.BulkSeriesUndefined as exc:  # valid physics: a band with no disk
        dense, why = None, f" ({DENSITY_SERIES}: {exc})"
    if dense is not None:
        out["h_bulk"] = dense.h_bulk
        out["phi_bulk"] = dense.phi_bulk
        source = DENSITY_SERIES
    else:  # old case folders: no dense profile, the proxy (com/h_bulk ratio 1/2 by design)
        out["h_bulk"] = two_com_y
        source = "2*com_y" + why
    for extra in SERIES_PASSED:
        if extra in frame.columns:
            values = pd.to_numeric(frame[extra], errors="coerce")
            finite = np.isfinite(values.to_numpy(dtype=float))
            if not finite.all():
                bad = int(np.argmax(~finite))
                raise ValueError(f"{case_dir / 'series.dat'}: column {extra}: non-numeric or "
                                 f"non-finite value (data row {bad + 1})")
            out[extra] = values
    out.attrs["h_bulk_source"] = source
    return out


#: layer.csv / steady.csv columns that are empty (undefined) where ``bulk_defined = 0``
BULK_COLUMNS = ("h_bulk", "I_bulk", "mu_bulk", "P_bulk", "N1_over_P_bulk", "eta_bulk",
                "Re_hmax", "Re_hbulk")
#: steady.csv columns that are empty where ``slip_fit_ok = 0`` (fit not determined)
SLIP_COLUMNS = ("v_ss", "v_ss_err", "t_s", "t_s_err", "v_ss_t_s_corr", "slip_scatter")
_ERR_COLUMNS = tuple(f"{c}_err" for c in ("I_bulk", "mu_bulk", "N1_over_P_bulk"))
#: steady.csv: the covariance of I_bulk's mean with each fitted kind's mean (analysis.fits)
COV_COLUMNS = {c: f"{c}_I_cov" for c in ("mu_bulk", "phi_bulk", "N1_over_P_bulk")}
LAYER_BLANKS = {"bulk_defined": BULK_COLUMNS}
STEADY_BLANKS = {"bulk_defined": BULK_COLUMNS + _ERR_COLUMNS + tuple(COV_COLUMNS.values()),
                 "errors_determined": WINDOW_ERROR_COLUMNS,
                 "slip_fit_ok": SLIP_COLUMNS}


def window_independence(times: np.ndarray, correlation_time: float) -> float:
    """How many of the report windows ending at ``times`` are independent: all of them when
    neighbours lie at least one correlation time of the dense series apart, else in
    proportion (at least one)."""
    n = len(times)
    if n < 2 or correlation_time <= 0:
        return float(n)
    spacing = float(np.min(np.diff(np.sort(np.asarray(times, dtype=float)))))
    return float(max(1.0, n * min(1.0, spacing / correlation_time)))


def correlation_time(steady: series.Steady, t_end: float) -> float:
    """The longest integrated correlation time (sqrt(d/g)) of the tested dense series: the
    span the steady test tested over, per independent sample of its thinnest series."""
    if steady.n_eff <= 0:
        return 0.0
    return float((t_end - steady.t_tested) / steady.n_eff)


#: steady.csv ``slip_fit_source``: the dense base-strip series, or the report windows' strip 0
SLIP_SOURCE_DENSE = "dense"
SLIP_SOURCE_WINDOWS = "report windows"


def _slip_fit(layer_table: pd.DataFrame, dense: pd.DataFrame) -> tuple[layer.SlipFit, str]:
    """The slip fit and its source: the dense series when the case has it (series.dat
    ``v_slip``), else the report windows (older case folders)."""
    if "v_slip" in dense.columns:
        n_slip = dense["n_slip"].to_numpy() if "n_slip" in dense.columns else None
        return (layer.fit_slip_dense(dense["t"].to_numpy(), dense["v_slip"].to_numpy(),
                                     n_slip), SLIP_SOURCE_DENSE)
    return (layer.fit_slip(layer_table["t"].to_numpy(), layer_table["v_slip"].to_numpy()),
            SLIP_SOURCE_WINDOWS)


def _slip_row(layer_table: pd.DataFrame, dense: pd.DataFrame,
              say: Callable[[str], None]) -> dict:
    """steady.csv's slip columns: the fit, or empty values and why it is not determined."""
    source = SLIP_SOURCE_DENSE if "v_slip" in dense.columns else SLIP_SOURCE_WINDOWS
    try:
        slip, source = _slip_fit(layer_table, dense)
    except (ValueError, RuntimeError) as exc:
        slip = None
        reason = f"not determined: {exc}"
    else:
        reason = slip.reason
    if slip is not None and slip.determined:
        say(f"[analysis] slip fit ({source}, {slip.n_points} points): v_ss = {slip.v_ss:.4g} "
            f"+- {slip.v_ss_err:.2g}, t_s = {slip.t_s:.4g} +- {slip.t_s_err:.2g}")
        return dict(v_ss=slip.v_ss, v_ss_err=slip.v_ss_err, t_s=slip.t_s, t_s_err=slip.t_s_err,
                    v_ss_t_s_corr=slip.corr, slip_scatter=slip.scatter, slip_fit_ok=1,
                    slip_fit_reason=reason, slip_fit_source=source)
    say(f"[analysis] slip fit ({source}) {reason}")
    return {**dict.fromkeys(SLIP_COLUMNS, math.nan), "slip_fit_ok": 0,
            "slip_fit_reason": reason, "slip_fit_source": source}


def _window_tables(case_dir: Path, s: CaseSettings, windows: list[tuple[float, Path]],
                   say: Callable[[str], None]) -> tuple[list, list, list]:
    """Profile, layer measures and (with chunks.dat) the LAMMPS cross-check of every window."""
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
        bulk = (f"I_bulk={meas['I_bulk']:.3g}" if meas["bulk_defined"] else
                "bulk undefined (no disk or no defined strip in the bulk band)")
        say(f"[analysis] window {k}/{len(windows)} t={report_time:g}: {bulk} "
            f"phi_bulk={meas['phi_bulk']:.3g}")
    return profiles, measures, checks


def _spectra(window: pd.DataFrame, dt_series: float, at_rest: bool
             ) -> tuple[pd.DataFrame, dict[str, series.Peak]]:
    """Amplitude spectra and dominant peaks of com_y, h_bulk and KE over ``window``."""
    spectrum = {}
    peaks = {}
    for name in SPECTRUM_QUANTITIES:
        freq, amp = series.amplitude_spectrum(window[name].to_numpy(), dt_series)
        spectrum["f"] = freq
        spectrum[f"A_{name}"] = amp
        peak = series.dominant_peak(window[name].to_numpy(), dt_series)
        if at_rest:  # a bed at rest rings elastically; that is no flow oscillation
            peak = series.Peak(series.NO_PEAK, peak.frequency, peak.amplitude, peak.power_ratio,
                                peak.amplitude_err)
        peaks[name] = peak
    return pd.DataFrame(spectrum), peaks


def _steady_row(s: CaseSettings, steady, layer_table: pd.DataFrame, tau: float) -> dict:
    """The steady-state (or, not steady, last-window) values of steady.csv with their
    errors: means over the report windows in the steady part, windows with a near-empty bulk
    strip left out of the bulk means, errors from the windows' scatter and how many of them
    are independent (:func:`window_independence`, analysis/uncertainty.py)."""
    in_steady = layer_table[layer_table["t"] >= steady.t_start] if steady.is_steady else []
    if len(in_steady) == 0:
        in_steady = layer_table.iloc[[-1]]  # not steady: report the last window, flagged
    robust = in_steady[in_steady["bulk_sparse"] == 0]
    reason = steady.reason
    if len(robust) == 0:  # no window to keep: the paper's definition over all of them
        robust = in_steady
        reason += "; every window has a near-empty bulk strip (kept: none left otherwise)"
    defined = robust[robust["bulk_defined"] == 1]
    n_eff = window_independence(defined["t"].to_numpy(), tau)
    row: dict = {"theta_deg": s.theta_deg, "e_n": s.e_n, "is_steady": int(steady.is_steady),
                 "at_rest": int(steady.at_rest), "t_steady": steady.t_start,
                 "steady_reason": reason, "n_windows": len(in_steady),
                 "n_windows_sparse": int(len(in_steady) - len(robust)),
                 "ke_steady": steady.mean, "ke_drift": steady.drift,
                 "ke_drift_err": steady.drift_err, "trend_quantity": steady.trend_quantity,
                 "trend_z": steady.trend_z, "trend_z_critical": steady.z_critical,
                 "n_eff_series": steady.n_eff, "correlation_time": tau,
                 "n_eff_windows": n_eff, "bulk_defined": int(len(defined) > 0)}
    means = {col: uncertainty.window_mean(defined[col].to_numpy(), n_eff)
             for col in ("I_bulk", "mu_bulk", "N1_over_P_bulk")}
    means["phi_bulk"] = uncertainty.window_mean(
        robust["phi_bulk"].to_numpy(), window_independence(robust["t"].to_numpy(), tau))
    means["v_avg"] = uncertainty.window_mean(
        in_steady["v_avg"].to_numpy(), window_independence(in_steady["t"].to_numpy(), tau))
    for col in ("I_bulk", "mu_bulk", "N1_over_P_bulk", "phi_bulk"):
        row[col], row[f"{col}_err"] = means[col].value, means[col].err
    undetermined = [f"{col}: {m.reason}" for col, m in means.items() if not m.determined]
    determined = not undetermined and len(defined) > 0
    row["errors_determined"] = int(determined)
    row["errors_reason"] = (f"determined: {n_eff:.1f} independent windows (correlation time "
                            f"{tau:.3g})" if determined else
                            undetermined[0] if undetermined else "no bulk window")
    for col, cov in COV_COLUMNS.items():
        n_y = len(robust) if col == "phi_bulk" else len(defined)
        cov_value = uncertainty.window_covariance(defined["I_bulk"], defined[col], n_eff)
        row[cov] = cov_value * len(defined) / n_y if determined and n_y else math.nan
    if not determined:
        for col in (*_ERR_COLUMNS, "phi_bulk_err"):
            row[col] = math.nan
    for col in ("P_bulk", "eta_bulk", "h_bulk", "Re_hmax", "Re_hbulk"):
        row[col] = float(defined[col].mean()) if len(defined) else math.nan
    row["v_avg"], row["v_avg_err"] = means["v_avg"].value, (
        means["v_avg"].err if determined else math.nan)
    for col in ("h_max", "v_slip"):
        row[col] = float(in_steady[col].mean())
    return row


#: the dense series the steady test checks (those a case has)
STEADY_SERIES = ("ke", "vcom_x", "h_bulk", "phi_bulk")
#: the report windows' series it checks too: what the fits use and no dense series holds
WINDOW_SERIES = ("I_bulk", "mu_bulk", "N1_over_P_bulk")


def analyse_case(
    case_dir: str | Path, settings: CaseSettings, progress: Callable[[str], None] | None = None
) -> CaseTables:
    """Compute every table of one case (nothing written).

    Every input is checked before the dumps are read: the settings, run.json, the list of
    dump windows against run.json and series.dat.
    """
    case_dir = Path(case_dir)
    say = progress or (lambda msg: print(msg, file=sys.stderr, flush=True))
    s = resolve_settings(case_dir, settings)
    chute = read_chute(case_dir, missing_ok=True)
    windows = chute.windows()
    frame = series.read_series(chute.series, SERIES_READ)
    profiles, measures, checks = _window_tables(case_dir, s, windows, say)
    area_per_length = measures[0]["area_per_length"]
    for meas in measures:
        meas.pop("area_per_length")
    layer_table = pd.DataFrame(measures)
    dense = _dense_series(case_dir, frame, area_per_length, s.bulk)
    say(f"[analysis] h_bulk(t) from {dense.attrs['h_bulk_source']}")
    t = dense["t"].to_numpy()
    dt_series = float(np.median(np.diff(t)))
    tested = tuple(name for name in STEADY_SERIES if name in dense.columns)
    windows = layer_table[(layer_table["bulk_sparse"] == 0) & (layer_table["bulk_defined"] == 1)]
    window_series = {name: windows[name].to_numpy() for name in WINDOW_SERIES
                     if len(windows) >= series.MIN_TREND_WINDOWS
                     and uncertainty.varies(windows[name].to_numpy())}
    steady = series.detect_steady(t, {name: dense[name].to_numpy() for name in tested},
                                  s.steady_alpha, s.rest_ke, window_tests=len(window_series))
    steady = series.check_window_trends(steady, windows["t"].to_numpy(), window_series,
                                        s.steady_alpha)
    t_spec = steady.t_start if steady.is_steady else float(t[-1] - 0.25 * (t[-1] - t[0]))
    window = dense[dense["t"] >= t_spec]
    spectrum_table, peaks = _spectra(window, dt_series, steady.at_rest)
    tau = correlation_time(steady, float(t[-1]))
    row = _steady_row(s, steady, layer_table, tau)
    row.update(_slip_row(layer_table, dense, say))
    row["spectrum_t_start"] = t_spec
    row["h_bulk_series_source"] = dense.attrs["h_bulk_source"]
    row["delta_h_bulk"] = float(window["h_bulk"].max() - window["h_bulk"].min())
    for name, peak in peaks.items():
        row[f"{name}_verdict"] = peak.verdict
        row[f"{name}_f_peak"] = peak.frequency
        row[f"{name}_A_peak"] = peak.amplitude
        row[f"{name}_A_peak_err"] = peak.amplitude_err
        row[f"{name}_peak_power_ratio"] = peak.power_ratio
    state = (steady.reason if steady.at_rest else
             f"steady={steady.is_steady} from t={steady.t_start:g}")
    say(f"[analysis] {state}; com_y: "
        f"{peaks['com_y'].verdict} f={peaks['com_y'].frequency:.3g}")
    return CaseTables(
        profiles=pd.concat(profiles, ignore_index=True),
        layer=layer_table,
        timeseries=dense,
        spectrum=spectrum_table,
        steady=pd.DataFrame([row]),
        chunk_check=pd.concat(checks, ignore_index=True) if checks else None,
    )


def unflagged_gaps(name: str, frame: pd.DataFrame) -> list[str]:
    """Columns of case table ``name`` (as read back from its CSV) holding an empty cell or
    NaN that no flag of its row explains; [] for a table written by :func:`write_case`."""
    blanks = {"layer": LAYER_BLANKS, "steady": STEADY_BLANKS}.get(name, {})
    allowed = pd.DataFrame(False, index=frame.index, columns=frame.columns)
    for flag, columns in blanks.items():
        if flag in frame.columns:
            for column in (c for c in columns if c in frame.columns):
                allowed[column] |= frame[flag] == 0
    return [str(c) for c in frame.columns if (frame[c].isna() & ~allowed[c]).any()]


def write_case(tables: CaseTables, out_dir: str | Path) -> list[Path]:
    """Write the five CSVs (and chunk_check.csv when there is one) into out_dir, all or none.

    Every table is checked (NaN/inf refused, undefined values as empty cells next to their
    flag) before the first file is written; then all are written and renamed into place
    together. Other files in out_dir are left alone, except a chunk_check.csv of an earlier
    analysis when this case has none (it would be stale).
    """
    out_dir = Path(out_dir)
    names = list(CASE_TABLES) + (["chunk_check"] if tables.chunk_check is not None else [])
    blanks = {"layer": LAYER_BLANKS, "steady": STEADY_BLANKS}
    for name in CASE_TABLES:
        check_written_columns(name, list(getattr(tables, name).columns))
    texts = {}
    for name in names:
        path = out_dir / f"{name}.csv"
        frame = blank_undefined(getattr(tables, name), blanks.get(name, {}))
        texts[path] = csv_text(frame, path)
    stale = [] if tables.chunk_check is not None else [out_dir / "chunk_check.csv"]
    return write_files_atomic(texts, remove=stale)
