"""Figures of the analysis: each plots exactly its input (artist data against the frames),
the laws are the continuum's own functions with the fit's or the paper's parameters, the CLI
writes real PNGs atomically, and bad input (missing file or column, e_n mismatch, a DEM case
without a continuum partner) is a clear error before anything is written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from figure_helpers import is_png, one, xy

from analysis import laws, synthetic
from analysis.__main__ import main
from analysis.case import CaseSettings, analyse_case, write_case
from analysis.fit_files import read_paper
from analysis.fits import fit_rheology
from analysis.plots import artists_by_gid, plt
from analysis.plots_case import plot_case, profile_rows
from analysis.plots_rheology import plot_rheology

PAPER_MK_05 = (0.24, 0.68, 0.22, 0.39)


def steady_frame(e_n: float = 0.5, n_angles: int = 7, seed: int = 2) -> pd.DataFrame:
    """steady.csv rows of several angles made with the paper's e_n = 0.5 laws plus noise."""
    rng = np.random.default_rng(seed)
    theta = np.linspace(20.0, 40.0, n_angles)
    inertial = np.linspace(0.06, 1.0, n_angles)
    return pd.DataFrame({
        "theta_deg": theta, "e_n": e_n, "is_steady": 1, "I_bulk": inertial,
        "mu_bulk": laws.mu_mk(inertial, *PAPER_MK_05) + rng.normal(0, 3e-3, n_angles),
        "mu_bulk_err": np.full(n_angles, 3e-3),
        "phi_bulk": laws.phi_dilatancy(inertial, 0.82, 0.31, 1.0) + rng.normal(0, 1e-3, n_angles),
        "phi_bulk_err": np.full(n_angles, 1e-3),
        "N1_over_P_bulk": laws.n1_over_p(inertial, 0.1, 0.43, -0.1, -0.06)
        + rng.normal(0, 3e-3, n_angles),
        "N1_over_P_bulk_err": np.full(n_angles, 3e-3),
    })


# ---------------------------------------------------------------- rheology (Figs. 1, 3a)

def test_rheology_points_and_errors_are_the_steady_data():
    frame = steady_frame()
    frame.loc[2, "is_steady"] = 0
    fit = fit_rheology(frame, "0.5")["rheology"]
    fig = plot_rheology(frame.sample(frac=1.0, random_state=0), 0.5, fit, read_paper().rheology)
    good, bad = frame[frame["is_steady"] == 1], frame[frame["is_steady"] == 0]
    for column in ("mu_bulk", "phi_bulk", "N1_over_P_bulk"):
        x, y = xy(fig, f"dem:{column}")
        np.testing.assert_array_equal(x, good["I_bulk"])
        np.testing.assert_array_equal(y, good[column])
        x, y = xy(fig, f"dem:{column}:not_steady")
        np.testing.assert_array_equal(x, bad["I_bulk"])
        np.testing.assert_array_equal(y, bad[column])
    # the error bars are the _err columns: segment half-lengths
    ax = one(fig, "dem:mu_bulk").axes
    segments = [seg for coll in ax.collections for seg in coll.get_segments()]
    halves = sorted(round(abs(s[1][1] - s[0][1]) / 2, 12) for s in segments)
    assert halves == sorted(np.round(frame["mu_bulk_err"], 12))
    plt.close(fig)


def test_rheology_curves_are_the_fitted_and_the_paper_laws():
    frame = steady_frame()
    fit = fit_rheology(frame, "0.5")["rheology"]
    fig = plot_rheology(frame, 0.5, fit, read_paper().rheology)
    x, y = xy(fig, "fit:mk")
    p = fit["mk"]["0.5"]
    np.testing.assert_allclose(y, laws.mu_mk(x, p["mu_s"], p["c1"], p["c2"], p["I0"]))
    assert x.max() >= frame["I_bulk"].max()
    x, y = xy(fig, "paper:mk")
    np.testing.assert_allclose(y, laws.mu_mk(x, *PAPER_MK_05))
    x, y = xy(fig, "paper:jfp")
    np.testing.assert_allclose(y, laws.mu_jfp(x, 0.23, 0.69, 0.20))
    x, y = xy(fig, "paper:linear")
    np.testing.assert_allclose(y, 0.29 + 0.76 * x)
    low = frame.loc[frame["theta_deg"] <= 28, "I_bulk"].max()  # linear: theta <= 28 only
    assert x.max() == pytest.approx(1.15 * low)
    x, y = xy(fig, "fit:linear")
    p = fit["linear"]["0.5"]
    np.testing.assert_allclose(y, p["tan_theta_r"] + p["b"] * x)
    x, y = xy(fig, "paper:dilatancy")
    np.testing.assert_allclose(y, 0.82 - 0.31 * x**1.00)
    x, y = xy(fig, "paper:normal_stress_difference")
    np.testing.assert_allclose(y, np.where(x <= 0.1, -0.06, 0.1 * x**2 + 0.43 * x - 0.1))
    p = fit["dilatancy"]["0.5"]
    x, y = xy(fig, "fit:dilatancy")
    np.testing.assert_allclose(y, p["phi_max"] - p["a"] * x ** p["alpha"])
    # the fit recovers the generating MK law closely: the curves nearly coincide
    assert np.max(np.abs(xy(fig, "fit:mk")[1] - xy(fig, "paper:mk")[1])) < 0.03
    plt.close(fig)


