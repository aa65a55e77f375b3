"""The comparison figure (`python -m compare figure`): DEM cases against continuum runs matched
by theta and e_n, each plotting exactly its input (moved from test_analysis_figures.py)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from figure_helpers import is_png, one, xy
from records import analysed_case, continuum_run, write_case_folder, write_run_folder

from analysis.plots import plt
from compare.__main__ import main
from compare.plots import match_cases, plot_compare


def dem_case(theta: float, e_n: float = 0.5, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.array([50.0, 100.0, 200.0])
    layer = pd.DataFrame({"t": t, "v_avg": theta * t / 100 + rng.normal(0, 0.1, 3),
                          "I_bulk": rng.uniform(0.1, 0.5, 3), "phi_bulk": rng.uniform(0.6, 0.8, 3),
                          "h_bulk": rng.uniform(20, 30, 3), "h_max": rng.uniform(30, 35, 3),
                          "v_slip": rng.uniform(0, 1, 3)})
    return analysed_case(theta, e_n, f"dem{theta:g}", layer=layer)


def run_of(theta: float, scene: str = "mk_n1", e_n: float = 0.5):
    t = np.linspace(0.0, 200.0, 41)
    ts = pd.DataFrame({"t": t, "v_avg": np.sqrt(t) * theta / 10, "I_bulk": 1 - np.exp(-t / 50),
                       "phi_bulk": 0.82 - 0.1 * t / 200, "h": 25 + t / 100,
                       "v_slip": 0.5 * (1 - np.exp(-t / 40))})
    return continuum_run(theta, e_n, scene, ts, source=f"{scene}{theta:g}")


def test_compare_matches_by_theta_and_plots_both_exactly():
    dem = [dem_case(36.0, seed=1), dem_case(28.0, seed=2)]
    runs = [run_of(28.0), run_of(36.0), run_of(28.0, "jfp"),
            run_of(40.0), run_of(28.0, e_n=0.1)]
    pairs, unmatched = match_cases(dem, runs)
    assert [(c.theta, sorted(r.scene for r in rs)) for c, rs in pairs] == [
        (28.0, ["jfp", "mk_n1"]), (36.0, ["mk_n1"])]
    assert sorted((r.theta, r.e_n) for r in unmatched) == [(28.0, 0.1), (40.0, 0.5)]
    fig = plot_compare(pairs)
    for case, partners in pairs:
        key = f"theta{case.theta:g}:en0.5"
        for column in ("v_avg", "I_bulk", "phi_bulk", "h_bulk", "h_max", "v_slip"):
            x, y = xy(fig, f"dem:{column}:{key}")
            np.testing.assert_array_equal(x, case.layer["t"])
            np.testing.assert_array_equal(y, case.layer[column])
            assert one(fig, f"dem:{column}:{key}").get_linestyle() == "None"  # symbols
        for run in partners:
            for column in ("v_avg", "I_bulk", "phi_bulk", "h", "v_slip"):
                x, y = xy(fig, f"continuum:{column}:{key}:{run.scene}")
                np.testing.assert_array_equal(x, run.timeseries["t"])
                np.testing.assert_array_equal(y, run.timeseries[column])
    styles = {one(fig, f"continuum:v_avg:theta28:en0.5:{s}").get_linestyle()
              for s in ("jfp", "mk_n1")}
    assert len(styles) == 2  # one line style per scene
    plt.close(fig)


def test_compare_without_a_partner_names_the_theta():
    with pytest.raises(ValueError, match=r"theta = 32 deg, e_n = 0.5 \(dem32\) has no "
                                         r"continuum run"):
        match_cases([dem_case(28.0), dem_case(32.0)], [run_of(28.0)])
    with pytest.raises(ValueError, match="theta = 28 deg, e_n = 0.5"):
        match_cases([dem_case(28.0)], [run_of(28.0, e_n=0.1)])  # same angle, other e_n


def test_compare_cli_png_missing_partner_and_missing_column(tmp_path, capsys):
    d28 = write_case_folder(tmp_path / "dem28", dem_case(28.0))
    d32 = write_case_folder(tmp_path / "dem32", dem_case(32.0))
    r28 = write_run_folder(tmp_path / "run28", run_of(28.0))
    out = tmp_path / "compare.png"
    assert main(["figure", "--dem", str(d28), "--continuum",
                 str(r28 / "timeseries.csv"), "--out", str(out)]) == 0  # a file inside works
    assert is_png(out)
    capsys.readouterr()
    bad = tmp_path / "bad.png"
    assert main(["figure", "--dem", str(d28), str(d32), "--continuum", str(r28),
                 "--out", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "DEM case theta = 32 deg" in err and "has no continuum run" in err
    pd.read_csv(r28 / "timeseries.csv").drop(columns=["h"]).to_csv(r28 / "timeseries.csv",
                                                                     index=False)
    assert main(["figure", "--dem", str(d28), "--continuum", str(r28),
                 "--out", str(bad)]) == 2
    assert "timeseries.csv: lacks column(s) h" in capsys.readouterr().err
    assert main(["figure", "--dem", str(d28), "--continuum", str(r28),
                 "--out", str(tmp_path / "fig.pdf")]) == 2
    assert not bad.exists()
