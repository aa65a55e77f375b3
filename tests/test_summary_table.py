"""summary.csv (reproduce/summary_table.py): one row per case with its headline numbers and
verdicts, empty cells only beside their flag, and made by the workflow with the comparison."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from reproduce.summary_table import COLUMNS, summary_table

REPO = Path(__file__).resolve().parents[1]


def case(theta, **extra):
    row = {"theta_deg": theta, "e_n": 0.5, "is_steady": 1, "at_rest": 0, "t_steady": 120.0,
           "steady_reason": "no trend beyond its error from t = 120", "v_avg": 0.4 * theta,
           "v_avg_err": 0.2, "h_max": 26.0, "h_bulk": 22.0, "Re_hmax": 900.0, "v_slip": 1.5,
           "v_ss": 2.0, "v_ss_err": 0.1, "t_s": 40.0, "t_s_err": 4.0, "slip_fit_ok": 1,
           "slip_fit_reason": "determined", "I_bulk": 0.3, "I_bulk_err": 0.01, "mu_bulk": 0.4,
           "mu_bulk_err": 0.01, "phi_bulk": 0.78, "phi_bulk_err": 0.003,
           "N1_over_P_bulk": 0.1, "N1_over_P_bulk_err": 0.02, "bulk_defined": 1,
           "errors_determined": 1, "errors_reason": "", "com_y_f_peak": 0.05,
           "com_y_verdict": "dominant peak", "h_bulk_f_peak": 0.05,
           "h_bulk_verdict": "dominant peak", "ke_f_peak": 0.1, "ke_verdict": "no dominant peak"}
    row.update(extra)
    return row


def test_one_row_per_case_by_angle_with_the_flow_verdict_in_words():
    steady = pd.DataFrame([
        case(28),
        case(20, is_steady=0, at_rest=1, steady_reason="at rest from t = 40", bulk_defined=0,
             I_bulk=float("nan"), mu_bulk=float("nan"), N1_over_P_bulk=float("nan"),
             h_bulk=float("nan"), Re_hmax=float("nan"), I_bulk_err=float("nan"),
             mu_bulk_err=float("nan"), N1_over_P_bulk_err=float("nan")),
        case(36, is_steady=0, steady_reason="ke trends by 4.1 sigma", errors_determined=0,
             errors_reason="1 window", v_avg_err=float("nan"), I_bulk_err=float("nan"),
             mu_bulk_err=float("nan"), phi_bulk_err=float("nan"),
             N1_over_P_bulk_err=float("nan"), slip_fit_ok=0, v_ss=float("nan"),
             v_ss_err=float("nan"), t_s=float("nan"), t_s_err=float("nan"),
             slip_fit_reason="not determined: t_s beyond the run"),
    ])
    table = summary_table(steady)
    assert list(table.columns) == list(COLUMNS)
    assert list(table["theta_deg"]) == [20, 28, 36]
    assert list(table["flow"]) == ["at rest", "steady", "not steady"]
    assert list(table["slip_fit"]) == ["determined", "determined", "not determined"]
    assert table.loc[0, "I_bulk"] == "" and table.loc[0, "phi_bulk"] == 0.78
    assert table.loc[2, "v_ss"] == "" and table.loc[2, "v_avg_err"] == ""
    assert table.loc[2, "note"] == ("ke trends by 4.1 sigma; 1 window; "
                                    "slip fit not determined: t_s beyond the run")
    assert table.loc[1, "v_avg"] == pytest.approx(11.2)


def test_a_nan_without_its_flag_is_not_hidden_as_an_empty_cell(tmp_path):
    from chuteflow.atomic_io import write_csv_atomic
    table = summary_table(pd.DataFrame([case(28, v_avg=float("nan"))]))
    with pytest.raises(ValueError, match="v_avg"):
        write_csv_atomic(table, tmp_path / "summary.csv", index=False)


def test_a_steady_table_without_the_verdicts_is_refused_by_name():
    with pytest.raises(ValueError, match="ke_verdict"):
        summary_table(pd.DataFrame([case(28)]).drop(columns="ke_verdict"))


def test_the_workflow_writes_it_beside_the_comparison(tiny_workflow):
    summary = pd.read_csv(tiny_workflow.work / "results" / "summary.csv", keep_default_na=False)
    steady = sorted((tiny_workflow.work / "results/analysis/en0.5/tiny").glob(
        "theta*/steady.csv"))
    assert len(summary) == len(steady) == 5
    assert list(summary["theta_deg"]) == [20, 23, 26, 29, 32]
    assert set(summary["flow"]) <= {"steady", "not steady", "at rest"}
    cells = {str(v).lower() for v in summary.to_numpy().ravel()}
    assert not cells & {"nan", "inf", "-inf"}


def test_the_command_names_a_missing_file():
    done = subprocess.run([sys.executable, "-m", "reproduce", "table", "--steady", "none.csv",
                           "--out", "c.csv", "--summary-out", "s.csv"], cwd=REPO,
                          capture_output=True, text=True)
    assert done.returncode == 2 and "none.csv" in done.stderr
