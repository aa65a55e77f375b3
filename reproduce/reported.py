"""The numbers the paper states in its text (``reported:`` in chuteflow/data/paper_values.yaml)
measured on our cases: one or more rows of the comparison table per key.

Each measurement says in its row which file, column and cases it used. Approximate ("~")
numbers of the paper are compared with the stated tolerance :data:`APPROX` (20 %); angle
thresholds with the paper's angle spacing :data:`ANGLE_STEP` (2 deg). A key without cases to
measure it on gives a ``not measured: <why>`` row; a key with no measurement defined here,
too (never a gap, never a crash).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np
import pandas as pd

from analysis.fit_files import FitFile
from chuteflow.paper import paper_values
from continuum.laws import LAWS

from .against_paper_rows import row

#: relative tolerance for the paper's approximate ("~") numbers
APPROX = 0.20
#: the paper's angle spacing (deg): the resolution of its angle thresholds
ANGLE_STEP = 2.0
#: a law "describes" a case when the DEM bulk mu is within this of the law at the DEM's I
LAW_VALID = 0.05
#: slip is "significant" when v_slip exceeds this fraction of v_avg
SLIP_SIGNIFICANT = 0.10
STEADY = "steady.csv"


def _approx_verdict(ours: float, paper: float, tol: float = APPROX) -> str:
    off = ours / paper - 1.0
    if abs(off) <= tol:
        return f"agrees within {tol:.0%} (the paper's ~)"
    return f"off by {100 * off:+.0f} %"


def _angle_verdict(ours: float, paper: float) -> str:
    if abs(ours - paper) <= ANGLE_STEP + 1e-9:
        return f"agrees within {ANGLE_STEP:g} deg (the paper's angle spacing)"
    return f"off by {ours - paper:+.3g} deg"


def flowing(steady: pd.DataFrame, e_n: float) -> pd.DataFrame:
    """The rows of one e_n with bulk rheology (bulk defined, not at rest), by angle."""
    rows = steady[np.isclose(steady["e_n"], e_n)]
    keep = np.ones(len(rows), bool)
    for flag, good in (("bulk_defined", 1), ("at_rest", 0)):
        if flag in rows.columns:
            keep &= (rows[flag] == good).to_numpy()
    return rows[keep].sort_values("theta_deg")


def _case(steady: pd.DataFrame, e_n: float, theta: float) -> pd.Series | None:
    rows = steady[np.isclose(steady["e_n"], e_n) & np.isclose(steady["theta_deg"], theta)]
    return None if rows.empty else rows.iloc[0]


def _steady_note(case: pd.Series) -> str:
    if case.get("is_steady", 1) == 1:
        return ""
    return f"not steady ({case.get('steady_reason', 'is_steady = 0')}); "


def unsteady_note(rows: pd.DataFrame) -> str:
    """``"k of n cases not steady; "`` (or "") for a verdict over several cases."""
    if "is_steady" not in rows.columns or (rows["is_steady"] == 1).all():
        return ""
    return f"{int((rows['is_steady'] != 1).sum())} of {len(rows)} cases not steady; "


def _angles(rows: pd.DataFrame) -> str:
    return ", ".join(f"{a:g}" for a in rows["theta_deg"])


def _missing(key: str, e_n: str, paper, why: str) -> dict[str, str]:
    return row("reported", key, e_n, f"not measured: {why}", "", paper=_paper_text(paper))


def _paper_text(paper) -> float | str:
    if isinstance(paper, int | float):
        return float(paper)
    return str(paper)


def case_value(key: str, paper: Mapping, e_n: float, column: str, what: str,
               steady: pd.DataFrame) -> list[dict[str, str]]:
    """``{theta<A>: value}`` against ``column`` of the case at angle A (one row per angle)."""
    rows = []
    for name, value in paper.items():
        theta = float(str(name).removeprefix("theta"))
        quantity = f"{key}.{name}"
        case = _case(steady, e_n, theta)
        if case is None:
            rows.append(_missing(quantity, f"{e_n:g}", value,
                                 f"no case at {theta:g} deg, e_n {e_n:g} in the config"))
            continue
        if pd.isna(case.get(column)):
            rows.append(_missing(quantity, f"{e_n:g}", value, f"{column} empty in {STEADY} "
                                 f"({case.get('steady_reason', '')})"))
            continue
        ours = float(case[column])
        rows.append(row("reported", quantity, f"{e_n:g}", _steady_note(case)
                        + _approx_verdict(ours, float(value)),
                        f"{STEADY} {column} ({what}), {theta:g} deg", ours, paper=float(value),
                        tolerance=f"{APPROX:.0%}"))
    return rows


def inertial_range(key, paper, steady, fits) -> list[dict[str, str]]:
    rows = flowing(steady, 0.1)
    if rows.empty:
        return [_missing(key, "0.1", paper, "no flowing case at e_n 0.1 in the config")]
    how = f"{STEADY} I_bulk, min / max over e_n 0.1 angles {_angles(rows)}"
    return [row("reported", f"{key}.{end}", "0.1",
                unsteady_note(rows) + _approx_verdict(ours, float(p)), how, ours,
                paper=float(p), tolerance=f"{APPROX:.0%}")
            for end, ours, p in (("min", float(rows["I_bulk"].min()), paper[0]),
                                 ("max", float(rows["I_bulk"].max()), paper[1]))]


def law_valid_up_to(law: str, e_n: float) -> Callable:
    """Largest angle up to which the cases' bulk mu stays within LAW_VALID of the paper's law
    at the case's I_bulk, counted from the first angle where it holds (a gentler case off
    the law, e.g. a noisy creeping one, is named in the row, not taken as the limit)."""
    def measure(key, paper, steady, fits):
        params = paper_law(law, e_n)
        rows = flowing(steady, e_n)
        if rows.empty:
            return [_missing(key, f"{e_n:g}", paper, f"no flowing case at e_n {e_n:g}")]
        mu = LAWS[law].curve(rows["I_bulk"].to_numpy(float), params)
        dev = np.abs(rows["mu_bulk"].to_numpy(float) / mu - 1.0)
        good = dev <= LAW_VALID
        theta = rows["theta_deg"].to_numpy(float)
        how = (f"{STEADY} mu_bulk vs the paper's {LAWS[law].short} mu(I_bulk), e_n {e_n:g} "
               f"angles {_angles(rows)}: |dev| = "
               + ", ".join(f"{100 * d:.0f} %" for d in dev)
               + f"; valid: within {LAW_VALID:.0%}, from the first angle where it holds")
        if not good.any():
            return [row("reported", key, f"{e_n:g}", unsteady_note(rows)
                        + "off: not valid at any angle of the config", how, "none",
                        paper=float(paper), tolerance=f"{ANGLE_STEP:g} deg")]
        first = int(np.argmax(good))
        bad_after = np.flatnonzero(~good[first:])
        last = theta[-1] if bad_after.size == 0 else theta[first + int(bad_after[0]) - 1]
        notes = ("" if bad_after.size else " (valid up to the steepest angle of the config: "
                 "a lower bound)")
        if first > 0:
            notes += f" (off at the gentler {_angles(rows.iloc[:first])} deg)"
        return [row("reported", key, f"{e_n:g}",
                    unsteady_note(rows) + _angle_verdict(last, float(paper)) + notes,
                    how, last, paper=float(paper), tolerance=f"{ANGLE_STEP:g} deg")]
    return measure


def jfp_no_steady(key, paper, steady, fits) -> list[dict[str, str]]:
    """atan(mu_m) of our JFP fit (tan theta > mu_m: no steady state) against the paper's
    first angle without one."""
    fit = _fit(fits, 0.5)
    law = None if fit is None else _fit_law(fit, "jfp")
    if law is None:
        why = ("no fit at e_n 0.5" if fit is None else "JFP not fitted: "
               + str(((fit.data.get("fit_info") or {}).get("jfp") or {}).get("skipped", "")))
        return [_missing(key, "0.5", paper, why)]
    value, sigma = law
    mu_m, s = value["mu_m"], sigma.get("mu_m", 0.0)
    theta = math.degrees(math.atan(mu_m))
    s_theta = math.degrees(s / (1.0 + mu_m**2))
    first = ANGLE_STEP * math.floor(theta / ANGLE_STEP + 1.0)  # next angle of the 2-deg grid
    verdict = (f"agrees: the paper's grid angle above {theta:.3g} deg is {first:g}"
               if first == float(paper) else f"off: the grid angle above {theta:.3g} deg "
               f"is {first:g}")
    return [row("reported", key, "0.5", verdict, f"atan(mu_m) of our JFP fit ({fit.path})",
                theta, s_theta, float(paper), f"{ANGLE_STEP:g} deg grid")]


def slip_onset(key, paper, steady, fits) -> list[dict[str, str]]:
    rows = flowing(steady, 0.5)
    if rows.empty:
        return [_missing(key, "0.5", paper, "no flowing case at e_n 0.5")]
    rows = rows.sort_values("I_bulk")
    ratio = (rows["v_slip"] / rows["v_avg"]).to_numpy(float)
    inertial = rows["I_bulk"].to_numpy(float)
    how = (f"{STEADY} v_slip / v_avg against I_bulk, e_n 0.5: "
           + ", ".join(f"{r:.2f} at I {i:.2f}" for r, i in zip(ratio, inertial, strict=True))
           + f"; significant: > {SLIP_SIGNIFICANT:.0%}, I at the first crossing (linear)")
    above = np.flatnonzero(ratio > SLIP_SIGNIFICANT)
    if above.size == 0:
        return [_missing(key, "0.5", paper, f"v_slip / v_avg stays below {SLIP_SIGNIFICANT:.0%}"
                         f" up to I = {inertial[-1]:.3g} ({how})")]
    j = int(above[0])
    if j == 0:
        return [row("reported", key, "0.5", unsteady_note(rows)
                    + "off: significant already at the lowest I "
                    f"{inertial[0]:.3g} (an upper bound)", how, inertial[0], paper=float(paper),
                    tolerance=f"{APPROX:.0%}")]
    r0, r1, i0, i1 = ratio[j - 1], ratio[j], inertial[j - 1], inertial[j]
    onset = i0 + (i1 - i0) * (SLIP_SIGNIFICANT - r0) / (r1 - r0)
    return [row("reported", key, "0.5", unsteady_note(rows)
                + _approx_verdict(onset, float(paper)), how, onset,
                paper=float(paper), tolerance=f"{APPROX:.0%}")]


def slip_scatter(key, paper, steady, fits) -> list[dict[str, str]]:
    out = []
    for name, value in paper.items():
        e_n = 0.5 if name == "e05" else 0.1
        rows = steady[np.isclose(steady["e_n"], e_n)]
        if "slip_fit_ok" in rows.columns:
            rows = rows[rows["slip_fit_ok"] == 1]
        quantity = f"{key}.{name}"
        if rows.empty:
            out.append(_missing(quantity, f"{e_n:g}", value, f"no case at e_n {e_n:g} whose "
                                "slip fit is determined (slip_fit_ok = 1)"))
            continue
        scatter = rows["slip_scatter"].to_numpy(float)
        lo, hi = (value, value) if isinstance(value, int | float) else value
        how = (f"{STEADY} slip_scatter (95th percentile of |v_slip - fit| / v_ss), e_n {e_n:g},"
               f" angles {_angles(rows)}: " + ", ".join(f"{s:.3f}" for s in scatter))
        inside = (scatter >= lo * (1 - APPROX)) & (scatter <= hi * (1 + APPROX))
        band = f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"
        verdict = (f"agrees: every case within {band} (+-{APPROX:.0%})" if inside.all()
                   else f"off: {int((~inside).sum())} of {len(scatter)} cases outside "
                   f"{band} (+-{APPROX:.0%})")
        span = (f"{scatter.min():.3g}" if scatter.min() == scatter.max()
                else f"{scatter.min():.3g}-{scatter.max():.3g}")
        out.append(row("reported", quantity, f"{e_n:g}", unsteady_note(rows) + verdict, how,
                       span, paper=_paper_text(value),
                       tolerance=f"{APPROX:.0%}"))
    return out


def height_range_up_to(theta_max: float) -> Callable:
    def measure(key, paper, steady, fits):
        rows = flowing(steady, 0.5)
        rows = rows[rows["theta_deg"] <= theta_max]
        if rows.empty:
            return [_missing(key, "0.5", paper, f"no flowing e_n 0.5 case at <= {theta_max:g}"
                             " deg")]
        ours = float(rows["delta_h_bulk"].max())
        how = (f"{STEADY} delta_h_bulk (max - min of h_bulk(t) over the steady window), max "
               f"over e_n 0.5 angles {_angles(rows)}")
        verdict = ("agrees: at most a couple (<= 3) of diameters" if ours <= 3.0
                   else f"off: {ours:.3g} d, more than a couple (3) of diameters")
        return [row("reported", key, "0.5", unsteady_note(rows) + verdict, how, ours,
                    paper=float(paper), tolerance="a couple: <= 3 d")]
    return measure


def com_ratio(key, paper, steady, fits) -> list[dict[str, str]]:
    rows = flowing(steady, 0.5)
    rows = rows[(rows["h_bulk_verdict"] == "dominant peak")
                & (rows["h_bulk_series_source"] == "density_series.dat")]
    if rows.empty:
        return [_missing(key, "0.5", paper, "no e_n 0.5 case with a dominant h_bulk peak and "
                         "a measured h_bulk(t) (density_series.dat)")]
    ratio = (rows["com_y_A_peak"] / rows["h_bulk_A_peak"]).to_numpy(float)
    ours = float(ratio.mean())
    sigma = float(ratio.std(ddof=1) / math.sqrt(ratio.size)) if ratio.size > 1 else None
    how = (f"{STEADY} com_y_A_peak / h_bulk_A_peak, mean over e_n 0.5 angles {_angles(rows)}"
           " (dominant h_bulk peak)")
    return [row("reported", key, "0.5", unsteady_note(rows) + _approx_verdict(ours, float(paper)),
                how, ours, sigma, float(paper), f"{APPROX:.0%}")]


def dominant_frequencies(key, paper, steady, fits) -> list[dict[str, str]]:
    rows = []
    for name, value in paper.items():
        theta = float(str(name).removeprefix("theta"))
        quantity = f"{key}.{name}"
        case = _case(steady, 0.5, theta)
        if case is None:
            rows.append(_missing(quantity, "0.5", value, f"no case at {theta:g} deg, e_n 0.5"))
            continue
        ours = float(case["com_y_f_peak"])
        note = ("" if case["com_y_verdict"] == "dominant peak"
                else "no dominant peak in our spectrum (largest peak shown); ")
        rows.append(row("reported", quantity, "0.5", _steady_note(case) + note
                        + _approx_verdict(ours, float(value)),
                        f"{STEADY} com_y_f_peak (centre-of-mass spectrum, Fig. 19), {theta:g} "
                        "deg", ours, paper=float(value), tolerance=f"{APPROX:.0%}"))
    return rows


def first_dominant(key, paper, steady, fits) -> list[dict[str, str]]:
    rows = flowing(steady, 0.5)
    if rows.empty:
        return [_missing(key, "0.5", paper, "no flowing case at e_n 0.5")]
    dominant = rows[rows["com_y_verdict"] == "dominant peak"]
    how = (f"{STEADY} com_y_verdict over e_n 0.5 angles {_angles(rows)}: dominant at "
           f"{_angles(dominant) or 'none'}")
    if dominant.empty:
        return [row("reported", key, "0.5", "no dominant peak at any angle of the config", how,
                    "none", paper=float(paper), tolerance=f"{ANGLE_STEP:g} deg")]
    ours = float(dominant["theta_deg"].min())
    return [row("reported", key, "0.5", unsteady_note(rows) + _angle_verdict(ours, float(paper)),
                how, ours, paper=float(paper), tolerance=f"{ANGLE_STEP:g} deg")]


def reynolds(key, paper, steady, fits) -> list[dict[str, str]]:
    rows = flowing(steady, 0.5).sort_values("I_bulk")
    rows = rows[rows["Re_hmax"] > 0]
    out = []
    for name, value in paper.items():
        target = float(name.removeprefix("I_at_Re"))
        quantity = f"{key}.{name}"
        if len(rows) < 2:
            out.append(_missing(quantity, "0.5", value, "fewer than two flowing e_n 0.5 cases"))
            continue
        log_re, inertial = np.log(rows["Re_hmax"].to_numpy(float)), rows["I_bulk"].to_numpy(float)
        how = (f"{STEADY} Re_hmax against I_bulk, e_n 0.5 angles {_angles(rows)}: I where Re ="
               f" {target:g} (log Re linear in I between neighbouring cases)")
        if not log_re.min() <= math.log(target) <= log_re.max():
            out.append(_missing(quantity, "0.5", value, f"Re_hmax of the cases spans "
                                f"{math.exp(log_re.min()):.3g}-{math.exp(log_re.max()):.3g}"))
            continue
        order = np.argsort(log_re)
        ours = float(np.interp(math.log(target), log_re[order], inertial[order]))
        out.append(row("reported", quantity, "0.5",
                       unsteady_note(rows) + _approx_verdict(ours, float(value)), how,
                       ours, paper=float(value), tolerance=f"{APPROX:.0%}"))
    return out


def not_a_dem_number(why: str) -> Callable:
    def measure(key, paper, steady, fits):
        return [_missing(key, "", paper, why)]
    return measure


def paper_law(law: str, e_n: float) -> dict[str, float]:
    table = paper_values()["rheology"][law]
    return {k: float(v) for k, v in next(v for k, v in table.items()
                                         if k != "I_star" and float(k) == e_n).items()}


def _fit(fits: list[FitFile], e_n: float) -> FitFile | None:
    return next((f for f in fits if float(f.e_n) == e_n), None)


def _fit_law(fit: FitFile, law: str) -> tuple[dict, dict] | None:
    def pick(section):
        table = (fit.data.get(section) or {}).get(law) or {}
        return next((v for k, v in table.items() if k != "I_star"
                     and float(k) == float(fit.e_n)), None)

    value = pick("rheology")
    return None if value is None else (value, pick("uncertainty") or {})


#: reported key -> its measurement: (key, paper value, steady rows, fits) -> rows
MEASUREMENTS: dict[str, Callable] = {
    "e01_vavg_steady": lambda k, p, s, f: case_value(
        k, p, 0.1, "v_avg", "layer mean incl. slip, mean over the steady windows", s),
    "e01_inertial_number_range": inertial_range,
    "jfp_valid_up_to_theta": law_valid_up_to("jfp", 0.5),
    "jfp_no_steady_from_theta": jfp_no_steady,
    "mk_valid_up_to_theta": law_valid_up_to("mk", 0.5),
    "slip_significant_above_I": slip_onset,
    "slip_scatter_fraction": slip_scatter,
    "height_oscillation_range_theta42": lambda k, p, s, f: case_value(
        k, {"theta42": p}, 0.5, "delta_h_bulk", "max - min of h_bulk(t), steady window", s),
    "height_oscillation_range_theta_le30": height_range_up_to(30.0),
    "com_amplitude_vs_hbulk": com_ratio,
    "dominant_frequency_e05": dominant_frequencies,
    "no_dominant_frequency_below_theta": first_dominant,
    "reynolds": reynolds,
    "grid_independence": not_a_dem_number(
        "a statement on the continuum's grid study (config/accuracy.yaml, results/accuracy),"
        " not a DEM number"),
    "profile_times": not_a_dem_number(
        "the times of the paper's profile figures, a choice, not a result"),
}


def reported_rows(steady: pd.DataFrame, fits: list[FitFile]) -> list[dict[str, str]]:
    """One or more rows per ``reported:`` key, in the file's order."""
    rows = []
    for key, paper in paper_values()["reported"].items():
        measure = MEASUREMENTS.get(key)
        if measure is None:
            rows.append(_missing(key, "", paper, "no measurement of this statement is "
                                 "defined (reproduce/reported.py)"))
            continue
        try:
            rows.extend(measure(key, paper, steady, fits))
        except KeyError as err:
            rows.append(_missing(key, "", paper, f"column {err} not in {STEADY}"))
    return rows
