"""Figs. 18-21 of the steady flow mark, in every panel, the data of a case the analysis does not
find steady (steady.csv ``is_steady = 0``), with a footnote that says which and why; Fig. 20
draws a panel only for a paper angle the config has a case for, and names the others."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from figure_helpers import one, xy
from matplotlib.colors import to_rgb

from analysis.case_files import AnalysedCase
from analysis.plots import artists_by_gid, plt
from chuteflow import figures
from chuteflow.figures import draw_figure

QUANTITIES = ("com_y", "h_bulk", "ke")
DRIFTS = "still drifts: ke changes +30% +- 2%; too short: ke holds n_eff = 9 < 20"


@pytest.fixture(scope="module")
def rp() -> Iterator[SimpleNamespace]:
    """The two figure modules (and the CLI), imported here and not at collection; what this
    import adds to the figure registry and to sys.modules goes again afterwards."""
    modules, registered = set(sys.modules), set(figures.FIGURES)
    yield SimpleNamespace(osc=importlib.import_module("reproduce.plots_oscillations"),
                          spectra=importlib.import_module("reproduce.plots_spectra"),
                          main=importlib.import_module("reproduce.__main__"))
    for name in set(figures.FIGURES) - registered:
        del figures.FIGURES[name]
    for name in set(sys.modules) - modules:
        del sys.modules[name]


def steady_row(theta: float, steady: bool = True, **over) -> dict:
    """A steady.csv row with the columns Figs. 18-21 read."""
    row = {"theta_deg": theta, "e_n": 0.5, "is_steady": int(steady), "at_rest": 0,
           "steady_reason": "steady from t = 100" if steady else DRIFTS, "bulk_defined": 1,
           "I_bulk": 0.01 * theta, "Re_hmax": 10.0 * theta, "Re_hbulk": 9.0 * theta,
           "v_slip": 0.1 * theta, "delta_h_bulk": theta / 10}
    for k, q in enumerate(QUANTITIES):
        row |= {f"{q}_f_peak": 0.1 - theta / 1000 + k * 1e-3,
                f"{q}_A_peak": theta / 100 * (k + 1), f"{q}_verdict": "dominant peak"}
    return row | over


def spectrum(theta: float) -> pd.DataFrame:
    f = np.arange(0, 40) / 200
    return pd.DataFrame({"f": f, "A_com_y": 0.01 + theta / 1e3 * f, "A_h_bulk": 0.02 + f,
                         "A_ke": 0.5 + f})


def case(theta: float, steady: bool = True, **over) -> AnalysedCase:
    """A case as the figures' readers give it, built in memory."""
    return AnalysedCase(Path(f"theta{theta:g}"), float(theta), 0.5,
                        pd.Series(steady_row(theta, steady, **over)),
                        {"spectrum": spectrum(theta)})


def note(fig) -> str:
    return " ".join(t.get_text().replace("\n", " ") for t in fig.texts
                    if t.get_gid() == "note")


def paler(fig, gid: str, than: str) -> bool:
    """The artist ``gid`` is drawn in a lighter shade of the colour of ``than``."""
    pale, full = (np.array(to_rgb(one(fig, g).get_color())) for g in (gid, than))
    return bool(np.all(pale >= full) and pale.sum() > full.sum() + 0.5)


def test_the_footnote_names_the_cases_not_steady_and_why(rp):
    cases = [case(20, False), case(24, False), case(30),
             case(16, False, at_rest=1, steady_reason="at rest: KE per disk < 1e-06 m g d")]
    assert rp.osc.unsteady_reason(cases[0]) == "still drifts, too short"
    text = rp.osc.not_steady_note(cases, "pale symbols", "end-of-run values")
    assert text == ("pale symbols: not steady (steady.csv is_steady = 0; end-of-run values): "
                    "20, 24 deg (still drifts, too short); 16 deg (at rest)")
    assert rp.osc.not_steady_note([case(30)], "pale symbols", "end-of-run values") == ""
    assert not rp.osc.is_steady(case(16, True, at_rest=1))


def test_fig18_draws_the_cases_not_steady_pale_in_every_panel(rp):
    fig = rp.osc.plot_reynolds([case(20), case(24, False), case(28)], 16.0, 0.5)
    for gid in ("dem:Re_hmax", "dem:Re_hbulk", "dem:v_slip_scaled", "dem:delta_h_bulk"):
        np.testing.assert_allclose(xy(fig, gid)[0], [0.2, 0.28])
        np.testing.assert_allclose(xy(fig, f"{gid}:not_steady")[0], [0.24])
        assert paler(fig, f"{gid}:not_steady", gid), gid
    (inset,) = fig.axes[0].child_axes
    inset_lines = {line.get_gid(): line for line in inset.lines}
    for column in ("Re_hmax", "Re_hbulk"):
        np.testing.assert_allclose(inset_lines[f"inset:{column}"].get_xdata(), [0.2, 0.28])
        np.testing.assert_allclose(inset_lines[f"inset:{column}:not_steady"].get_xdata(), [0.24])
    np.testing.assert_allclose(xy(fig, "dem:Re_hmax:not_steady")[1], [240.0])
    assert one(fig, "dem:Re_hbulk:not_steady").get_label() == "h = h_bulk (not steady)"
    assert one(fig, "dem:delta_h_bulk:not_steady").get_markerfacecolor() == "none"
    assert "pale symbols: not steady" in note(fig) and "24 deg (still drifts, too short)" in \
        note(fig)
    plt.close(fig)
    fig = rp.osc.plot_reynolds([case(20, False)], 16.0, 0.5)  # none steady: no empty artist
    assert artists_by_gid(fig, "dem:Re_hmax") == []
    assert len(artists_by_gid(fig, "dem:v_slip_scaled:not_steady")) == 1
    plt.close(fig)


