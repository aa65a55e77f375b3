"""The paper's series figures draw what the data hold densely: the DEM's dense series
(timeseries.csv) as dots under the report-window symbols (Figs. 3, 6, 7, 10, 11), saying in
the notes which quantities have them; Fig. 13 draws the runs' v_avg (its caption's
quantity); Figs. 13 and 15 draw every row of a run's timeseries.csv and say how many rows
their lines join. Small in-memory cases and runs, drawn by the figure functions."""

from __future__ import annotations

import numpy as np
import pandas as pd
from figure_helpers import one, xy
from records import analysed_case, continuum_run

from analysis.plots import artists_by_gid, plt
from chuteflow.figures import FIGURES
from reproduce import plots_compare, plots_linear


def run(theta: float, times, scene: str = "mk_n1"):
    """A continuum run whose slip is not zero, so v_avg and v_avg - v_slip differ."""
    t = np.asarray(times, float)
    ts = pd.DataFrame({"t": t, "h": 25.0, "v_avg": theta * (1 - np.exp(-t / 100)),
                       "v_slip": 0.02 * t, "I_bulk": 0.1, "phi_bulk": 0.8})
    return continuum_run(theta, 0.5, scene, ts, source=f"{scene}{theta:g}")


def notes_text(fig) -> str:
    found = [t for t in fig.texts if t.get_gid() == "notes"]
    return found[0].get_text() if found else ""


def test_fig13_draws_each_runs_v_avg():
    solid, dashed = run(20.0, (5, 100, 200, 500)), run(36.0, (5, 100, 300), "mk_const_h")
    fig = plots_compare.fig13(solid=[solid], dashed=[dashed], angles_a=(20,), angles_b=(36,))
    for gid, r in (("solid:v_avg:theta20", solid), ("dashed:v_avg:theta36", dashed)):
        t, v = xy(fig, gid)
        np.testing.assert_array_equal(t, r.timeseries["t"])
        np.testing.assert_array_equal(v, r.timeseries["v_avg"])  # not v_avg - v_slip
    assert not artists_by_gid(fig, "solid:v_rel:theta20")
    for ax, r in zip(fig.axes[:2], (solid, dashed), strict=True):
        assert ax.get_ylabel() == "v_avg / sqrt(g d)"
        assert ax.get_ylim()[1] >= r.timeseries["v_avg"].max()
    notes = notes_text(fig)
    assert "v_avg: the runs' depth average" in notes and "lower by the runs' v_slip" in notes
    assert "the 3-4 rows of each run's timeseries.csv" in notes
    plt.close(fig)


def test_fig15_lines_hold_every_row_of_the_runs_timeseries():
    dense, sparse = run(20.0, np.linspace(1.0, 500.0, 300)), run(24.0, (5, 100, 300))
    fig = plots_compare.fig15(solid=[dense, sparse], angles=(20, 24))
    t, v = xy(fig, "solid:v_avg:theta20")
    assert len(t) == 300
    np.testing.assert_array_equal(v, dense.timeseries["v_avg"])  # the caption's quantity
    assert "the 3-300 rows of each run's timeseries.csv" in notes_text(fig)
    assert "report times (dots)" in notes_text(fig)
    plt.close(fig)


def dem_case(theta: float, dense: tuple[str, ...] = ("phi_bulk", "v_slip"), n: int = 3001):
    """A DEM case: three report windows (layer.csv) and a dense series of ``n`` rows, 0.1
    apart, holding ``dense``."""
    t = np.array([100.0, 200.0, 300.0])
    layer = pd.DataFrame({"t": t, "v_avg": theta * t / 100, "I_bulk": 0.01 * theta,
                          "phi_bulk": 0.8 - t / 3e3, "v_slip": 0.1 * theta,
                          "h_bulk": 20.0, "h_max": 22.0})
    st = np.arange(n) * 0.1
    series = pd.DataFrame({"t": st, "ke": 1.0, **{q: 0.8 - st / 3e3 + 1e-3 * np.sin(st)
                                                  for q in dense}})
    return analysed_case(theta, 0.5, f"dem{theta:g}", layer=layer, timeseries=series)


