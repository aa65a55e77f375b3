"""The paper's DEM-against-continuum figures (reproduce/plots_compare.py, Figs. 5-15): drawn
through the real CLI from small synthetic analysis folders and continuum runs, each artist
showing exactly its input; a missing case gives a figure that says so; bad input exits 2."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from figure_helpers import is_png, one, xy
from tiers import slow

from analysis.plots import artists_by_gid, plt
from chuteflow.figures import draw_figure
from compare.plots_ablation import nice_ceil, settle_time
from compare.plots_profiles import nearest_times
from compare.plots_slip import exponential_slip
from continuum.run_files import model_label
from reproduce.__main__ import build_parser, main

REPO = Path(__file__).resolve().parents[1]
TIMES = (100.0, 200.0, 300.0)
NAMES = ("fig05_profiles_24deg", "fig06_series_jfp_low", "fig07_series_jfp_high", "fig08_slip",
         "fig09_profiles_28deg", "fig10_series_mk", "fig11_mk_36deg", "fig12_series_en01",
         "fig13_constant_h", "fig14_constant_h_profiles", "fig15_n1")


def write_dem(folder: Path, theta: float, e_n: float = 0.5, slip_ok: bool = True,
              dense_slip: bool = False) -> Path:
    """An analysis folder: 12 strips per report time (the top one empty), layer, steady, a
    dense series (phi_bulk; v_slip if ``dense_slip``)."""
    folder.mkdir(parents=True)
    rows = []
    for t in TIMES:
        for k in range(12):
            empty = k == 11
            rows.append({"t": t, "strip": k, "y_lo": k, "y_mid": k + 0.5,
                         "n_disks": 0.0 if empty else 20.0, "vx": theta * t / 1e3 * (k + 0.5),
                         "gdot": theta * t / 1e3, "I": 0.0 if empty else 0.01 * theta + k / 100,
                         "phi": 0.0 if empty else 0.8 - t / 3e3, "tau_yx": 10.0 - k,
                         "P": 20.0 - k, "eta": 0.0 if empty else 5.0 + k,
                         "rheology_defined": 0 if empty else 1})
    pd.DataFrame(rows).to_csv(folder / "profiles.csv", index=False)
    t = np.array(TIMES)
    pd.DataFrame({"t": t, "h_max": 22.0, "h_bulk": 20.0, "v_avg": theta * t / 100,
                  "v_slip": 0.1 * theta * (1 - np.exp(-t / 100)), "phi_bulk": 0.8 - t / 3e3,
                  "I_bulk": 0.01 * theta * t / 100}).to_csv(folder / "layer.csv", index=False)
    fit = {"v_ss": 0.1 * theta, "t_s": 100.0, "slip_scatter": 0.05} if slip_ok else \
        {"v_ss": np.nan, "t_s": np.nan, "slip_scatter": np.nan}
    pd.DataFrame([{"theta_deg": theta, "e_n": e_n, "slip_fit_ok": int(slip_ok),
                   "slip_fit_reason": "determined" if slip_ok else
                   "not determined: t_s = 689.2 beyond the last report time 300", **fit}]
                 ).to_csv(folder / "steady.csv", index=False)
    dense_t = np.arange(0.0, 300.1, 0.5)
    dense = {"t": dense_t, "ke": 1.0, "phi_bulk": 0.8 - dense_t / 3e3}
    if dense_slip:
        dense["v_slip"] = 0.1 * theta * (1 - np.exp(-dense_t / 100)) + 0.01 * np.sin(dense_t)
    pd.DataFrame(dense).to_csv(folder / "timeseries.csv", index=False)
    return folder


def write_run(folder: Path, theta: float, e_n: float = 0.5, rheology: str = "mk",
              n1: bool = True, dilation: bool = True, stop: str = "t_final",
              times=(5.0, 100.0, 200.0, 300.0, 500.0)) -> Path:
    """A continuum run folder: summary.json, timeseries.csv, profiles.csv (10 nodes)."""
    folder.mkdir(parents=True)
    summary = {"scene": f"{rheology}_{theta:g}", "angle": theta, "e_n": e_n, "stop": stop,
               "effects": {"rheology": rheology, "n1": n1, "dilation": dilation}}
    if stop == "model limit":
        summary.update(t_end=times[-1], model_limit={"kind": "solids fraction",
                                                      "t": times[-1]})
    (folder / "summary.json").write_text(json.dumps(summary))
    t = np.array(times)
    scale = 1.0 if rheology == "mk" else 1.3
    pd.DataFrame({"t": t, "h": 25.0, "v_avg": scale * theta * t / 100, "v_surface": 1.0,
                  "v_slip": 0.02 * t, "I_bulk": 0.01 * theta * t / 100,
                  "phi_bulk": 0.8 - t / 3e3, "steps": np.arange(t.size) + 10,
                  "newton_iterations": 3 * np.arange(t.size) + 30}
                 ).to_csv(folder / "timeseries.csv", index=False)
    y = np.linspace(0.5, 20.0, 10)
    pd.DataFrame([{"t": tt, "y": yy, "v": scale * theta * tt / 1e3 * yy, "gdot": 1.0,
                   "I": 0.3, "phi": 0.7, "tau": 10 - yy / 2, "P": 20 - yy, "eta": 3.0}
                  for tt in t for yy in y]).to_csv(folder / "profiles.csv", index=False)
    return folder


def figure_of(argv: list[str]):
    args = build_parser().parse_args(["figure", *map(str, argv)])
    return draw_figure(args)


def notes_text(fig) -> str:
    found = [t for t in fig.texts if t.get_gid() == "notes"]
    return found[0].get_text() if found else ""


def texts(fig) -> str:
    return " ".join(t.get_text() for t in [*fig.texts, *(a for ax in fig.axes for a in ax.texts),
                                            *(ax.title for ax in fig.axes)])


@pytest.fixture
def cases(tmp_path):
    """DEM cases at 20, 24, 28, 36 deg (e_n 0.5) and 38 deg (e_n 0.1), MK and JFP twins."""
    dem = {a: write_dem(tmp_path / f"dem{a}", a) for a in (20.0, 24.0, 28.0, 36.0)}
    dem[38.1] = write_dem(tmp_path / "dem38_en01", 38.0, e_n=0.1, slip_ok=False,
                          dense_slip=True)
    mk = {a: write_run(tmp_path / f"mk{a}", a) for a in (20.0, 24.0, 28.0, 36.0)}
    jfp = {a: write_run(tmp_path / f"jfp{a}", a, rheology="jfp", n1=False)
           for a in (20.0, 24.0, 28.0, 36.0)}
    const = {a: write_run(tmp_path / f"const{a}", a, dilation=False) for a in (20.0, 36.0)}
    return {"dem": dem, "mk": mk, "jfp": jfp, "const": const, "tmp": tmp_path}


@slow
def test_every_figure_is_drawn_through_the_cli(cases):
    dem = [str(d / "steady.csv") for d in cases["dem"].values()]
    for name in NAMES:
        out = cases["tmp"] / f"{name}.png"
        assert main(["figure", name, "--dem", *dem,
                     "--solid", *map(str, cases["mk"].values()),
                     "--dashed", *map(str, cases["jfp"].values()), "--out", str(out)]) == 0
        assert is_png(out, 10_000), name


def test_profiles_show_exactly_the_dem_strips_and_the_twin_at_the_same_times(cases):
    fig = figure_of(["fig09_profiles_28deg", "--dem", cases["dem"][28.0], cases["dem"][20.0],
                     "--solid", cases["mk"][28.0], "--dashed", cases["jfp"][28.0],
                     "--out", "x.png"])
    assert len(fig.axes) == 6
    dem = pd.read_csv(cases["dem"][28.0] / "profiles.csv")
    mk = pd.read_csv(cases["mk"][28.0] / "profiles.csv")
    for t in TIMES:
        rows = dem[(dem["t"] == t) & (dem["n_disks"] > 0)]
        x, y = xy(fig, f"dem:v:t{t:g}")
        np.testing.assert_array_equal(x, rows["vx"])
        np.testing.assert_array_equal(y, rows["y_mid"])
        assert one(fig, f"dem:v:t{t:g}").get_linestyle() == "None"
        x, y = xy(fig, f"dem:eta:t{t:g}")  # rheology strips only: the empty top strip is out
        np.testing.assert_array_equal(x, rows["eta"])
        line = mk[mk["t"] == t]
        x, y = xy(fig, f"continuum:tau:t{t:g}:solid")
        np.testing.assert_array_equal(x, line["tau"])
        np.testing.assert_array_equal(y, line["y"])
        assert one(fig, f"continuum:v:t{t:g}:dashed").get_linestyle() == "--"
    assert "28 deg, e_n 0.5" in texts(fig)
    assert "t = 100, 200, 300, nearest to the paper's t = 100, 200, 400, 2000" in \
        notes_text(fig)
    plt.close(fig)


def test_a_missing_angle_is_replaced_by_the_nearest_and_said(cases):
    fig = figure_of(["fig05_profiles_24deg", "--dem", cases["dem"][20.0], cases["dem"][28.0],
                     "--solid", cases["jfp"][28.0], "--angle", "25", "--out", "x.png"])
    assert "25 deg not in this config: nearest 24" not in notes_text(fig)
    assert "nearest 28 deg shown" in notes_text(fig)  # 28 wins over 20 deg
    assert one(fig, "continuum:v:t100:solid") is not None
    plt.close(fig)
    fig = figure_of(["fig05_profiles_24deg", "--out", "x.png"])  # no case at all
    assert "no DEM case" in texts(fig) and "24 deg: no case in this config" in notes_text(fig)
    plt.close(fig)


def test_series_show_layer_dense_and_twin_lines_and_name_missing_angles(cases):
    fig = figure_of(["fig06_series_jfp_low", "--dem", cases["dem"][20.0], cases["dem"][24.0],
                     "--solid", cases["jfp"][20.0], "--out", "x.png"])
    assert len(fig.axes) == 4
    layer = pd.read_csv(cases["dem"][24.0] / "layer.csv")
    for q in ("v_avg", "I_bulk", "phi_bulk", "v_slip"):
        x, y = xy(fig, f"dem:{q}:theta24")
        np.testing.assert_array_equal(y, layer[q])
    run = pd.read_csv(cases["jfp"][20.0] / "timeseries.csv")
    x, y = xy(fig, "continuum:v_avg:theta20:solid")
    np.testing.assert_array_equal(x, run["t"])
    np.testing.assert_array_equal(y, run["v_avg"])
    assert not artists_by_gid(fig, "continuum:v_slip:theta20:solid")  # slip: DEM only
    x, y = xy(fig, "dem_dense:phi_bulk:theta24")
    assert 0 < len(x) <= 400 and np.allclose(y, 0.8 - x / 3e3)
    notes = notes_text(fig)
    assert "the paper's 16, 18, 22, 26, 28 deg not in this config" in notes
    assert "no continuum run at 24 deg" in notes
    plt.close(fig)


def test_slip_fit_band_and_undetermined_fit(cases):
    fig = figure_of(["fig08_slip", "--dem", cases["dem"][36.0], "--angles", "32",
                     "--out", "x.png"])
    t, v = xy(fig, "fit:v_slip:theta36")
    np.testing.assert_allclose(v, 3.6 * (1 - np.exp(-t / 100.0)))
    band = one(fig, "band:v_slip:theta36").get_paths()[0].vertices[:, 1]
    assert np.isclose(band.max() - v.max(), 0.05 * 3.6)
    assert "32 deg not in this config: nearest 36 deg shown" in notes_text(fig)
    assert "report times only" in notes_text(fig)
    plt.close(fig)
    fig = figure_of(["fig12_series_en01", "--dem", cases["dem"][38.1], "--out", "x.png"])
    assert not artists_by_gid(fig, "fit:v_slip:theta38")
    assert "t_s = 689.2 beyond the last report time" in texts(fig)
    dense = pd.read_csv(cases["dem"][38.1] / "timeseries.csv")
    shown = artists_by_gid(fig, "dem:v_slip:theta38")  # 38 deg stands in for 34, 38, 42
    assert len(shown) == 3
    for art in shown:
        np.testing.assert_array_equal(art.get_ydata(), dense["v_slip"])
    plt.close(fig)


def test_ablation_lines_are_v_avg_and_missing_runs_are_named(cases, tmp_path):
    stopped = write_run(tmp_path / "stopped36", 36.0, n1=False, stop="model limit",
                        times=(5.0, 100.0, 200.0))
    fig = figure_of(["fig15_n1", "--solid", cases["mk"][20.0], cases["mk"][36.0],
                     "--dashed", stopped, "--angles", "20", "36", "--out", "x.png"])
    run = pd.read_csv(cases["mk"][36.0] / "timeseries.csv")
    t, v = xy(fig, "solid:v_avg:theta36")
    np.testing.assert_array_equal(v, run["v_avg"])
    notes = notes_text(fig)
    assert "dashed lines: no run at 20 deg in this config" in notes
    assert "36 deg, MK, no N1: the run ends, model limit (solids fraction) at t = 200" in notes
    plt.close(fig)
    fig = figure_of(["fig14_constant_h_profiles", "--solid", cases["mk"][36.0], "--dashed",
                     cases["const"][36.0], "--times", "100", "700", "--out", "x.png"])
    prof = pd.read_csv(cases["const"][36.0] / "profiles.csv")
    np.testing.assert_array_equal(xy(fig, "dashed:P:t100")[0], prof[prof["t"] == 100]["P"])
    assert "no profile at t = 700" in notes_text(fig)
    plt.close(fig)


def test_bad_input_exits_2_naming_the_file(cases, capsys):
    (cases["dem"][20.0] / "profiles.csv").unlink()
    assert main(["figure", "fig05_profiles_24deg", "--dem", str(cases["dem"][20.0]),
                 "--out", str(cases["tmp"] / "a.png")]) == 2
    assert "profiles.csv: file not found" in capsys.readouterr().err
    prof = cases["mk"][24.0] / "profiles.csv"
    pd.read_csv(prof).drop(columns=["tau"]).to_csv(prof, index=False)
    assert main(["figure", "fig09_profiles_28deg", "--solid", str(cases["mk"][24.0]),
                 "--out", str(cases["tmp"] / "b.png")]) == 2
    assert "profiles.csv: lacks column(s) tau" in capsys.readouterr().err
    assert not (cases["tmp"] / "b.png").exists()


def test_profile_times_are_the_report_windows_nearest_to_the_papers(cases):
    fig = figure_of(["fig05_profiles_24deg", "--dem", cases["dem"][24.0], "--paper-times",
                     "90", "110", "250", "--out", "x.png"])
    assert artists_by_gid(fig, "dem:v:t100") and artists_by_gid(fig, "dem:v:t200")
    assert not artists_by_gid(fig, "dem:v:t300")  # no paper time is nearest to it
    assert "t = 100, 200, nearest to the paper's t = 90, 110, 250" in notes_text(fig)
    plt.close(fig)
    assert nearest_times([100.0, 200.0, 300.0], [100, 200, 500]) == [100.0, 200.0, 300.0]
    assert nearest_times([100.0, 200.0], None) == [100.0, 200.0]


def test_small_functions_against_exact_values():
    assert exponential_slip(np.array([0.0, 50.0]), 2.0, 50.0).tolist() == [0.0,
                                                                           2.0 * (1 - np.exp(-1))]
    t = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    assert settle_time(t, np.array([0.0, 5.0, 9.9, 10.0, 10.0])) == 20.0
    assert settle_time(t, np.full(5, 3.0)) == 0.0
    assert [nice_ceil(x) for x in (0.7, 1.0, 1.2, 3000.0, 6001.0)] == [1.0, 1.0, 2.0, 5000.0,
                                                                      10000.0]
    assert model_label({"rheology": "mk", "n1": True, "dilation": False}) == \
        "MK + N1, constant h"
    assert model_label({"rheology": "mk", "n1": False}) == "MK, no N1"
    assert model_label({"rheology": "jfp", "n1": False}) == "JFP"


def test_workflow_case_selection():
    spec = importlib.util.spec_from_file_location(
        "paper_compare_cases", REPO / "workflow/lib/paper_compare_cases.py")
    cases = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cases)
    have = ["20", "26", "32", "38", "42"]
    assert cases.nearest(have, [34, 38, 42]) == ["32", "38", "42"]
    assert cases.nearest(have, [23]) == ["20"]  # a tie: the smaller angle
    assert cases.nearest([], [24]) == []
    assert cases.in_range(have, 30, 40) == ["32", "38"]
    assert cases.pick(have, {"nearest": [24], "range": [30, 36]}) == ["26", "32"]
    assert cases.exact(["20", "28.0", "36"], [20, 24, 28]) == ["20", "28"]