def test_fig19_dashes_the_spectrum_and_opens_the_peak_of_a_case_not_steady(rp):
    fig = rp.spectra.plot_spectra([case(20), case(24, False)], 0.5, 0.3)
    steady, drifting = one(fig, "spectrum:com_y:theta20"), one(fig, "spectrum:com_y:theta24")
    assert steady.get_linestyle() == "-" and drifting.get_linestyle() == "--"
    assert drifting.get_label() == "24 deg (not steady)" and steady.get_label() == "20 deg"
    assert one(fig, "peak:com_y:theta24").get_markerfacecolor() == "none"
    assert str(one(fig, "peak:com_y:theta20").get_markerfacecolor()) != "none"
    assert "dashed lines, open triangles: not steady" in note(fig)
    assert "last quarter of the run): 24 deg (still drifts" in note(fig)
    plt.close(fig)


def test_fig20_says_in_the_panel_title_that_a_case_is_not_steady(rp):
    fig = rp.spectra.plot_spectra_three([case(30), case(36, False), case(42)], 0.5, 0.3)
    titles = [ax.get_title(loc="left") for ax in fig.axes if ax.get_title(loc="left")]
    assert [t[:3] for t in titles] == ["(a)", "(b)", "(c)"]
    assert ["not steady (still drifts, too short)" in t for t in titles] == [False, True, False]
    plt.close(fig)


def test_fig20_draws_only_the_panels_of_the_paper_angles_the_config_has(rp):
    fig = rp.spectra.plot_spectra_three([case(30), case(43)], 0.5, 0.3)
    titles = [ax.get_title(loc="left") for ax in fig.axes if ax.get_title(loc="left")]
    assert [t.split(" deg")[0] for t in titles] == ["(a) theta = 30", "(c) theta = 43"]
    assert artists_by_gid(fig, "missing") == []
    assert len(artists_by_gid(fig, "spectrum:ke:theta43")) == 1
    assert ("(b) paper's 36 deg: no case of e_n = 0.5 within 3 deg in the config, panel left "
            "out") in note(fig)
    assert "(c) paper's 42 deg: config's nearest 43 deg" in note(fig)
    plt.close(fig)


@pytest.mark.parametrize("theta", [None, 20.0], ids=["no case", "none near"])
def test_fig20_without_a_case_near_the_paper_angles_says_so_and_draws_no_panel(rp, theta):
    cases = [] if theta is None else [case(theta)]
    fig = rp.spectra.plot_spectra_three(cases, 0.5, 0.3)
    assert fig.axes == []
    (statement,) = [t for t in fig.texts if t.get_gid() == "missing"]
    assert "no case of e_n = 0.5 within 3 deg of the paper's 30, 36, 42 deg" in \
        statement.get_text()
    assert ("no DEM case of e_n = 0.5 in the config" if theta is None
            else "the config's cases of e_n = 0.5: 20 deg") in note(fig)
    plt.close(fig)


def test_fig21_draws_the_peaks_of_cases_not_steady_pale_in_both_panels(rp):
    cases = [case(20, False), case(24, False, ke_verdict="no dominant peak"), case(30),
             case(34, ke_verdict="no dominant peak")]
    fig = rp.spectra.plot_peaks(cases, 0.5)
    for column in ("f_peak", "A_peak"):
        for q in QUANTITIES:
            steady_angles = [30, 34] if q != "ke" else [30]
            np.testing.assert_allclose(xy(fig, f"{column}:{q}")[0], steady_angles)
            np.testing.assert_allclose(xy(fig, f"{column}:{q}:not_steady")[0],
                                       [20, 24] if q != "ke" else [20])
            assert paler(fig, f"{column}:{q}:not_steady", f"{column}:{q}")
        np.testing.assert_allclose(xy(fig, f"{column}:ke:not_dominant")[0], [34])
        dull = one(fig, f"{column}:ke:not_dominant:not_steady")
        np.testing.assert_allclose(dull.get_xdata(), [24])
        assert dull.get_markerfacecolor() == "none"
        assert dull.get_label() == "KE (no dominant peak, not steady)"
    assert "pale symbols: not steady" in note(fig) and "20, 24 deg (still drifts" in note(fig)
    plt.close(fig)


@pytest.mark.parametrize("name", ["fig18_reynolds", "fig19_spectra", "fig20_spectra_angles",
                                  "fig21_dominant_peaks"])
def test_the_cli_reads_the_verdict_from_each_steady_csv(rp, tmp_path, name):
    files = []
    for theta, steady in ((30.0, True), (36.0, False)):
        folder = tmp_path / f"theta{theta:g}"
        folder.mkdir()
        pd.DataFrame([steady_row(theta, steady)]).to_csv(folder / "steady.csv", index=False)
        spectrum(theta).to_csv(folder / "spectrum.csv", index=False)
        files.append(str(folder / "steady.csv"))
    fig = draw_figure(rp.main.build_parser().parse_args(
        ["figure", name, "--cases", *files, "--out", str(tmp_path / "unused.png")]))
    if name == "fig20_spectra_angles":
        titles = " ".join(ax.get_title(loc="left") for ax in fig.axes)
        assert "theta = 36 deg (y_com: peak, h_bulk: peak, KE: peak)\nnot steady" in titles
    else:
        assert "not steady" in note(fig) and "36 deg (still drifts, too short)" in note(fig)
    plt.close(fig)
