"""The paper's DEM figures (reproduce/dem_*.py) through the real CLI: each draws exactly its
input tables, the theory lines are the package's own (cross-checked here where a second path
exists), a case the config lacks gives a figure that says so, and bad input exits 2 naming
the file. The case choice of the rules (workflow/lib/paper_cases.py) is tested too."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from figure_helpers import is_png, one, overlapping_texts, xy

from analysis.plots import artists_by_gid, plt
from analysis.synthetic import SyntheticBed, write_case
from chuteflow import figures
from chuteflow.dumps import write_dump
from chuteflow.figures import draw_figure
from chuteflow.paper import paper_values
from continuum.laws import LAWS
from continuum.parez import parez_one_term_v_avg, parez_one_term_velocity, parez_velocity

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow" / "lib"))
import paper_cases  # noqa: E402

PAPER = paper_values()["rheology"]
QUANTITIES = ("com_y", "h_bulk", "ke")


@pytest.fixture(scope="module")
def rp():
    """The reproduce package, imported here and not at collection: its figures stay out of
    the registry other test modules inspect, and leave it again after these tests."""
    import importlib

    module = SimpleNamespace(main=importlib.import_module("reproduce.__main__"),
                             linear=importlib.import_module("reproduce.plots_linear"),
                             snapshots=importlib.import_module("reproduce.plots_snapshots"),
                             io=importlib.import_module("chuteflow.dumps"))
    module.main.build_parser()  # registers the figures
    yield module
    for name in [n for n, entry in figures.FIGURES.items() if entry.package == "reproduce"]:
        del figures.FIGURES[name]
    for name in [n for n in sys.modules if n == "reproduce" or n.startswith("reproduce.")]:
        del sys.modules[name]


def main(rp, argv: list[str]) -> int:
    return rp.main.main(argv)


def figure_of(rp, argv: list[str]):
    """The Figure the CLI would save for ``argv`` (same parsing and reading)."""
    return draw_figure(rp.main.build_parser().parse_args([*argv, "--out", "unused.png"]))


def note(fig) -> str:
    return " ".join(t.get_text().replace("\n", " ") for t in fig.texts
                    if t.get_gid() == "note")


def texts(fig) -> str:
    return " ".join(t.get_text() for t in fig.texts) + " ".join(
        t.get_text() for ax in fig.axes for t in ax.texts)


def steady_row(theta: float, e_n: float, **over) -> dict:
    i = 0.01 * theta
    row = {"theta_deg": theta, "e_n": e_n, "is_steady": 1, "at_rest": 0, "bulk_defined": 1,
           "t_steady": 100.0, "spectrum_t_start": 100.0, "I_bulk": i, "mu_bulk": 0.3 + 0.5 * i,
           "phi_bulk": 0.8 - 0.3 * i, "N1_over_P_bulk": 0.1 * i, "h_bulk": 20.0,
           "Re_hmax": 10 * theta, "Re_hbulk": 9 * theta, "v_slip": 0.1 * theta,
           "delta_h_bulk": theta / 10}
    for k, q in enumerate(QUANTITIES):
        row |= {f"{q}_f_peak": 0.1 - theta / 1000 + k * 1e-3, f"{q}_A_peak": theta / 100 * (k + 1),
                f"{q}_verdict": "dominant peak"}
    row["steady_reason"] = ("steady from t = 100" if over.get("is_steady", 1) == 1
                            else "still drifts: ke changes +20%")
    return row | over


def write_tables(folder: Path, theta: float, e_n: float = 0.5, t_end: float = 300.0,
                 **over) -> Path:
    """One analysed case in the analysis' CSV layout (the columns the figures read)."""
    folder.mkdir(parents=True)
    pd.DataFrame([steady_row(theta, e_n, **over)]).to_csv(folder / "steady.csv", index=False)
    t = np.arange(0.0, t_end + 1e-9, 0.5)
    pd.DataFrame({"t": t, "ke": 1 + 0 * t, "com_y": 10 + 0.2 * np.sin(0.3 * t),
                  "h_max": 21 + 0 * t, "h_bulk": 20 + 0.4 * np.sin(0.3 * t)}).to_csv(
        folder / "timeseries.csv", index=False)
    f = np.arange(0, 40) / 200
    pd.DataFrame({"f": f, "A_com_y": 0.01 + theta / 1e3 * f, "A_h_bulk": 0.02 + f,
                  "A_ke": 0.5 + f}).to_csv(folder / "spectrum.csv", index=False)
    pd.DataFrame({"t": [100.0, 200.0, 300.0], "v_avg": [1.0, 1.5, 1.7],
                  "I_bulk": [0.1, 0.15, 0.16], "phi_bulk": [0.8, 0.79, 0.79]}).to_csv(
        folder / "layer.csv", index=False)
    return folder / "steady.csv"


