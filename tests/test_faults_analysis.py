"""Faults of the analysis package, through the real CLI on small inputs.

One group per class of the issue:

3. valid physics never breaks the analysis: a flow that stops (a real tiny LAMMPS bed at
   20 deg), constant and zero series, a layer thinned out so that its bulk band is empty, a
   band that cycles through three bin sets, a slip that still grows linearly;
4. nothing silently wrong: ``stress: true`` without stress columns, a dump window run.json
   lists but the folder lacks (or the reverse), corrupt steady.csv files given to ``fit``,
   too few angles for a law;
5. all or nothing: the case tables, a killed run's ``.partial`` folder, the figure saver;
6. every CLI error is ``error: <message>``, exit 2, no traceback.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from tiers import quick_first, slow

from analysis import series
from analysis.bulk_series import bulk_height_series
from analysis.case import CaseSettings, analyse_case, unflagged_gaps, write_case
from analysis.fits import LAWS
from analysis.plots import plt
from analysis.plots_case import summary_lines
from analysis.synthetic import DUMP_COLUMNS, SyntheticBed, snapshots
from analysis.synthetic import write_case as write_synthetic_case
from chuteflow.atomic_io import NonFiniteOutputError, atomic_directory
from chuteflow.dumps import write_dump
from chuteflow.figure_io import save_figure
from compare.scene import slip_problem

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / "config" / "scenes" / "mk_n1.yaml"
BED = SyntheticBed(box_length=10, n_rows=8, seed=5)
REPORTS = (10.0, 20.0, 30.0, 40.0)
CASE_TABLES = ("profiles", "layer", "timeseries", "spectrum", "steady")


def cli(*args: object, timeout: float = 180, module: str = "analysis"
        ) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", module, *map(str, args)],
                          capture_output=True, text=True, cwd=REPO, timeout=timeout)


def assert_ok(proc: subprocess.CompletedProcess) -> None:
    assert proc.returncode == 0, proc.stderr[-3000:]


def assert_error(proc: subprocess.CompletedProcess, *needles: str) -> str:
    """Exit 2, no traceback, the last stderr line 'error: ...' holding every needle."""
    assert proc.returncode == 2, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("error: "), proc.stderr[-3000:]
    for needle in needles:
        assert needle in last, (needle, last)
    return last


def assert_clean_tables(folder: Path) -> None:
    """Every case CSV exists, holds no 'nan'/'inf' text and no empty cell without its flag."""
    for name in CASE_TABLES:
        path = folder / f"{name}.csv"
        text = path.read_text()
        tokens = {cell.strip().lower() for line in text.splitlines() for cell in line.split(",")}
        assert not tokens & {"nan", "inf", "-inf"}, name
        assert unflagged_gaps(name, pd.read_csv(path)) == [], name


def no_hidden_files(folder: Path) -> None:
    hidden = [p.name for p in folder.iterdir() if p.name.startswith(".")]
    assert hidden == [], hidden


def synthetic_case(folder: Path, edit=None, slip=None, columns=DUMP_COLUMNS,
                   y_max: float = BED.n_rows + 5.0) -> Path:
    """A synthetic chute case (analysis.synthetic); ``edit(data, t)`` changes a window's atoms,
    ``slip(t)`` its base slip; ``columns`` the dump columns written."""
    case = write_synthetic_case(folder, BED, report_times=REPORTS, t_end=40.0)
    rng = np.random.default_rng(11)
    keep = [DUMP_COLUMNS.index(c) for c in columns]
    radii = None
    for report in REPORTS:
        bed = BED if slip is None else replace(BED, v_slip=slip(report))
        data = snapshots(bed, 60, rng)
        radii = data[0, :, 2].copy() if radii is None else radii
        data[:, :, 2] = radii  # the same disks in every window, as in a real run
        data = data if edit is None else edit(data, report)
        times = report - 0.1 * np.arange(59, -1, -1)
        write_dump(case / "dumps" / f"window_t{report:g}.lammpstrj",
                   np.rint(times / 1e-4).astype(int), times,
                   ((0.0, BED.box_length), (-2.0, y_max)), columns, data[:, :, keep])
    return case


def set_series(case: Path, **columns: np.ndarray) -> None:
    """Replace columns of the case's series.dat (same times)."""
    path = case / "series.dat"
    header = path.read_text().splitlines()[0].lstrip("#").split()
    frame = pd.read_csv(path, sep=r"\s+", comment="#", header=None, names=header)
    for name, values in columns.items():
        frame[name] = values
    body = frame.to_csv(sep=" ", header=False, index=False, float_format="%.10g")
    path.write_text("# " + " ".join(header) + "\n" + body)


