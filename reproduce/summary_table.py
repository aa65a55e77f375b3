"""<results>/summary.csv: one row per DEM case with the study's headline numbers and their
verdicts side by side, taken from the case's steady.csv (analysis/OUTPUTS.md defines each
value and its error).

Undefined values are empty cells with their 0/1 flag in the same row (``bulk_defined``,
``errors_determined``, ``slip_fit_ok``), never NaN; ``flow`` and the ``*_verdict`` columns are
words a reader can filter on.
"""

from __future__ import annotations

import pandas as pd

from chuteflow.atomic_io import blank_undefined

#: the columns, in order: case, flow state, layer, slip, bulk rheology, oscillations
COLUMNS = (
    "e_n", "theta_deg", "flow", "t_steady",
    "v_avg", "v_avg_err", "h_max", "h_bulk", "Re_hmax",
    "v_slip", "slip_fit", "v_ss", "v_ss_err", "t_s", "t_s_err",
    "I_bulk", "I_bulk_err", "mu_bulk", "mu_bulk_err", "phi_bulk", "phi_bulk_err",
    "N1_over_P_bulk", "N1_over_P_bulk_err",
    "com_y_f_peak", "com_y_verdict", "h_bulk_f_peak", "h_bulk_verdict",
    "ke_f_peak", "ke_verdict",
    "bulk_defined", "errors_determined", "slip_fit_ok", "note",
)
#: flag -> the columns it leaves empty when 0
BLANKS = {
    "bulk_defined": ("I_bulk", "I_bulk_err", "mu_bulk", "mu_bulk_err", "N1_over_P_bulk",
                     "N1_over_P_bulk_err", "h_bulk", "Re_hmax"),
    "errors_determined": ("v_avg_err", "I_bulk_err", "mu_bulk_err", "phi_bulk_err",
                          "N1_over_P_bulk_err"),
    "slip_fit_ok": ("v_ss", "v_ss_err", "t_s", "t_s_err"),
}
#: steady.csv columns the table needs
NEEDED = ("theta_deg", "e_n", "is_steady", "at_rest", "t_steady", "steady_reason", "v_avg",
          "h_max", "v_slip", "phi_bulk", "bulk_defined", "errors_determined", "slip_fit_ok",
          "com_y_verdict", "h_bulk_verdict", "ke_verdict")


def flow_verdict(case: pd.Series) -> str:
    """``at rest``, ``steady`` or ``not steady`` (steady.csv's at_rest and is_steady)."""
    if int(case["at_rest"]) == 1:
        return "at rest"
    return "steady" if int(case["is_steady"]) == 1 else "not steady"


def case_note(case: pd.Series) -> str:
    """Why the flow got its verdict, and why errors are missing when they are."""
    notes = [str(case["steady_reason"])]
    if int(case["errors_determined"]) == 0 and isinstance(case.get("errors_reason"), str):
        notes.append(case["errors_reason"])
    if int(case["slip_fit_ok"]) == 0 and isinstance(case.get("slip_fit_reason"), str):
        notes.append(f"slip fit {case['slip_fit_reason']}")
    return "; ".join(n for n in notes if n and n != "nan")


def summary_table(steady: pd.DataFrame) -> pd.DataFrame:
    """One row per case (by e_n, angle) of the steady.csv rows in ``steady``."""
    missing = [c for c in NEEDED if c not in steady.columns]
    if missing:
        raise ValueError(f"steady table lacks columns {missing}")
    rows = []
    for _, case in steady.iterrows():
        row = {c: case[c] for c in COLUMNS if c in steady.columns}
        row.update(flow=flow_verdict(case), note=case_note(case),
                   slip_fit="determined" if int(case["slip_fit_ok"]) == 1 else "not determined")
        rows.append(row)
    table = pd.DataFrame(rows, columns=list(COLUMNS)).sort_values(["e_n", "theta_deg"])
    return blank_undefined(table.reset_index(drop=True), BLANKS)