@pytest.fixture
def cases(tmp_path):
    """e_n = 0.5 at 20, 24, 30, 34 deg (34 not steady, 24 without a dominant ke peak),
    e_n = 0.1 at 26 deg and a bed at rest at 16 deg."""
    root = tmp_path / "analysis"
    out = {"0.5": [write_tables(root / "a20", 20), write_tables(root / "a24", 24,
                                                                  ke_verdict="no dominant peak"),
                   write_tables(root / "a30", 30), write_tables(root / "a34", 34, is_steady=0,
                                                                  t_end=250.0)],
           "0.1": [write_tables(root / "b26", 26, e_n=0.1)],
           "rest": [write_tables(root / "r16", 16, at_rest=1)]}
    return out


def test_fig01_paper_laws_for_both_e_n_and_dem_points(rp, cases, tmp_path):
    files = [*cases["0.5"], *cases["0.1"], *cases["rest"]]
    argv = ["figure", "fig01_rheology_laws", "--cases", *map(str, files)]
    fig = figure_of(rp, argv)
    assert len([ax for ax in fig.axes if ax.get_title(loc="left")]) == 3
    for e_n, law in (("0.5", "mk"), ("0.1", "mk"), ("0.5", "jfp"), ("0.1", "dilatancy"),
                     ("0.5", "normal_stress_difference")):
        x, y = xy(fig, f"paper:{law}:en{e_n}")
        params = PAPER[law][e_n] | ({"I_star": PAPER[law]["I_star"]} if "I_star" in PAPER[law]
                                    else {})
        np.testing.assert_allclose(y, LAWS[law].curve(x, params))
    assert not artists_by_gid(fig, "paper:jfp:en0.1")  # the paper tabulates JFP for 0.5 only
    x, y = xy(fig, "dem:mu_bulk:en0.5")  # steady 0.5 cases; 34 deg is open (not steady)
    np.testing.assert_allclose(x, [0.20, 0.24, 0.30])
    np.testing.assert_allclose(y, 0.3 + 0.5 * x)
    assert one(fig, "dem:mu_bulk:en0.5:not_steady").get_markerfacecolor() == "none"
    assert "16 deg (at rest)" in note(fig)
    plt.close(fig)
    assert main(rp, [*argv, "--out", str(tmp_path / "fig01.png")]) == 0
    assert is_png(tmp_path / "fig01.png")


def test_one_term_inertial_number_is_that_of_the_differentiated_velocity(rp):
    """I of Eq. 21 in closed form against dv/dy of the one-term velocity by central
    differences over the bulk band with the hydrostatic pressure."""
    theta, tan_r, b, phi, h = 24.0, 0.29, 0.76, 0.8, 25.0
    y = np.linspace(0.2 * h, 0.8 * h, 61)
    for t in (10.0, 80.0, 400.0):
        dy = 1e-4
        gdot = (parez_one_term_velocity(y + dy, t, theta, tan_r, b, phi, h)
                - parez_one_term_velocity(y - dy, t, theta, tan_r, b, phi, h)) / (2 * dy)
        inertial = gdot / np.sqrt(phi * math.cos(math.radians(theta)) * (h - y))
        closed = rp.linear.one_term_inertial_number(t, theta, tan_r, b, phi, h)
        np.testing.assert_allclose(inertial, closed, rtol=1e-6)