def chute_run_json(case: Path, **extra: object) -> None:
    """Make the synthetic run.json look like the DEM runner's chute run.json."""
    run = json.loads((case / "run.json").read_text())
    run.pop("theta_deg")
    run.update(kind="chute", theta=24.0, t_final=40.0, bed=str(case.parent / "bed"), **extra)
    (case / "run.json").write_text(json.dumps(run))


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> tuple[Path, Path]:
    """A synthetic case and its analysis folder (CLI)."""
    root = tmp_path_factory.mktemp("good")
    case = synthetic_case(root / "case")
    chute_run_json(case)
    out = root / "an"
    assert_ok(cli("case", case, "--out", out))
    return case, out


# --------------------------------------------------------------------------------------
# 3. valid physics never breaks the analysis


@pytest.mark.parametrize("kind", ["constant", "zero", "straight line"])
def test_a_series_without_variance_has_no_dominant_peak(kind):
    t = np.arange(400) * 0.1
    x = {"constant": np.full(t.size, 4.7553065), "zero": np.zeros(t.size),
         "straight line": 2.0 + 0.013 * t}[kind]
    peak = series.dominant_peak(x, 0.1)
    assert peak.verdict == series.NO_PEAK
    assert (peak.frequency, peak.amplitude, peak.power_ratio) == (0.0, 0.0, 0.0)
    # a sinusoid of 1e-6 relative amplitude on the same level is resolved and dominant
    wave = x + 1e-6 * (1.0 + abs(x).max()) * np.sin(2 * np.pi * 0.5 * t)
    got = series.dominant_peak(wave, 0.1)
    assert got.verdict == series.PEAK and got.frequency == pytest.approx(0.5, abs=1e-3)
    assert math.isfinite(got.power_ratio)


def test_constant_and_zero_series_through_the_case_cli(tmp_path):
    case = synthetic_case(tmp_path / "case")
    n = len(pd.read_csv(case / "series.dat", sep=r"\s+", comment="#", header=None))
    set_series(case, com_y=np.full(n, 4.0), h_max=np.full(n, 8.5), ke=np.zeros(n))
    out = tmp_path / "an"
    proc = cli("case", case, "--out", out)
    assert_ok(proc)
    steady = pd.read_csv(out / "steady.csv").iloc[0]
    for q in ("com_y", "h_bulk", "ke"):
        assert steady[f"{q}_verdict"] == "no dominant peak", q
        assert steady[f"{q}_peak_power_ratio"] == 0.0, q
    # KE exactly zero: the flow is at rest (not a 'drift' of infinite relative size)
    assert steady["at_rest"] == 1 and steady["is_steady"] == 0
    assert steady["steady_reason"].startswith("at rest")
    assert_clean_tables(out)


