"""The comparison table (results/paper/comparison.csv) and the per-angle steady bulk table and
figure, through `python -m reproduce table|table-html|figure` on synthetic inputs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from continuum.laws import LAWS
from continuum.parameters import load_parameters
from reproduce import reported
from reproduce.against_paper_rows import COLUMNS, parameter_verdict

REPO = Path(__file__).resolve().parents[1]
PAPER = load_parameters("paper")


def steady_row(theta: float, e_n: float, inertial: float, **extra) -> dict:
    """A steady.csv row on the paper's laws at ``inertial`` (every column the table reads)."""
    row = {"theta_deg": theta, "e_n": e_n, "is_steady": 1, "at_rest": 0, "t_steady": 100.0,
           "steady_reason": "steady", "bulk_defined": 1, "I_bulk": inertial,
           "I_bulk_err": 0.01, "mu_bulk": float(LAWS["mk"].curve(
               np.array([inertial]), PAPER.law("mk", e_n))[0]), "mu_bulk_err": 0.01,
           "phi_bulk": float(LAWS["dilatancy"].curve(
               np.array([inertial]), PAPER.law("dilatancy", e_n))[0]), "phi_bulk_err": 0.002,
           "N1_over_P_bulk": 0.1, "N1_over_P_bulk_err": 0.02, "v_avg": 10.0 * inertial,
           "v_slip": 0.05 * inertial ** 2 * 10.0, "Re_hmax": 5000.0 * inertial ** 2,
           "slip_fit_ok": 1, "slip_scatter": 0.07, "delta_h_bulk": 1.5,
           "com_y_verdict": "dominant peak" if theta >= 26 else "no dominant peak",
           "com_y_f_peak": 0.09, "com_y_A_peak": 0.5, "h_bulk_verdict": "dominant peak",
           "h_bulk_A_peak": 1.0, "h_bulk_series_source": "density_series.dat"}
    row.update(extra)
    return row


def write_steady(tmp_path: Path, rows: list[dict]) -> list[str]:
    paths = []
    for r in rows:
        folder = tmp_path / f"en{r['e_n']:g}" / f"theta{r['theta_deg']:g}"
        folder.mkdir(parents=True)
        pd.DataFrame([r]).to_csv(folder / "steady.csv", index=False)
        paths.append(str(folder / "steady.csv"))
    return paths


def synthetic_fit(tmp_path: Path) -> Path:
    """MK at e_n 0.5 with known offsets from the paper: 0.5, 1.5 and 11 sigma; JFP skipped."""
    n1 = {"A": 0.2, "B": 0.43, "C": -0.1, "K": -0.06}
    fit = {"rheology": {"mk": {"0.5": {"mu_s": 0.245, "c1": 0.695, "c2": 0.33, "I0": 0.39}},
                        "normal_stress_difference": {"I_star": 0.1, "0.5": n1}},
           "uncertainty": {"mk": {"0.5": {"mu_s": 0.01, "c1": 0.01, "c2": 0.01, "I0": 0.0}},
                           "normal_stress_difference": {
                               "0.5": {"A": 0.3, "B": 0.01, "C": 0.01, "K": 0.01}}},
           "fit_info": {"e_n": 0.5, "angles_deg": [20, 24],
                        "jfp": {"skipped": "JFP fit needs more than 3 points (angles), got 2"},
                        "mk": {"n_points": 5},
                        "normal_stress_difference": {"poorly_determined": ["A"]}}}
    path = tmp_path / "fit.yaml"
    path.write_text(yaml.safe_dump(fit))
    return path


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "reproduce", *args], capture_output=True,
                          text=True, cwd=REPO)


@pytest.fixture
def table(tmp_path):
    rows = [steady_row(a, 0.5, i) for a, i in ((20, 0.1), (24, 0.19), (28, 0.33), (32, 0.57))]
    rows.append(steady_row(36, 0.5, 0.9, bulk_defined=0, I_bulk="", mu_bulk="",
                           N1_over_P_bulk="", Re_hmax=""))
    out = tmp_path / "comparison.csv"
    done = run("table", "--fit", str(synthetic_fit(tmp_path)), "--steady",
               *write_steady(tmp_path, rows), "--out", str(out), "--steady-bulk-out",
               str(tmp_path / "steady_bulk.csv"))
    assert done.returncode == 0, done.stderr
    return out


def test_verdicts_in_sigmas_and_percent():
    assert parameter_verdict(1.05, 0.1, 1.0) == (pytest.approx(0.5), "agrees within 1 sigma")
    assert parameter_verdict(1.15, 0.1, 1.0)[1] == "agrees within 2 sigma"
    assert parameter_verdict(1.5, 0.1, 1.0) == (pytest.approx(5.0), "off by +50 % (5.0 sigma)")
    assert parameter_verdict(0.5, 0.0, 1.0) == (None, "off by -50 % (no 1-sigma)")