def test_rheology_draws_only_the_laws_present_for_that_e_n():
    frame = steady_frame(e_n=0.1)
    partial = fit_rheology(frame, "0.1", partial=True)["rheology"]
    partial.pop("jfp")
    fig = plot_rheology(frame, 0.1, partial, read_paper().rheology)
    assert not artists_by_gid(fig, "fit:jfp") and artists_by_gid(fig, "fit:mk")
    # the paper tabulates linear and JFP for e_n = 0.5 only, MK for both
    assert not artists_by_gid(fig, "paper:linear") and not artists_by_gid(fig, "paper:jfp")
    x, y = xy(fig, "paper:mk")
    np.testing.assert_allclose(y, laws.mu_mk(x, 0.26, 0.92, 0.36, 0.69))
    plt.close(fig)


def test_rheology_refuses_an_e_n_mismatch():
    frame = steady_frame()
    with pytest.raises(ValueError, match="e_n = 0.1 only"):
        plot_rheology(frame, 0.1)
    fit01 = fit_rheology(steady_frame(e_n=0.1), "0.1")["rheology"]
    with pytest.raises(ValueError, match=r"rheology.linear is for e_n = 0.1, not e_n = 0.5"):
        plot_rheology(frame, 0.5, fit01)
    with pytest.raises(ValueError, match="missing column"):
        plot_rheology(frame.drop(columns=["phi_bulk"]), 0.5)


def test_rheology_cli_writes_a_png_and_refuses_bad_input(tmp_path, capsys):
    frame = steady_frame()
    paths = []
    for k, (_, row) in enumerate(frame.iterrows()):
        paths.append(tmp_path / f"steady_{k}.csv")
        row.to_frame().T.to_csv(paths[-1], index=False)
    fit = tmp_path / "fit.yaml"
    fit.write_text(yaml.safe_dump(fit_rheology(frame, "0.5"), sort_keys=False))
    out = tmp_path / "fig" / "rheology.png"
    assert main(["figure", "rheology", "--e-n", "0.5", "--fit", str(fit), "--out", str(out),
                 *map(str, paths)]) == 0
    assert is_png(out)
    assert sorted(p.name for p in out.parent.iterdir()) == ["rheology.png"]  # no temp left
    capsys.readouterr()
    bad = tmp_path / "bad.png"
    assert main(["figure", "rheology", "--e-n", "0.1", "--fit", str(fit), "--out", str(bad),
                 *map(str, paths)]) == 2
    assert "fit_info.e_n = 0.5 but the figure (--e-n) has e_n = 0.1" in capsys.readouterr().err
    assert main(["figure", "rheology", "--e-n", "0.5", "--out", str(bad),
                 str(tmp_path / "nope.csv")]) == 2
    assert "nope.csv: file not found" in capsys.readouterr().err
    frame.drop(columns=["mu_bulk"]).to_csv(tmp_path / "no_mu.csv", index=False)
    assert main(["figure", "rheology", "--e-n", "0.5", "--out", str(bad),
                 str(tmp_path / "no_mu.csv")]) == 2
    assert "missing column(s) mu_bulk" in capsys.readouterr().err
    assert not bad.exists()


# ---------------------------------------------------------------- one DEM case