@pytest.fixture(scope="module")
def stopped_flow(tmp_path_factory):
    """A real tiny bed tilted to 20 deg: it runs to rest within ~22 time units."""
    root = tmp_path_factory.mktemp("stopped")
    bed, case, out = root / "bed", root / "case", root / "an"
    for args in (("settle", "--e-n", "0.5", "--size", "tiny", "--seed", "3", "--var",
                  "t_settle_min=2", "--out", bed, "--quiet"),
                 ("chute", "--bed", bed, "--theta", "20", "--t-final", "36", "--report-times",
                  "12,24,36", "--stress", "--out", case, "--quiet")):
        proc = subprocess.run([sys.executable, "-m", "lammps_inputs", *map(str, args)],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr[-3000:]
    proc = cli("case", case, "--out", out)
    return case, out, proc


@slow
@pytest.mark.timeout(400)
def test_a_flow_that_stops_is_at_rest_with_no_peak_and_no_slip_fit(stopped_flow, tmp_path):
    case, out, proc = stopped_flow
    assert_ok(proc)
    assert_clean_tables(out)
    steady = pd.read_csv(out / "steady.csv").iloc[0]
    assert steady["at_rest"] == 1 and steady["is_steady"] == 0, steady["steady_reason"]
    assert "at rest" in steady["steady_reason"]
    assert steady["ke_steady"] < series.REST_KE
    for q in ("com_y", "h_bulk", "ke"):
        assert steady[f"{q}_verdict"] == "no dominant peak", q
    assert steady["slip_fit_ok"] == 0 and pd.isna(steady["v_ss"]) and pd.isna(steady["t_s"])
    assert steady["slip_fit_reason"].startswith("not determined")
    # the case figure and the fit take it: the fit leaves the case out and says why
    assert_ok(cli("figure", "case", out, "--out", tmp_path / "case.png"))
    proc = cli("fit", "--e-n", "0.5", "--out", tmp_path / "fit.yaml", out / "steady.csv")
    assert_ok(proc)
    assert "at rest" in proc.stderr
    fit = yaml.safe_load((tmp_path / "fit.yaml").read_text())
    assert fit["rheology"] == {} and set(fit["fit_info"]["not_fitted"]) == set(LAWS)
    assert "at rest" in fit["fit_info"]["left_out"][0]
    proc = cli("figure", "rheology", "--e-n", "0.5", "--fit", tmp_path / "fit.yaml", "--out",
               tmp_path / "rheology.png", out / "steady.csv")
    assert_ok(proc)  # the laws alone, the case named as not plotted
    assert "not plotted" in proc.stderr and "at rest" in proc.stderr


@slow
def test_a_layer_with_an_empty_bulk_band_is_undefined_not_an_error(tmp_path):
    # one disk flies at y = 60 above an 8-row bed: h_max ~ 60, the band [12, 48] is empty
    def fly(data, _t):
        data[:, -1, DUMP_COLUMNS.index("y")] = 60.0
        return data

    case = synthetic_case(tmp_path / "case", edit=fly, y_max=70.0)
    out = tmp_path / "an"
    assert_ok(cli("case", case, "--out", out))
    assert_clean_tables(out)
    layer = pd.read_csv(out / "layer.csv")
    assert (layer["bulk_defined"] == 0).all() and (layer["phi_bulk"] == 0).all()
    assert layer[["h_bulk", "I_bulk", "mu_bulk", "eta_bulk", "Re_hmax"]].isna().all().all()
    assert (layer["v_avg"] > 0).all()  # what is defined is still reported
    steady = pd.read_csv(out / "steady.csv").iloc[0]
    assert steady["bulk_defined"] == 0 and pd.isna(steady["I_bulk"])
    proc = cli("fit", "--e-n", "0.5", "--out", tmp_path / "fit.yaml", out / "steady.csv")
    assert_ok(proc)
    assert "bulk undefined" in proc.stderr


def test_a_band_cycling_through_three_bin_sets_gives_the_mean_of_the_cycle():
    # found on a 60 deg tiny bed (the case failed: "did not settle in 50 iterations")
    phi = np.array([0.6, 0.2, 0.74, 0.88, 0.61, 0.42, 0.33, 0.67, 0.34, 0.6, 0.62, 0.87])
    y_mid = np.arange(12) + 0.5
    area = 4.4

    def step(h):  # the map by hand: A / mean phi over the bins centred in [0.2 h, 0.8 h]
        band = (y_mid >= 0.2 * h) & (y_mid <= 0.8 * h)
        return area / phi[band].mean()

    h, seen = 8.0, []
    while h not in seen:
        seen.append(h)
        h = step(h)
    cycle = seen[seen.index(h):]
    assert len(cycle) == 3
    got = bulk_height_series(phi[None, :], y_mid, area, np.array([8.0]))
    assert got.periods.tolist() == [3] and got.n_cycling == 1
    assert got.h_bulk[0] == pytest.approx(np.mean(cycle), rel=1e-14)


def test_a_slip_still_growing_linearly_is_not_determined(tmp_path):
    # measured v_slip (strip 0, centre y = 0.5) = slip + 0.1 = 0.02 t: no curvature at all
    case = synthetic_case(tmp_path / "case", slip=lambda t: 0.02 * t - 0.1)
    out = tmp_path / "an"
    proc = cli("case", case, "--out", out)
    assert_ok(proc)
    assert_clean_tables(out)
    steady = pd.read_csv(out / "steady.csv").iloc[0]
    assert steady["slip_fit_ok"] == 0
    assert "not determined" in steady["slip_fit_reason"], steady["slip_fit_reason"]
    for column in ("v_ss", "v_ss_err", "t_s", "t_s_err", "slip_scatter"):
        assert pd.isna(steady[column]), column  # an empty cell, not a made-up number
    assert ",," in (out / "steady.csv").read_text().splitlines()[1]
    text = "\n".join(summary_lines(steady))
    assert "not determined" in text and "nan" not in text
    # an older steady.csv that reported the linear growth as a fit is refused by the bridge
    old = pd.Series({"slip_fit_ok": 1, "v_ss": 2768.0, "t_s": 1e6, "v_ss_err": 5e5,
                     "t_s_err": 2e8})
    assert slip_problem(old, 300.0).startswith("not determined: t_s = 1e+06 beyond")
    fine = pd.Series({"slip_fit_ok": 1, "v_ss": 0.6, "t_s": 8.0, "v_ss_err": 0.01,
                      "t_s_err": 0.5})
    assert slip_problem(fine, 40.0) is None


# --------------------------------------------------------------------------------------
# 4. nothing silently wrong


@slow
def test_stress_true_without_stress_columns_is_an_error(tmp_path):
    case = synthetic_case(tmp_path / "case", columns=DUMP_COLUMNS[:8])  # no sxx syy sxy
    run = json.loads((case / "run.json").read_text())
    (case / "run.json").write_text(json.dumps({**run, "stress": True}))
    out = tmp_path / "an"
    assert_error(cli("case", case, "--out", out), "window_t10.lammpstrj",
                 "sxx, syy, sxy", "stress: true")
    assert not out.exists()
    # without the claim, kinetic-only stress is allowed and said so in layer.csv
    (case / "run.json").write_text(json.dumps({**run, "stress": False}))
    assert_ok(cli("case", case, "--out", out))
    assert (pd.read_csv(out / "layer.csv")["has_contact_stress"] == 0).all()


def test_a_dump_window_run_json_lists_must_be_there_and_only_those(tmp_path):
    case = synthetic_case(tmp_path / "case")
    window = case / "dumps" / "window_t30.lammpstrj"
    saved = window.read_bytes()
    window.unlink()
    assert_error(cli("case", case, "--out", tmp_path / "an"), "run.json", "t = 30",
                 "missing")
    window.write_bytes(saved)
    (case / "dumps" / "window_t50.lammpstrj").write_bytes(saved)
    assert_error(cli("case", case, "--out", tmp_path / "an"), "t = 50", "not listed")
    assert not (tmp_path / "an").exists()


def _corrupt_steady(folder: Path, good_steady: Path, good_layer: Path) -> dict[str, Path]:
    text = good_steady.read_text()
    header, row = text.splitlines()[:2]
    cells = row.split(",")
    i_bulk = header.split(",").index("I_bulk")
    files = {
        "truncated": text[: len(header) + 1 + len(row) // 2],
        "cut mid-line": text[:-3],
        "header-only": header + "\n",
        "empty": "",
        "wrong-column": good_layer.read_text(),
        "not a number": header + "\n" + ",".join(
            [*cells[:i_bulk], "abc", *cells[i_bulk + 1:]]) + "\n",
        "nan": header + "\n" + ",".join([*cells[:i_bulk], "nan", *cells[i_bulk + 1:]]) + "\n",
        "empty value": header + "\n" + ",".join([*cells[:i_bulk], "", *cells[i_bulk + 1:]])
        + "\n",
    }
    paths = {}
    for name, content in files.items():
        path = folder / f"steady_{name.replace(' ', '_')}.csv"
        path.write_text(content)
        paths[name] = path
    binary = folder / "steady_binary.csv"
    binary.write_bytes(bytes(range(256)) * 4)
    paths["binary"] = binary
    return paths


@pytest.mark.parametrize("kind", quick_first(["truncated", "cut mid-line", "header-only", "empty",
                                              "wrong-column", "not a number", "nan",
                                              "empty value", "binary"]))
def test_a_corrupt_steady_csv_given_to_fit_is_an_error_naming_it(good, tmp_path, kind):
    _, an = good
    bad = _corrupt_steady(tmp_path, an / "steady.csv", an / "layer.csv")[kind]
    out = tmp_path / "fit.yaml"
    assert_error(cli("fit", "--e-n", "0.5", "--out", out, an / "steady.csv", bad), bad.name)
    assert not out.exists()


@pytest.mark.parametrize("n_angles", quick_first([1, 2]))
def test_too_few_angles_still_write_a_fit_listing_every_law_not_fitted(good, tmp_path,
                                                                      n_angles):
    _, an = good
    row = pd.read_csv(an / "steady.csv")
    paths = []
    for k in range(n_angles):
        path = tmp_path / f"steady_{k}.csv"
        row.assign(theta_deg=20.0 + 4 * k, I_bulk=0.1 + 0.05 * k).to_csv(path, index=False)
        paths.append(path)
    out = tmp_path / "fit.yaml"
    proc = cli("fit", "--e-n", "0.5", "--out", out, *paths)
    assert_ok(proc)
    fit = yaml.safe_load(out.read_text())
    assert fit["rheology"] == {} and fit["uncertainty"] == {}
    assert fit["fit_info"]["not_fitted"] == list(LAWS)
    for law in LAWS:
        assert "fit needs more than" in fit["fit_info"][law]["skipped"], law
        assert f"{law} skipped" in proc.stderr
    # --strict makes it an error, and nothing is written
    strict = tmp_path / "strict.yaml"
    assert_error(cli("fit", "--e-n", "0.5", "--strict", "--out", strict, *paths),
                 "fit needs more than")
    assert not strict.exists()


# --------------------------------------------------------------------------------------
# 5. all or nothing


def test_case_tables_are_written_all_or_none(good, tmp_path):
    case, _ = good
    out = tmp_path / "an"
    out.mkdir()
    (out / "case.png").write_bytes(b"another declared output")
    (out / "steady.csv").mkdir()  # the last table cannot be written
    assert_error(cli("case", case, "--out", out), "steady.csv")
    assert sorted(p.name for p in out.iterdir()) == ["case.png", "steady.csv"]
    assert (out / "case.png").read_bytes() == b"another declared output"


def test_a_late_nan_leaves_every_earlier_table_unchanged(good, tmp_path):
    case, _ = good
    tables = analyse_case(case, CaseSettings(), progress=lambda _: None)
    out = tmp_path / "an"
    write_case(tables, out)
    (out / "chunk_check.csv").write_text("stale\n")  # from an earlier run with chunks.dat
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    tables.profiles["vx"] += 1.0  # new values in the first table ...
    tables.steady.loc[0, "mu_bulk"] = np.nan  # ... and a NaN in the last (bulk defined)
    with pytest.raises(NonFiniteOutputError, match="steady.csv.*mu_bulk"):
        write_case(tables, out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    tables.steady.loc[0, "mu_bulk"] = 0.3
    write_case(tables, out)
    assert not (out / "chunk_check.csv").exists()  # the stale table goes with the new ones
    no_hidden_files(out)


HOLD = """
import sys, time
from chuteflow.atomic_io import atomic_directory
with atomic_directory(sys.argv[1]) as tmp:
    (tmp / "half.txt").write_text("half")
    print(tmp, flush=True)
    time.sleep(120)
"""


def _holder(target: Path) -> tuple[subprocess.Popen, Path]:
    """A run building ``target`` in atomic_directory, stopped half-way (sleeping)."""
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(target)], stdout=subprocess.PIPE,
                            text=True)
    return proc, Path(proc.stdout.readline().strip())


def _kill(proc: subprocess.Popen) -> None:
    os.kill(proc.pid, signal.SIGKILL)  # as kill -9: no cleanup runs
    proc.wait()
    proc.stdout.close()


def test_a_killed_runs_partial_folder_is_removed_by_the_next_run(tmp_path):
    target = tmp_path / "theta20"
    live, live_partial = _holder(target)  # a run in progress: its folder must stay
    try:
        killed, partial = _holder(target)
        _kill(killed)
        assert partial.is_dir() and partial.name.endswith(".partial")
        old_style = tmp_path / ".theta20.abcd1234.partial"  # from the version without locks
        old_style.mkdir()
        with atomic_directory(target) as tmp:
            (tmp / "done.txt").write_text("done")
        assert not partial.exists() and not old_style.exists()
        assert live_partial.is_dir() and (live_partial / "half.txt").is_file()
    finally:
        _kill(live)
    assert (target / "done.txt").read_text() == "done"
    with atomic_directory(target) as tmp:  # the one killed last goes too
        (tmp / "done.txt").write_text("again")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["theta20"]


def test_a_failed_figure_leaves_no_temporary_file(tmp_path):
    out = tmp_path / "fig.png"
    out.write_bytes(b"earlier figure")

    class Broken(Exception):
        pass

    def explode(*_args, **_kwargs):
        raise Broken("renderer died")

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])[0].draw = explode
    with pytest.raises(Broken):
        save_figure(fig, out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]
    assert out.read_bytes() == b"earlier figure"