def test_parameter_rows_from_a_fit_with_known_sigmas(table):
    frame = pd.read_csv(table, keep_default_na=False, dtype=str)
    assert list(frame.columns) == list(COLUMNS)
    frame = frame.set_index(["quantity", "e_n"])
    assert frame.loc[("mk.mu_s", "0.5"), "verdict"] == "agrees within 1 sigma"
    assert float(frame.loc[("mk.mu_s", "0.5"), "diff_sigma"]) == pytest.approx(0.5)
    assert frame.loc[("mk.c1", "0.5"), "verdict"] == "agrees within 2 sigma"
    assert frame.loc[("mk.c2", "0.5"), "verdict"] == "off by +50 % (11.0 sigma)"
    assert frame.loc[("mk.c2", "0.5"), "paper"] == "0.22"
    assert frame.loc[("mk.I0", "0.5"), "verdict"] == "agrees exactly (no 1-sigma)"
    # A = 0.2 +- 0.3 against the paper's 0.1: within 1 sigma, but any value would be
    assert frame.loc[("normal_stress_difference.A", "0.5"), "verdict"] == (
        "not determined: 1-sigma >= |value| (0.33 sigma from the paper)")
    assert frame.loc[("normal_stress_difference.B", "0.5"), "verdict"] == "agrees within 1 sigma"
    assert ("normal_stress_difference.I_star", "0.5") not in frame.index
    jfp = frame.loc[("JFP mu(I) (Table I)", "0.5"), "verdict"]
    assert jfp == "not fitted: JFP fit needs more than 3 points (angles), got 2"
    dil = frame.loc[("dilatancy phi(I) = phi_max - a I^alpha (Table III)", "0.5"), "verdict"]
    assert dil == "not fitted: the fit file has no entry for this law"
    # e_n 0.1 has paper values but no fit file: said, not left out
    assert frame.loc[("MK mu(I) (Table II)", "0.1"), "verdict"].startswith("not measured")


def test_no_nan_and_a_verdict_in_every_row(table):
    def no_nan(frame):
        return not frame.apply(lambda c: c.str.lower().isin(["nan", "inf", "-inf"])).any().any()

    frame = pd.read_csv(table, keep_default_na=False, dtype=str)
    assert no_nan(frame) and (frame["verdict"] != "").all()
    bulk = pd.read_csv(table.with_name("steady_bulk.csv"), keep_default_na=False, dtype=str)
    assert no_nan(bulk)
    undefined = bulk[bulk["theta_deg"] == "36.0"].iloc[0]
    assert undefined["defined"] == "0" and undefined["I_bulk"] == ""
    assert "no bulk rheology" in undefined["note"]


def test_reported_rows_measure_or_say_why_not(table):
    frame = pd.read_csv(table, keep_default_na=False, dtype=str).set_index("quantity")
    # no e_n 0.1 case: not measured, with the reason
    assert frame.loc["e01_vavg_steady.theta42", "verdict"] == (
        "not measured: no case at 42 deg, e_n 0.1 in the config")
    # the synthetic cases lie on the paper's MK law: valid at every angle (a lower bound)
    mk = frame.loc["mk_valid_up_to_theta"]
    assert mk["ours"] == "32" and "lower bound" in mk["verdict"]
    # slip / v_avg = 0.05 I crosses 10 % at I = 2: beyond the cases, not measured
    assert frame.loc["slip_significant_above_I", "verdict"].startswith("not measured")
    # Re = 5000 I^2: 1500 between the cases at I 0.33 and 0.57 (log Re linear in I there:
    # 0.33 + 0.24 ln(1500 / 544.5) / ln(1624.5 / 544.5)); 20 below the lowest case
    re_row = frame.loc["reynolds.I_at_Re1500"]
    expected = 0.33 + 0.24 * np.log(1500 / 544.5) / np.log(1624.5 / 544.5)
    assert float(re_row["ours"]) == pytest.approx(expected, rel=1e-3)
    assert re_row["tolerance"] == "20%"
    assert re_row["verdict"] == "agrees within 20% (the paper's ~)"  # +10.5 %
    assert frame.loc["dominant_frequency_e05.theta36", "verdict"] == "off by +125 %"  # 0.09
    assert frame.loc["reynolds.I_at_Re20", "verdict"].startswith("not measured: Re_hmax")
    assert frame.loc["no_dominant_frequency_below_theta", "ours"] == "28"


def test_a_reported_key_without_measurement_is_a_not_measured_row(monkeypatch):
    values = {"reported": {"new_statement_theta": 12}, "rheology": {}}
    monkeypatch.setattr(reported, "paper_values", lambda: values)
    rows = reported.reported_rows(pd.DataFrame([steady_row(20, 0.5, 0.1)]), [])
    assert len(rows) == 1 and rows[0]["verdict"].startswith("not measured: no measurement")
    assert rows[0]["paper"] == "12"