def _fit(path: Path, rheology: dict, info: dict | None = None) -> Path:
    path.write_text(json.dumps({"rheology": rheology, "fit_info": {"e_n": 0.5, **(info or {})}}))
    return path


def test_fig03_linear_fit_and_parez_lines(rp, cases, tmp_path):
    fit = _fit(tmp_path / "fit.yaml", {"linear": {"0.5": {"tan_theta_r": 0.25, "b": 0.9}}})
    argv = ["figure", "fig03_linear_rheology", "--cases", *map(str, cases["0.5"]),
            "--fit", str(fit)]
    fig = figure_of(rp, argv)
    x, y = xy(fig, "law:linear")
    np.testing.assert_allclose(y, 0.25 + 0.9 * x)
    x, _ = xy(fig, "paper:linear")  # the paper's law beside ours
    np.testing.assert_allclose(xy(fig, "dem:mu_bulk")[0], [0.20, 0.24])  # theta <= 28 only
    assert not artists_by_gid(fig, "dem:v_avg:theta30")
    t, v = xy(fig, "parez:v_avg:theta24")
    np.testing.assert_allclose(v, parez_one_term_v_avg(t, 24.0, 0.25, 0.9, 0.8 - 0.3 * 0.24, 20.0))
    np.testing.assert_array_equal(xy(fig, "dem:v_avg:theta20")[1], [1.0, 1.5, 1.7])
    assert note(fig) == ""
    plt.close(fig)
    no_linear = _fit(tmp_path / "fit2.yaml", {}, {"linear": {"skipped": "2 angles <= 28 deg"}})
    fig = figure_of(rp, [*argv[:-1], str(no_linear)])
    x, y = xy(fig, "law:linear")
    np.testing.assert_allclose(y, 0.29 + 0.76 * x)  # the paper's
    assert "no linear law (2 angles <= 28 deg)" in note(fig)
    plt.close(fig)
    fig = figure_of(rp, ["figure", "fig03_linear_rheology"])
    assert "no flowing DEM case" in note(fig)
    plt.close(fig)


@pytest.fixture(scope="module")
def linear_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("linear")
    from continuum.__main__ import main as continuum_main

    for angle in (20, 24):
        assert continuum_main(["run", str(ROOT / "config/scenes/linear.yaml"), "--out",
                               str(root / f"theta{angle}"), "--set", f"angle={angle}"]) == 0
    return root


