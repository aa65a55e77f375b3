"""Faults of ``python -m continuum``, each class through the real CLI.

* steep angles (60 to 89.9 deg, every scene template): a verdict and finite, sane results;
* a bad scene file, a bad parameter file (unreadable, or a law outside its domain), a bad
  ``--set``: one line naming the file and key, exit 2, no traceback, no output, no work;
* an output the CLI cannot write: named as the user gave it, never a hidden temporary path;
* a garbage run folder given to ``figure``: the file named, no PNG; the PNG written through a
  unique temporary file (no clash between runs, nothing left on failure);
* a solver that cannot finish (max_steps): a message, exit 2, no output.
"""

from __future__ import annotations

import copy
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from tiers import quick_first

from chuteflow.atomic_io import write_bytes_atomic
from continuum.parameters import PAPER_VALUES
from continuum.references import exact_steady
from continuum.scene import load_scene

pytestmark = pytest.mark.timeout(300)

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "config" / "scenes"
TEMPLATES = sorted(p.stem for p in SCENES.glob("*.yaml"))
SHORT = ["--set", "numerics.t_final=200", "--set", "numerics.report_times=[1, 5, 20, 50, 100, 200]",
         "--set", "outputs.progress=false"]
PNG = b"\x89PNG\r\n\x1a\n"


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "continuum", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd or ROOT, timeout=240)