SLOW_FIGURE = """
import sys, time
from analysis.plots import plt
from chuteflow.figure_io import save_figure
fig, ax = plt.subplots()
line = ax.plot([0, 1], [0, 1])[0]
def slow(renderer):
    print("drawing", flush=True)
    time.sleep(120)
line.draw = slow
save_figure(fig, sys.argv[1])
"""


def test_a_figure_killed_while_rendering_leaves_no_temporary_file(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", SLOW_FIGURE, str(tmp_path / "fig.png")],
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "drawing"
    _kill(proc)
    assert list(tmp_path.iterdir()) == []  # the PNG is rendered in memory, not in a temp file


# --------------------------------------------------------------------------------------
# 6. every CLI error is a message, exit 2, no traceback


@pytest.fixture(scope="module")
def bad_inputs(tmp_path_factory, good):
    root = tmp_path_factory.mktemp("bad")
    case, an = good
    files = {"binary": bytes(range(256)) * 4, "list": b"[1, 2]\n",
             "malformed": b"rheology: {mk: [1,\n"}
    for name, data in files.items():
        (root / f"{name}.yaml").write_bytes(data)
    for name, text in (("notjson", "{theta: 20"), ("notmapping", "[20, 0.5]"),
                       ("nokeys", '{"e_n": 0.5}')):
        folder = root / name
        folder.mkdir()
        (folder / "run.json").write_text(text)
    (root / "afile").write_text("x")
    return root, case, an


def _unwritable_folder(tmp_path: Path) -> Path:
    """A folder this user cannot create files in (a read-only sysfs folder when root)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    for candidate in (folder, Path("/sys")):
        try:
            (candidate / ".probe").write_text("x")
            (candidate / ".probe").unlink()
        except OSError:
            return candidate
    pytest.skip("no unwritable folder available")


CASES = {
    "run.json not JSON": (lambda r, c, a: ["case", r / "notjson", "--out", r / "o"],
                          ["notjson/run.json", "not valid JSON"]),
    "run.json not a mapping": (lambda r, c, a: ["case", r / "notmapping", "--out", r / "o"],
                               ["notmapping/run.json", "mapping"]),
    "run.json lacks theta": (lambda r, c, a: ["case", r / "nokeys", "--out", r / "o"],
                             ["nokeys/run.json", "theta"]),
    "missing case folder": (lambda r, c, a: ["case", r / "nothere", "--out", r / "o"],
                            ["not found", "nothere"]),
    "case --e-n out of range": (lambda r, c, a: ["case", c, "--out", r / "o", "--e-n", "3"],
                                ["e_n must be in (0, 1]"]),
    "case --steady-alpha nan": (lambda r, c, a: ["case", c, "--out", r / "o",
                                                 "--steady-alpha", "nan"], ["--steady-alpha"]),
    "case --rho-p inf": (lambda r, c, a: ["case", c, "--out", r / "o", "--rho-p", "inf"],
                         ["rho_p"]),
    "case output under a file": (lambda r, c, a: ["case", c, "--out", r / "afile" / "out"],
                                 ["afile", "is a file, not a folder"]),
    "fit --e-n not a number": (lambda r, c, a: ["fit", "--e-n", "half", "--out", r / "f.yaml",
                                                a / "steady.csv"], ["--e-n", "half"]),
    "fit --e-n nan": (lambda r, c, a: ["fit", "--e-n", "nan", "--out", r / "f.yaml",
                                       a / "steady.csv"], ["--e-n"]),
    "fit output under a file": (lambda r, c, a: ["fit", "--e-n", "0.5", "--out",
                                                  r / "afile" / "f.yaml", a / "steady.csv"],
                                ["afile"]),
    **{f"figure --fit {kind}": (
        lambda r, c, a, kind=kind: ["figure", "rheology", "--e-n", "0.5", "--fit",
                                    r / f"{kind}.yaml", "--out", r / "x.png",
                                    a / "steady.csv"], [f"{kind}.yaml", why])
       for kind, why in (("binary", "not a text file"), ("list", "mapping"),
                         ("malformed", "malformed YAML"))},
    **{f"scene --fit {kind}": (
        lambda r, c, a, kind=kind: ["scene", "--template", TEMPLATE, "--dem-case", c,
                                    "--analysis", a, "--fit", r / f"{kind}.yaml", "--out",
                                    r / "s.yaml"], [f"{kind}.yaml", why])
       for kind, why in (("binary", "not a text file"), ("list", "mapping"),
                         ("malformed", "malformed YAML"))},
    "scene --template malformed": (
        lambda r, c, a: ["scene", "--template", r / "malformed.yaml", "--dem-case", c,
                         "--analysis", a, "--fit", "paper", "--out", r / "s.yaml"],
        ["malformed.yaml", "not valid YAML"]),
    "figure case of a missing folder": (
        lambda r, c, a: ["figure", "case", r / "nothere", "--out", r / "x.png"], ["nothere"]),
}


@pytest.mark.parametrize("name", quick_first(CASES))
def test_every_cli_error_is_a_message_and_exit_2(bad_inputs, name):
    root, case, an = bad_inputs
    build, needles = CASES[name]
    args = build(root, case, an)
    module = "compare" if args[0] == "scene" else "analysis"  # the DEM-vs-continuum step
    assert_error(cli(*args, module=module), *needles)


@pytest.mark.parametrize("command", quick_first(["case", "fit", "figure"]))
def test_an_unwritable_output_folder_is_named_as_given(good, tmp_path, command):
    case, an = good
    folder = _unwritable_folder(tmp_path)
    args = {"case": ["case", case, "--out", folder / "an"],
            "fit": ["fit", "--e-n", "0.5", "--out", folder / "fit.yaml", an / "steady.csv"],
            "figure": ["figure", "case", an, "--out", folder / "case.png"]}[command]
    last = assert_error(cli(*args), str(folder))
    assert "/." not in last.replace(str(folder), "")  # no hidden temporary name