def test_fig04_parez_against_the_numerical_solution(rp, linear_runs, tmp_path):
    argv = ["figure", "fig04_parez_numerical", "--runs",
            *(str(linear_runs / f"theta{a}" / "summary.json") for a in (20, 24))]
    fig = figure_of(rp, [*argv, "--times", "50", "100", "7"])
    profiles = pd.read_csv(linear_runs / "theta24" / "profiles.csv")
    rows = profiles[profiles["t"] == 100.0]
    v_num, y_num = xy(fig, "numerical:v:t100")
    np.testing.assert_array_equal(v_num, rows["v"].to_numpy()[::max(1, len(rows) // 25)])
    # the three-term series and our solver agree within 2 % of the surface velocity
    exact = parez_velocity(y_num, 100.0, 24.0, 0.29, 0.76, 0.82, 25.0, n_terms=3)
    assert np.max(np.abs(v_num - exact)) < 0.02 * np.max(exact)
    v1, y1 = xy(fig, "parez1:v:t50")
    np.testing.assert_allclose(v1, parez_one_term_velocity(y1, 50.0, 24.0, 0.29, 0.76, 0.82, 25))
    assert xy(fig, "numerical:v_avg:theta20")[0][0] > 0
    assert "no numerical profile at t = 7" in note(fig)
    plt.close(fig)
    fig = figure_of(rp, ["figure", "fig04_parez_numerical"])
    assert "no continuum run of the linear scene" in texts(fig)
    plt.close(fig)
    broken = tmp_path / "mk"
    shutil.copytree(linear_runs / "theta24", broken)
    summary = json.loads((broken / "summary.json").read_text())
    summary["effects"]["rheology"] = "mk"
    (broken / "summary.json").write_text(json.dumps(summary))
    proc = subprocess.run([sys.executable, "-m", "reproduce", "figure", "fig04_parez_numerical",
                           "--runs", str(broken), "--out", str(tmp_path / "x.png")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2 and "summary.json" in proc.stderr and "linear" in proc.stderr


def test_periodic_images_draw_a_disk_cut_by_the_boundary_whole(rp):
    snap = rp.io.Snapshot(Path("x"), 0.0, np.array([0.2, 4.0, -0.1]), np.zeros(3),
                    np.array([0.5, 0.5, 0.5]), np.array([1, 2, 1]),
                    np.array([[0.0, 8.0], [-2.0, 10.0]]))
    x, _, _, kind = rp.snapshots.periodic_images(snap)
    np.testing.assert_allclose(sorted(x), sorted([0.2, 4.0, 7.9, 8.2, -0.1]))
    assert sorted(kind) == [1, 1, 1, 1, 2]


def test_fig02_and_fig16_draw_every_disk_base_black(rp, tmp_path):
    bed = SyntheticBed(box_length=8, n_rows=4)
    case = write_case(tmp_path / "case", bed, report_times=(10.0, 20.0), n_snap=2, t_end=20.0)
    fig = figure_of(rp, ["figure", "fig02_bed_snapshot", str(case), "--paper-angle", "24"])
    base, flow = one(fig, "bed:base"), one(fig, "bed:flow")
    assert len(base.get_paths()) == 4 and base.get_facecolor()[0][:3].tolist() == [0, 0, 0]
    assert len(flow.get_paths()) >= bed.n_flow
    assert note(fig) == ""  # 24 deg, e_n 0.5: the paper's case
    plt.close(fig)
    snaps = np.zeros((1, 4 + bed.n_flow, 4))
    snaps[0, :, 0] = np.r_[np.full(4, 2), np.ones(bed.n_flow)]
    snaps[0, :, 1] = np.r_[np.full(4, 1.0), np.full(bed.n_flow, 0.5)]
    snaps[0, :, 2] = np.r_[2.0 * np.arange(4) + 1, np.arange(bed.n_flow) % 8 + 0.5]
    snaps[0, :, 3] = np.r_[np.full(4, -1.0), np.arange(bed.n_flow) // 8 + 0.5]
    write_dump(tmp_path / "bed" / "bed.dump", [5], [0.5], ((0, 8), (-2, 10)),
               ("type", "radius", "x", "y"), snaps)
    (tmp_path / "bed" / "run.json").write_text('{"kind": "settle"}')
    argv = ["figure", "fig16_bed_snapshots", str(case), "--bed", str(tmp_path / "bed")]
    fig = figure_of(rp, argv)
    assert [ax.get_title() for ax in fig.axes] == [
        f"t = {t}: 4 base, {bed.n_flow} flowing" for t in (0, 10, 20)]
    assert "paper's 42 deg: config's nearest 24 deg" in note(fig)
    # panels side by side: no tick label runs into its neighbour's, no note over a label
    assert overlapping_texts(fig) == []
    plt.close(fig)
    assert main(rp, [*argv, "--out", str(tmp_path / "fig16.png")]) == 0
    assert is_png(tmp_path / "fig16.png")


def test_fig17_and_fig18_draw_the_analysis_values(rp, cases, tmp_path):
    files = list(map(str, cases["0.5"]))
    fig = figure_of(rp, ["figure", "fig17_oscillations", "--cases", *files, "--span", "150"])
    t, h = xy(fig, "h_bulk:theta20")
    assert t[0] == 0 and t[-1] == 150
    np.testing.assert_allclose(h, 20 + 0.4 * np.sin(0.3 * (t + 100)))
    assert "34 deg: 150" not in note(fig) and "not steady" in note(fig)
    plt.close(fig)
    fig = figure_of(rp, ["figure", "fig17_oscillations", "--cases", *files, "--span", "200"])
    assert "34 deg: 150" in note(fig)  # its series ends at 250, t_0 = 100 (not steady)
    plt.close(fig)
    bed = tmp_path / "bed"
    bed.mkdir()
    (bed / "run.json").write_text(json.dumps({"settled": {"h_max": 16.0}}))
    undefined = write_tables(tmp_path / "u40", 40, bulk_defined=0, I_bulk="", Re_hmax="",
                             Re_hbulk="")
    fig = figure_of(rp, ["figure", "fig18_reynolds", "--cases", *files, str(undefined),
                     "--bed", str(bed)])
    x, re = xy(fig, "dem:Re_hmax")  # 34 deg is not steady: dem:Re_hmax:not_steady
    np.testing.assert_allclose(x, [0.2, 0.24, 0.3])
    np.testing.assert_allclose(re, 1000 * x)
    np.testing.assert_allclose(xy(fig, "dem:Re_hmax:not_steady")[0], [0.34])
    (inset,) = fig.axes[0].child_axes
    (line,) = [a for a in inset.lines if a.get_gid() == "inset:Re_hbulk"]
    np.testing.assert_allclose(line.get_ydata(), 900 * x)
    assert inset.get_yscale() == "log"
    np.testing.assert_allclose(xy(fig, "dem:v_slip_scaled")[1], 10 * x / 4.0)
    np.testing.assert_allclose(xy(fig, "dem:delta_h_bulk")[1], 10 * x)
    assert "40 deg" in note(fig)
    plt.close(fig)


def test_fig19_to_fig21_spectra_and_peaks(rp, cases, tmp_path):
    files = list(map(str, cases["0.5"]))
    fig = figure_of(rp, ["figure", "fig19_spectra", "--cases", *files])
    f, a = xy(fig, "spectrum:com_y:theta30")
    np.testing.assert_allclose(a, 0.01 + 0.03 * f)
    assert f[0] > 0 and f[-1] <= 0.3
    assert len(artists_by_gid(fig, "paper:f:theta36")) == 1
    plt.close(fig)
    fig = figure_of(rp, ["figure", "fig20_spectra_angles", "--cases", *files])
    assert len(artists_by_gid(fig, "spectrum:ke:theta30")) == 1  # the paper's 30 deg
    assert len(artists_by_gid(fig, "spectrum:h_bulk:theta34")) == 1  # stands for 36
    assert "42 deg: no case" in texts(fig)
    assert "paper's 36 deg: config's nearest 34 deg" in note(fig)
    plt.close(fig)
    fig = figure_of(rp, ["figure", "fig21_dominant_peaks", "--cases", *files])
    x, f = xy(fig, "f_peak:ke")  # 34 deg is not steady: f_peak:ke:not_steady
    np.testing.assert_allclose(x, [20, 30])
    np.testing.assert_allclose(f, 0.1 - x / 1000 + 2e-3)
    assert one(fig, "A_peak:ke:not_dominant").get_markerfacecolor() == "none"
    stars = xy(fig, "paper:f_peak")
    np.testing.assert_allclose(stars[1], [0.09, 0.04, 0.02])
    assert "30" not in note(fig) and "36, 42" in note(fig)
    plt.close(fig)


def test_missing_cases_give_a_figure_that_says_so(rp, tmp_path):
    for name in ("fig17_oscillations", "fig18_reynolds", "fig19_spectra",
                 "fig20_spectra_angles", "fig21_dominant_peaks"):
        out = tmp_path / f"{name}.png"
        assert main(rp, ["figure", name, "--out", str(out)]) == 0
        assert is_png(out, 10_000)
        fig = figure_of(rp, ["figure", name])
        assert "no DEM case of e_n = 0.5" in note(fig) or "no case" in texts(fig)
        plt.close(fig)


def test_bad_input_exits_2_naming_the_file(rp, cases, tmp_path, capsys):
    broken = Path(cases["0.5"][0]).parent / "timeseries.csv"
    broken.write_text(broken.read_text()[:-40])
    out = tmp_path / "x.png"
    assert main(rp, ["figure", "fig17_oscillations", "--cases", *map(str, cases["0.5"]),
                 "--out", str(out)]) == 2
    assert str(broken) in capsys.readouterr().err and not out.exists()
    assert main(rp, ["figure", "fig19_spectra", "--cases", str(cases["0.1"][0]),
                 "--out", str(out)]) == 2
    assert "e_n = 0.1" in capsys.readouterr().err
    assert main(rp, ["figure", "fig21_dominant_peaks", "--cases", str(tmp_path / "none.csv"),
                 "--out", str(out)]) == 2
    assert "none" in capsys.readouterr().err and not out.exists()


def test_real_analysis_tables_feed_every_steady_figure(rp, tmp_path):
    """A synthetic DEM case through `analysis case`: the figures read its real columns."""
    case = write_case(tmp_path / "case", SyntheticBed(box_length=10, n_rows=6),
                      report_times=(10.0, 20.0, 30.0), t_end=60.0)
    subprocess.run([sys.executable, "-m", "analysis", "case", str(case), "--out",
                    str(tmp_path / "out")], check=True, cwd=ROOT,
                   capture_output=True)
    steady = str(tmp_path / "out" / "steady.csv")
    for name in ("fig01_rheology_laws", "fig03_linear_rheology", "fig17_oscillations",
                 "fig18_reynolds", "fig19_spectra", "fig20_spectra_angles",
                 "fig21_dominant_peaks"):
        assert main(rp, ["figure", name, "--cases", steady, "--out", str(tmp_path / f"{name}.png")
                     ]) == 0, name


def test_paper_cases_choose_the_nearest_angle_and_say_nothing_for_no_files():
    cases = [("0.5", "20"), ("0.5", "36"), ("0.5", "28"), ("0.1", "42"), ("0.5", "32")]
    assert paper_cases.nearest_case(cases, "small", 42.0) == "results/dem/en0.5/small/theta36"
    assert paper_cases.nearest_case(cases, "small", 30.0) == "results/dem/en0.5/small/theta32"
    assert paper_cases.nearest_case([("0.1", "20"), ("0.1", "42")], "small", 42.0) == \
        "results/dem/en0.1/small/theta42"
    assert paper_cases.bed_of("results/dem/en0.1/small/theta42") == "results/dem/en0.1/small/bed"
    assert paper_cases.analysis_files(cases, "s", "steady.csv", "0.5")[0] == \
        "results/analysis/en0.5/s/theta20/steady.csv"
    assert paper_cases.bed([("0.1", "20")], "small") == []
    assert paper_cases.flag("--cases", []) == ""
    assert paper_cases.flag("--cases", ["a", "b"]) == "--cases a b"
    runs = [("linear", "0.5", "28"), ("mk_n1", "0.5", "24"), ("linear", "0.5", "20"),
            ("linear", "0.1", "24")]
    assert paper_cases.linear_runs(runs, "summary.json") == [
        "results/continuum/linear/en0.5/theta20/summary.json",
        "results/continuum/linear/en0.5/theta28/summary.json"]
    with pytest.raises(ValueError, match="no DEM case"):
        paper_cases.nearest_case([], "small", 32.0)