def assert_clean_error(proc: subprocess.CompletedProcess, *words: str) -> str:
    """Exit 2, one 'error:' line on stderr naming every word, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


# ----------------------------------------------------------------------------- steep angles

STEEP = [(name, angle, 0.5, None) for name in TEMPLATES for angle in (60, 70, 80, 89.9)]
STEEP += [("mk_n1", 89.9, 0.1, None), ("mk_no_n1", 89.9, 0.1, None),
          ("mk_n1", 80, 0.5, "{exponential: {v_ss: 20, t_s: 100}}"),
          ("jfp", 80, 0.5, "{exponential: {v_ss: 20, t_s: 100}}")]
VERDICTS = {"steady state reached", "no steady state", "not steady by t_final",
            "model limit before the steady state"}


#: the quick tier: JFP beyond mu_m, MK without N1 (mu < 0 at the free surface), at 89.9 deg
QUICK_STEEP = [("jfp", 89.9, 0.5, None), ("mk_no_n1", 89.9, 0.5, None)]


@pytest.mark.parametrize("name, angle, e_n, slip", quick_first(
    [pytest.param(*case, id=f"{case[0]}-{case[1]}-en{case[2]}" + ("-slip" if case[3] else ""))
     for case in QUICK_STEEP + [c for c in STEEP if c not in QUICK_STEEP]], quick=2))
def test_steep_angles_end_with_a_verdict_and_write_finite_sane_results(tmp_path, name, angle,
                                                                        e_n, slip):
    sets = [f"angle={angle}", f"e_n={e_n}"] + ([f"effects.slip={slip}"] if slip else [])
    out = tmp_path / "run"
    proc = cli("run", SCENES / f"{name}.yaml", "--out", out,
               *[x for s in sets for x in ("--set", s)], *SHORT)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and "collapsed" not in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    scene = load_scene(SCENES / f"{name}.yaml", sets + SHORT[1::2])
    exact, reason = exact_steady(scene)
    assert summary["verdict"] in VERDICTS
    assert summary["exact_steady_reason"] == reason
    if exact is None:
        assert summary["verdict"] == "no steady state" and reason != "exists"
    for csv in ("timeseries.csv", "profiles.csv"):
        text = (out / csv).read_text()
        assert "nan" not in text.lower() and "inf" not in text.lower(), csv
    ts = pd.read_csv(out / "timeseries.csv")
    prof = pd.read_csv(out / "profiles.csv")
    assert np.isfinite(ts.to_numpy(dtype=float)).all() and np.isfinite(prof.to_numpy()).all()
    t, v_avg = ts["t"].to_numpy(), ts["v_avg"].to_numpy()
    assert t[-1] == pytest.approx(summary["t_end"]) and np.all(np.diff(t) > 0)
    # from rest on a steep chute the layer only speeds up, never faster than free fall
    assert np.all(np.diff(v_avg) > 0) and v_avg[0] > 0
    if not slip:
        assert np.all(v_avg <= math.sin(math.radians(angle)) * t * (1 + 1e-3))
    # a solids fraction in (0, phi_max], a positive height, everywhere it was written
    assert prof["phi"].min() > 0 and prof["phi"].max() <= scene.phi_max + 1e-12
    assert ts["h"].min() > 0 and (prof["y"] >= 0).all()
    limit = summary["model_limit"]
    if summary["stop"] == "model limit":
        assert summary["t_end"] < 200 and limit["t"] == summary["t_end"]
        assert limit["kind"] in ("solids fraction", "mass constraint")
        assert "stopped at the model's limit" in proc.stderr
        if limit["kind"] == "solids fraction":
            assert prof[prof["t"] == t[-1]]["phi"].min() <= 1e-3 * scene.phi_max
        else:
            assert not scene.dilation
    else:
        assert limit is None
        assert summary["t_end"] == 200 or summary["stop"] == "steady state"


# ----------------------------------------------------------------------------- bad scene files


def _bad_files(folder: Path) -> dict[str, Path]:
    files = {
        "binary": b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe garbage",
        "nul": b"angle: 30\x00\n",
        "yaml_list": b"- angle: 30\n- e_n: 0.5\n",
        "malformed": b"angle: [30\ne_n: 0.5\n",
        "tab": b"angle: 30\n\te_n: 0.5\n",
        "scalar": b"just text\n",
    }
    out = {}
    for key, data in files.items():
        path = folder / f"{key}.yaml"
        path.write_bytes(data)
        out[key] = path
    (folder / "a_folder.yaml").mkdir()
    out["a_folder"] = folder / "a_folder.yaml"
    out["missing"] = folder / "missing.yaml"
    return out


BAD_FILE_WORDS = {"binary": "not UTF-8", "nul": "binary", "yaml_list": "mapping",
                  "malformed": "not valid YAML at line", "tab": "not valid YAML at line 2",
                  "scalar": "mapping", "a_folder": "folder", "missing": "not found"}


@pytest.mark.parametrize("command", ["run", "steady"])
@pytest.mark.parametrize("kind", quick_first(sorted(BAD_FILE_WORDS)))
def test_bad_scene_file_is_one_line_naming_the_file(tmp_path, command, kind):
    path = _bad_files(tmp_path)[kind]
    out = tmp_path / "out"
    args = ["--out", out] if command == "run" else []
    proc = cli(command, path, *args)
    assert_clean_error(proc, "scene file", str(path), BAD_FILE_WORDS[kind])
    assert not out.exists()


# ----------------------------------------------------------------------------- parameter files


def _table_with(change) -> dict:
    table = copy.deepcopy(yaml.safe_load(PAPER_VALUES.read_text()))
    change(table["rheology"])
    return table


def _set(law, key, value, e_n="0.5"):
    def change(rh):
        rh[law][e_n][key] = value
    return change


# (scene, how the table is broken, words the message must hold)
DOMAIN_CASES = {
    "jfp_I0_negative": ("jfp", _set("jfp", "I0", -0.2), ['rheology.jfp."0.5".I0', "I0 > 0"]),
    "jfp_mu_m_below_mu_s": ("jfp", _set("jfp", "mu_m", 0.1),
                            ['rheology.jfp."0.5".mu_m', "mu_m > mu_s"]),
    "jfp_mu_s_negative": ("jfp", _set("jfp", "mu_s", -0.1), ["jfp", "mu_s >= 0"]),
    "phi_max_negative": ("jfp", _set("dilatancy", "phi_max", -0.82),
                         ['rheology.dilatancy."0.5".phi_max', "0 < phi_max <= 1"]),
    "phi_max_above_one": ("mk_n1", _set("dilatancy", "phi_max", 1.2), ["phi_max", "<= 1"]),
    "alpha_zero": ("mk_n1", _set("dilatancy", "alpha", 0), ["dilatancy", "alpha > 0"]),
    "a_negative": ("mk_n1", _set("dilatancy", "a", -0.3), ["dilatancy", "a >= 0"]),
    "mk_I0_zero": ("mk_n1", _set("mk", "I0", 0), ['rheology.mk."0.5".I0', "I0 > 0"]),
    "mk_c1_negative": ("mk_n1", _set("mk", "c1", -0.5), ["rheology.mk", "c1 > 0"]),
    "linear_b_zero": ("linear", _set("linear", "b", 0), ["rheology.linear", "b > 0"]),
    "n1_K_two": ("mk_n1", _set("normal_stress_difference", "K", 2.5),
                 ["normal_stress_difference", "K must be < 2"]),
    "n1_A_negative": ("mk_n1", _set("normal_stress_difference", "A", -1.0),
                      ["normal_stress_difference", "A > 0"]),
    "n1_no_continuous_switch": ("mk_n1", _set("normal_stress_difference", "C", -0.01),
                                ["normal_stress_difference", "n1_continuous", "never equals K"]),
    "text_value": ("jfp", _set("jfp", "I0", "abc"), ["rheology.jfp", "I0 = 'abc'", "number"]),
    "bool_value": ("jfp", _set("jfp", "I0", True), ["I0 = True", "number"]),
    "nan_value": ("jfp", _set("jfp", "I0", float("nan")), ["I0", "finite"]),
    "row_a_list": ("jfp", lambda rh: rh["jfp"].__setitem__("0.5", [0.2, 0.7]),
                   ['rheology.jfp."0.5"', "mapping"]),
    "law_a_list": ("jfp", lambda rh: rh.__setitem__("jfp", [1, 2]), ["rheology.jfp", "mapping"]),
    "missing_key": ("jfp", lambda rh: rh["jfp"]["0.5"].pop("mu_m"), ["lacks parameter 'mu_m'"]),
}


@pytest.mark.parametrize("case", quick_first(sorted(DOMAIN_CASES)))
def test_parameter_outside_the_laws_domain_is_named_with_file_and_key_at_load(tmp_path, case):
    scene, change, words = DOMAIN_CASES[case]
    path = tmp_path / "fit.yaml"
    path.write_text(yaml.safe_dump(_table_with(change)))
    out = tmp_path / "out"
    # outputs.progress stays on: a solve would print progress lines before any mid-solve error
    proc = cli("run", SCENES / f"{scene}.yaml", "--out", out, "--set", f"parameters={path}")
    assert_clean_error(proc, str(path), *words)
    assert not out.exists()


@pytest.mark.parametrize("kind", quick_first(
    ["binary", "nul", "yaml_list", "malformed", "scalar", "missing"]))
def test_unreadable_parameter_file_is_one_line_naming_it(tmp_path, kind):
    path = _bad_files(tmp_path)[kind]
    proc = cli("steady", SCENES / "jfp.yaml", "--set", f"parameters={path}")
    assert_clean_error(proc, str(path), BAD_FILE_WORDS[kind])


def test_parameter_file_without_a_rheology_mapping(tmp_path):
    path = tmp_path / "fit.yaml"
    path.write_text("rheology: [1, 2]\n")
    assert_clean_error(cli("steady", SCENES / "jfp.yaml", "--set", f"parameters={path}"),
                       str(path), "rheology:")


# ----------------------------------------------------------------------------- --set


SET_CASES = {
    "unknown_top": (["colour=red"], ["colour", "unknown scene key"]),
    "unknown_numerics": (["numerics.cfl=0.5"], ["numerics.cfl", "unknown numerics key"]),
    "unknown_effect": (["effects.viscosity=true"], ["effects.viscosity", "unknown effect"]),
    "unknown_bed": (["bed.width=3"], ["bed.width", "unknown bed key"]),
    "unknown_output": (["outputs.movie=true"], ["outputs.movie", "unknown output key"]),
    "not_a_number": (["angle=steep"], ["angle", "expected a number"]),
    "angle_out_of_range": (["angle=120"], ["angle = 120", "(0, 90)"]),
    "e_n_out_of_range": (["e_n=2"], ["e_n = 2", "(0, 1]"]),
    "nan": (["numerics.t_final=.nan"], ["numerics.t_final", "finite"]),
    "bad_yaml_value": (["angle=[30"], ["--set angle", "not valid YAML"]),
    "no_equals": (["angle"], ["--set 'angle'", "key=value"]),
    "section_not_mapping": (["numerics=5"], ["numerics", "mapping"]),
    "bed_not_mapping": (["bed=3"], ["bed", "mapping"]),
    "into_a_number": (["angle.x=1"], ["--set angle.x", "not a mapping"]),
    "report_times_text": (["numerics.report_times=soon"], ["numerics.report_times", "list"]),
    "report_times_empty": (["numerics.report_times=[]"], ["numerics.report_times", "empty"]),
    "report_after_t_final": (["numerics.t_final=100"], ["report_times", "t_final = 100"]),
    "elements_text": (["numerics.elements=many"], ["numerics.elements", "integer"]),
    "slip_not_mapping": (["effects.slip={exponential: 5}"], ["effects.slip.exponential",
                                                              "mapping"]),
    "rheology_unknown": (["effects.rheology=bingham"], ["effects.rheology", "linear, jfp, mk"]),
    "e_n_not_tabulated": (["e_n=0.3"], ["e_n = 0.3", "tabulated e_n"]),
    "parameters_not_text": (["parameters=[1]"], ["parameters", "path"]),
    "name_with_slash": (["name=a/b"], ["name", "'/'"]),
}


@pytest.mark.parametrize("case", quick_first(sorted(SET_CASES)))
def test_bad_set_names_the_key(tmp_path, case):
    sets, words = SET_CASES[case]
    out = tmp_path / "out"
    proc = cli("run", SCENES / "mk_n1.yaml", "--out", out, *[x for s in sets for x in ("--set", s)])
    assert_clean_error(proc, *words)
    assert not out.exists()


# ----------------------------------------------------------------------------- unwritable output


def _unwritable(tmp_path: Path, kind: str) -> tuple[Path, str]:
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder\n")
    if kind == "under_a_file":
        return a_file / "run", f"'{a_file}' is a file, not a folder"
    if kind == "is_a_file":
        return a_file, "exists and is not a folder"
    if kind == "read_only":
        if os.geteuid() == 0:
            pytest.skip("root writes into read-only folders")
        folder = tmp_path / "ro"
        folder.mkdir()
        folder.chmod(0o555)
        return folder / "run", "Permission denied"
    return Path("/proc/no_such_process/run"), "cannot write"


@pytest.mark.parametrize("kind", quick_first(["under_a_file", "is_a_file", "read_only", "proc"]))
def test_unwritable_output_folder_is_named_as_given_before_any_work(tmp_path, kind):
    out, words = _unwritable(tmp_path, kind)
    proc = cli("run", SCENES / "jfp.yaml", "--out", out, "--set", "numerics.max_steps=1")
    line = assert_clean_error(proc, f"--out {out}", words)
    assert ".partial" not in line and "max_steps" not in line  # before the solve


# ----------------------------------------------------------------------------- figure


@pytest.fixture(scope="module")
def good_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("runs") / "jfp24"
    proc = cli("run", SCENES / "jfp.yaml", "--out", out, "--set", "bed.h_min=8",
               "--set", "numerics.elements=10", "--set", "outputs.progress=false")
    assert proc.returncode == 0, proc.stderr
    return out


def _cut(text: str, n: int) -> str:
    return text[:n]


FIGURE_CASES = {
    "summary_not_json": ("summary.json", lambda s: "{garbage", ["not valid JSON"]),
    "summary_a_list": ("summary.json", lambda s: "[1, 2]\n", ["JSON object"]),
    "summary_no_angle": ("summary.json", lambda s: '{"scene": "x", "e_n": 0.5}\n', ["'angle'"]),
    "summary_bad_exact": ("summary.json",
                          lambda s: json.dumps({**json.loads(s),
                                                "exact_steady_state": {"I": "x"}}),
                          ["exact_steady_state.I"]),
    "summary_binary": ("summary.json", b"\xff\xfe\x00garbage", ["not UTF-8"]),
    "series_cut_mid_row": ("timeseries.csv", lambda s: _cut(s, len(s) - 7), ["ends mid-row"]),
    "series_short_row": ("timeseries.csv",
                         lambda s: "\n".join(s.splitlines()[:2]) + "\n5.0,25.4,3.2\n",
                         ["row 2", "not a finite number"]),
    "series_text_cell": ("timeseries.csv", lambda s: s.replace(s.splitlines()[1].split(",")[2],
                                                               "abc", 1), ["not a finite"]),
    "series_header_only": ("timeseries.csv", lambda s: s.splitlines()[0] + "\n",
                           ["header only"]),
    "series_no_column": ("timeseries.csv", lambda s: s.replace("v_avg", "vavg", 1),
                         ["lacks column(s) v_avg"]),
    "series_binary": ("timeseries.csv", b"\x00\x01\xff\xfe" * 40, ["not UTF-8"]),
    "series_empty": ("timeseries.csv", lambda s: "", ["empty file"]),
    "series_missing": ("timeseries.csv", None, ["not found"]),
    "profiles_cut": ("profiles.csv", lambda s: _cut(s, 1000), ["ends mid-row"]),
}


@pytest.mark.parametrize("case", quick_first(sorted(FIGURE_CASES)))
def test_figure_of_a_garbage_run_names_the_file_and_writes_no_png(tmp_path, good_run, case):
    name, change, words = FIGURE_CASES[case]
    run = tmp_path / "run"
    run.mkdir()
    for f in good_run.iterdir():
        (run / f.name).write_bytes(f.read_bytes())
    target = run / name
    if change is None:
        target.unlink()
    elif isinstance(change, bytes):
        target.write_bytes(change)
    else:
        target.write_text(change(target.read_text()))
    figs = tmp_path / "figs"
    proc = cli("figure", good_run, run, "--out", figs / "fig.png")
    assert_clean_error(proc, str(target), *words)
    assert not (figs / "fig.png").exists()
    assert not figs.exists() or not list(figs.iterdir())  # no temporary file either


def test_figure_of_a_missing_run_folder_and_an_unwritable_png(tmp_path, good_run):
    assert_clean_error(cli("figure", tmp_path / "nowhere", "--out", tmp_path / "f.png"),
                       "run folder", "nowhere", "not found")
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    assert_clean_error(cli("figure", good_run, "--out", a_file / "f.png"),
                       f"--out {a_file / 'f.png'}", "is a file, not a folder")
    assert_clean_error(cli("figure", good_run, "--out", tmp_path),
                       f"--out {tmp_path}", "not a file")


def test_figure_writes_through_a_unique_temporary_file(tmp_path, good_run):
    """Another writer's temporary file (the old fixed name '.fig.png.tmp') is not touched; of
    two figures started at once into one path, one lands and the other, if they overlap, is
    refused (the output is held by the first); no temporary or lock file is left."""
    figs = tmp_path / "figs"
    figs.mkdir()
    other = figs / ".fig.png.tmp"
    other.write_bytes(b"another run's half-written figure")
    procs = [subprocess.Popen([sys.executable, "-m", "continuum", "figure", str(good_run),
                               "--out", str(figs / "fig.png")], stderr=subprocess.PIPE)
             for _ in range(2)]
    codes = []
    for proc in procs:
        _, err = proc.communicate(timeout=240)
        assert proc.returncode == 0 or (
            proc.returncode == 2 and b"another run is writing it now" in err), err
        codes.append(proc.returncode)
    assert 0 in codes
    assert (figs / "fig.png").read_bytes()[:8] == PNG
    assert other.read_bytes() == b"another run's half-written figure"
    assert sorted(p.name for p in figs.iterdir()) == [".fig.png.tmp", "fig.png"]


def test_failed_png_write_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(PNG + b"old figure")
    with pytest.raises(TypeError):
        write_bytes_atomic(target, object())  # not bytes: fails before the file is replaced
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]
    assert target.read_bytes() == PNG + b"old figure"


# ----------------------------------------------------------------------------- solver failure


def test_solver_that_cannot_finish_is_a_message_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    proc = cli("run", SCENES / "jfp.yaml", "--out", out, "--set", "numerics.max_steps=5",
               "--set", "outputs.progress=false")
    assert_clean_error(proc, "numerics.max_steps = 5 reached at t =")
    assert not out.exists() and list(tmp_path.iterdir()) == []