def test_fig06_dots_where_timeseries_has_the_quantity_and_notes_say_which():
    cases = [dem_case(20.0), dem_case(24.0)]
    fig = plots_compare.fig06(dem=cases, angles=(20, 24))
    for q in ("phi_bulk", "v_slip"):
        t, v = xy(fig, f"dem_dense:{q}:theta24")
        rows = cases[1].timeseries.set_index("t")[q]
        np.testing.assert_array_equal(v, rows.loc[t])  # snapshots of the dense series
        dots, symbols = one(fig, f"dem_dense:{q}:theta24"), one(fig, f"dem:{q}:theta24")
        lines = symbols.axes.get_lines()
        assert lines.index(dots) < lines.index(symbols)  # the report windows on top
        assert dots.get_markersize() < symbols.get_markersize()
    assert not artists_by_gid(fig, "dem_dense:v_avg:theta24")
    notes = notes_text(fig)
    assert ("dots: one in 8 snapshots of the dense timeseries.csv, 0.1 apart, of phi_bulk, "
            "v_slip") in notes
    assert "v_avg, I_bulk: report windows only (timeseries.csv has no such column)" in notes
    plt.close(fig)
    fig = plots_compare.fig10(dem=[dem_case(20.0, ("phi_bulk",), n=300)], angles=(20,))
    assert "dots: every snapshot of the dense timeseries.csv, 0.1 apart, of phi_bulk)" in \
        notes_text(fig)
    assert len(xy(fig, "dem_dense:phi_bulk:theta20")[0]) == 300
    plt.close(fig)


def write_dem_folder(folder, theta: float, dense: bool = True):
    """An analysis folder with what Fig. 3 reads: steady, layer and timeseries.csv."""
    folder.mkdir(parents=True)
    pd.DataFrame([{"theta_deg": theta, "e_n": 0.5, "I_bulk": 0.01 * theta,
                   "mu_bulk": 0.3 + 0.005 * theta, "phi_bulk": 0.8, "h_bulk": 20.0,
                   "bulk_defined": 1, "at_rest": 0}]).to_csv(folder / "steady.csv", index=False)
    t = np.array([100.0, 200.0, 300.0])
    pd.DataFrame({"t": t, "v_avg": theta * t / 100, "I_bulk": 0.01 * theta,
                  "phi_bulk": 0.8 - t / 3e3}).to_csv(folder / "layer.csv", index=False)
    st = np.arange(0.0, 300.05, 0.1)
    series = {"t": st, "ke": 1.0, "com_y": 10.0, "h_max": 22.0, "h_bulk": 20.0}
    if dense:
        series["phi_bulk"] = 0.8 - st / 3e3
    pd.DataFrame(series).to_csv(folder / "timeseries.csv", index=False)
    return folder / "steady.csv"


def test_fig03_draws_the_dense_phi_bulk_thinned_to_400_dots(tmp_path):
    entry = FIGURES["fig03_linear_rheology"]
    assert entry.draw is plots_linear.fig03_linear_rheology
    assert "timeseries" in entry.workflow["cases"]  # declared: the workflow passes it
    paths = [write_dem_folder(tmp_path / "a20", 20.0), write_dem_folder(tmp_path / "a24", 24.0,
                                                                        dense=False)]
    cases = entry.inputs[0].read(paths)
    fig = entry.draw(cases=cases, fit=None, e_n=0.5)
    series = pd.read_csv(tmp_path / "a20" / "timeseries.csv")
    t, v = xy(fig, "dem_dense:phi_bulk:theta20")
    step = -(-len(series) // 400)  # as the other series figures thin theirs
    assert len(series) > 400 and len(t) <= 400
    np.testing.assert_array_equal(t, series["t"].iloc[::step])
    np.testing.assert_array_equal(v, series["phi_bulk"].iloc[::step])
    dots, symbols = one(fig, "dem_dense:phi_bulk:theta20"), one(fig, "dem:phi_bulk:theta20")
    lines = symbols.axes.get_lines()
    assert lines.index(dots) < lines.index(symbols)
    assert not artists_by_gid(fig, "dem_dense:phi_bulk:theta24")  # no dense phi_bulk
    assert not artists_by_gid(fig, "dem_dense:v_avg:theta20")  # timeseries.csv has none
    labels = [t.get_text() for t in symbols.axes.get_legend().get_texts()]
    assert labels[0] == "report windows (layer.csv)"
    assert labels[1].startswith("dense series (timeseries.csv")
    plt.close(fig)