@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    """A synthetic DEM case analysed by the analysis package itself (its own CSV writers)."""
    root = tmp_path_factory.mktemp("figcase")
    bed = synthetic.SyntheticBed(box_length=10, n_rows=10, seed=3)
    case = synthetic.write_case(root / "case", bed, report_times=(10.0, 20.0, 30.0), t_end=100.0)
    tables = analyse_case(case, CaseSettings(), progress=lambda _: None)
    write_case(tables, root / "an")
    return root / "an"


def read_tables(folder: Path):
    return tuple(pd.read_csv(folder / f"{n}.csv") for n in (
        "profiles", "layer", "timeseries", "spectrum", "steady"))


def test_case_figure_plots_exactly_the_analysis_tables(analysed):
    profiles, layer, ts, spectrum, steady = read_tables(analysed)
    row = steady.iloc[0]
    assert row["com_y_verdict"] == "dominant peak"  # the synthetic series has a sinusoid
    fig = plot_case(profiles, layer, ts, spectrum, row)
    for t in profiles["t"].unique():
        for column, select in (("vx", "n_disks"), ("phi", "n_disks"), ("I", "rheology_defined"),
                               ("mu", "rheology_defined")):
            rows = profile_rows(profiles, t, select)
            assert len(rows) > 3
            x, y = xy(fig, f"profile:{column}:t{t:g}")
            np.testing.assert_array_equal(x, rows[column])
            np.testing.assert_array_equal(y, rows["y_mid"])
    for column in ("ke", "com_y", "h_max", "h_bulk", "vcom_x"):
        x, y = xy(fig, f"series:{column}")
        np.testing.assert_array_equal(x, ts["t"])
        np.testing.assert_array_equal(y, ts[column])
    x, y = xy(fig, "layer:v_avg")
    np.testing.assert_array_equal(x, layer["t"])
    np.testing.assert_array_equal(y, layer["v_avg"])
    positive = spectrum[spectrum["f"] > 0]
    for q in ("com_y", "h_bulk", "ke"):
        x, y = xy(fig, f"spectrum:{q}")
        np.testing.assert_array_equal(x, positive["f"])
        np.testing.assert_array_equal(y, positive[f"A_{q}"])
        if row[f"{q}_verdict"] == "dominant peak":
            x, y = xy(fig, f"peak:{q}")
            assert (x[0], y[0]) == (row[f"{q}_f_peak"], row[f"{q}_A_peak"])
        assert row[f"{q}_verdict"] in one(fig, f"verdict:{q}").get_text()
    marks = artists_by_gid(fig, "mark:t_steady")
    assert len(marks) == 4  # steady: marked on every series panel
    assert all(m.get_xdata()[0] == row["t_steady"] for m in marks)
    plt.close(fig)


def test_case_figure_says_no_dominant_peak_and_marks_none(analysed):
    profiles, layer, ts, spectrum, steady = read_tables(analysed)
    row = steady.iloc[0].copy()
    row["com_y_verdict"] = "no dominant peak"
    row["is_steady"] = 0
    fig = plot_case(profiles, layer, ts, spectrum, row)
    assert not artists_by_gid(fig, "peak:com_y")
    assert "no dominant peak" in one(fig, "verdict:com_y").get_text()
    assert artists_by_gid(fig, "peak:ke")
    assert not artists_by_gid(fig, "mark:t_steady")  # not steady: no steady start drawn
    plt.close(fig)


def test_case_cli_writes_a_png_and_names_a_missing_file_or_column(analysed, tmp_path, capsys):
    out = tmp_path / "case.png"
    assert main(["figure", "case", str(analysed), "--out", str(out)]) == 0
    assert is_png(out, 50_000)
    capsys.readouterr()
    broken = tmp_path / "broken"
    broken.mkdir()
    for name in ("profiles", "layer", "timeseries", "steady"):
        (broken / f"{name}.csv").write_text((analysed / f"{name}.csv").read_text())
    bad = tmp_path / "bad.png"
    assert main(["figure", "case", str(broken), "--out", str(bad)]) == 2
    assert "spectrum.csv: file not found" in capsys.readouterr().err
    pd.read_csv(analysed / "spectrum.csv").drop(columns=["A_ke"]).to_csv(
        broken / "spectrum.csv", index=False)
    assert main(["figure", "case", str(broken), "--out", str(bad)]) == 2
    assert "missing column(s) A_ke" in capsys.readouterr().err
    assert not bad.exists()


# ---------------------------------------------------------------- DEM against continuum