def test_html_page_and_figure_from_the_tables(table, tmp_path):
    page = tmp_path / "comparison.html"
    done = run("table-html", str(table), "--out", str(page))
    assert done.returncode == 0, done.stderr
    assert "agrees within 1 sigma" in page.read_text() and "<table>" in page.read_text()
    # a number or a one-word cell is never broken across lines ("0.\n1", "param\neter")
    assert "td.e_n,td.ours,td.ours_sigma" in page.read_text()
    assert '<td class="kind">parameter</td>' in page.read_text()
    png = tmp_path / "steady_bulk_vs_laws.png"
    done = run("figure", "steady_bulk_vs_laws", str(table.with_name("steady_bulk.csv")),
               "--out", str(png))
    assert done.returncode == 0, done.stderr
    from matplotlib.image import imread

    assert imread(png).shape[0] > 100
    from reproduce.steady_bulk import draw_steady_bulk, read_steady_bulk

    fig = draw_steady_bulk(read_steady_bulk(table.with_name("steady_bulk.csv")))
    assert [ax.get_xlabel() for ax in fig.axes] == ["I", "I", "theta (deg)", "theta (deg)"]


def test_bad_input_exits_2_naming_the_file(tmp_path):
    missing = tmp_path / "nope" / "steady.csv"
    done = run("table", "--steady", str(missing), "--out", str(tmp_path / "c.csv"))
    assert done.returncode == 2 and str(missing) in done.stderr
    bad_fit = tmp_path / "fit.yaml"
    bad_fit.write_text("rheology: {}\n")
    rows = write_steady(tmp_path, [steady_row(20, 0.5, 0.1)])
    done = run("table", "--fit", str(bad_fit), "--steady", *rows, "--out",
               str(tmp_path / "c.csv"))
    assert done.returncode == 2 and "fit_info.e_n" in done.stderr
    assert not (tmp_path / "c.csv").exists()


@pytest.mark.parametrize("theta", [24.0, 30.0, 36.0])
def test_momentum_balance_holds_on_the_paper_models_exact_steady_state(theta):
    """The exact steady state of MK + N1 (an independent path: continuum.references) has the
    friction the momentum balance demands at its own N1/P."""
    from reproduce.steady_bulk import momentum_balance_friction, paper_steady

    state, why = paper_steady(REPO / "config" / "scenes" / "mk_n1.yaml", theta, 0.5)
    assert state is not None, why
    f = float(LAWS["normal_stress_difference"].curve(
        np.array([state["I"]]), PAPER.law("normal_stress_difference", 0.5))[0])
    assert momentum_balance_friction(theta, f) == pytest.approx(state["mu"], rel=1e-6)
    # N1 matters at every one of these angles: tan(theta) alone is off by 0.7-14 %
    assert abs(np.tan(np.radians(theta)) / state["mu"] - 1.0) > 5e-3


def test_steady_bulk_checks_mu_against_the_momentum_balance(table):
    bulk = pd.read_csv(table.with_name("steady_bulk.csv"))
    row = bulk[bulk["theta_deg"] == 24.0].iloc[0]
    tan = np.tan(np.radians(24.0))
    expected = tan * (1.0 - 0.5 * 0.1)  # the synthetic rows' N1/P = 0.1 +- 0.02
    mu = float(LAWS["mk"].curve(np.array([0.19]), PAPER.law("mk", 0.5))[0])
    assert row["mu_momentum_balance"] == pytest.approx(expected, rel=1e-12)
    assert row["mu_balance_dev"] == pytest.approx(mu / expected - 1.0, rel=1e-9)
    sigma = np.hypot(0.01, 0.5 * tan * 0.02) / expected
    assert row["mu_balance_dev_sigma"] == pytest.approx((mu / expected - 1.0) / sigma, rel=1e-9)
    undefined = bulk[bulk["theta_deg"] == 36.0].iloc[0]
    assert np.isnan(undefined["mu_momentum_balance"]) and np.isnan(undefined["N1_over_P_bulk"])


def test_the_report_page_gives_numbers_to_four_digits_and_huge_ones_in_scientific_notation():
    from reproduce.against_paper import cell_text
    assert cell_text(67880.0) == "6.788e+04" and cell_text(51420000000.0) == "5.142e+10"
    assert cell_text(0.2449871) == "0.245" and cell_text(np.float64(1.5e-5)) == "1.5e-05"
    assert cell_text(3) == "3" and cell_text("agrees within 1 sigma") == "agrees within 1 sigma"
    assert cell_text("") == ""
