"""Scene validation (every bad input named, before any work), parameter files, and the CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from continuum.__main__ import main
from continuum.parameters import PAPER_VALUES
from continuum.scene import SceneError, check_scene, load_scene

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "config" / "scenes"

BASE = {"angle": 28, "e_n": 0.5, "effects": {"rheology": "mk"},
        "numerics": {"t_final": 100, "report_times": [10, 100]}}


def with_(**changes):
    raw = json.loads(json.dumps(BASE))
    for key, value in changes.items():
        node = raw
        parts = key.split("__")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return raw


@pytest.mark.parametrize(
    "changes, words",
    [
        (dict(angle=0), ["angle", "(0, 90)"]),
        (dict(angle=95), ["angle", "(0, 90)"]),
        (dict(angle="steep"), ["angle", "number"]),
        (dict(e_n=0.3), ["e_n = 0.3", "tabulated e_n", "0.1, 0.5"]),
        (dict(e_n=1.5), ["e_n", "(0, 1]"]),
        (dict(effects__rheology="bingham"), ["effects.rheology", "linear, jfp, mk"]),
        (dict(effects__viscosity=True), ["effects.viscosity", "unknown effect"]),
        (dict(effects__n1="yes"), ["effects.n1", "true or false"]),
        (dict(effects__slip="sticky"), ["effects.slip", "exponential"]),
        (dict(effects__slip={"exponential": {"v_ss": 3}}), ["effects.slip.exponential.t_s",
                                                              "missing"]),
        (dict(effects__slip={"exponential": {"v_ss": 3, "t_s": -1}}), ["t_s", "> 0"]),
        (dict(effects__dilatancy=False), ["effects.dilation", "dilatancy"]),
        (dict(numerics__elements=0), ["numerics.elements", ">= 1"]),
        (dict(numerics__elements=2.5), ["numerics.elements", "integer"]),
        (dict(numerics__rtol=0), ["numerics.rtol", "> 0"]),
        (dict(numerics__atol=-1e-6), ["numerics.atol", "> 0"]),
        (dict(numerics__dt_initial=1e-150), ["numerics.dt_initial", ">= 1e-12"]),
        (dict(numerics__report_times=[10, 200]), ["report_times", "200", "t_final = 100"]),
        (dict(numerics__cfl=0.5), ["numerics.cfl", "unknown numerics key"]),
        (dict(bed__h_min=-3), ["bed.h_min", "> 0"]),
        (dict(colour="red"), ["colour", "unknown scene key"]),
        (dict(parameters="/nonexistent/fit.yaml"), ["parameters", "not found"]),
    ],
)
def test_bad_input_names_the_key_and_the_allowed_range(changes, words):
    with pytest.raises(SceneError) as err:
        load_scene(with_(**changes))
    for word in words:
        assert word in str(err.value), (word, str(err.value))


def test_missing_parameter_in_a_fitted_file_is_named(tmp_path):
    table = yaml.safe_load(PAPER_VALUES.read_text())
    del table["rheology"]["mk"]["0.5"]["c2"]
    path = tmp_path / "fit.yaml"
    path.write_text(yaml.safe_dump(table))
    with pytest.raises(SceneError, match=r"lacks parameter 'c2'"):
        load_scene(with_(parameters=str(path)))


def test_fitted_file_in_the_same_schema_serves_a_new_e_n(tmp_path):
    table = yaml.safe_load(PAPER_VALUES.read_text())
    rh = table["rheology"]
    for law in ("mk", "dilatancy", "normal_stress_difference"):
        rh[law]["0.3"] = dict(rh[law]["0.5"])
    rh["mk"]["0.3"]["c1"] = 0.7
    path = tmp_path / "fit.yaml"
    path.write_text(yaml.safe_dump(table))
    sc = load_scene(with_(parameters=str(path), e_n=0.3))
    assert sc.mu_params["c1"] == 0.7 and sc.parameters == str(path)


def test_overrides_and_templates():
    sc = load_scene(SCENES / "mk_n1.yaml", ["angle=40", "e_n=0.1", "numerics.elements=30",
                                            "effects.slip={exponential: {v_ss: 2, t_s: 9}}"])
    assert (sc.angle, sc.e_n, sc.numerics["elements"]) == (40.0, 0.1, 30)
    assert sc.slip.kind == "exponential" and sc.slip.t_s == 9
    with pytest.raises(SceneError, match="key=value"):
        load_scene(SCENES / "mk_n1.yaml", ["angle"])
    for path in sorted(SCENES.glob("*.yaml")):
        load_scene(path)  # every template is valid


@pytest.mark.parametrize("rtol, given, expected", [
    (1e-4, None, 1e-5), (1e-5, None, 1e-5), (1e-7, None, 1e-7), (1e-7, 1e-5, 1e-5)])
def test_steady_stop_is_never_coarser_than_the_steps_unless_set(rtol, given, expected):
    overrides = [f"numerics.rtol={rtol}"] + ([f"numerics.steady_tol={given}"] if given else [])
    sc = load_scene(SCENES / "mk_n1.yaml", overrides)
    assert sc.numerics["steady_tol"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("overrides", [["numerics.elemnts=30"], ["angle=95"], ["e_n=1.5"],
                                       ["numerics.t_final=100"], ["effects.slip=sticky"],
                                       ["bed.phi=2"], ["numerics=5"], ["angle=[1"]])
def test_check_scene_refuses_what_load_scene_refuses(overrides):
    """The workflow's config check: same error as the run would give, before any job."""
    with pytest.raises(SceneError) as checked:
        check_scene(SCENES / "mk_n1.yaml", overrides)
    with pytest.raises(SceneError) as loaded:
        load_scene(SCENES / "mk_n1.yaml", overrides)
    assert str(checked.value) == str(loaded.value)


def test_check_scene_does_not_read_the_parameter_source(tmp_path):
    """A fit file the workflow has not made yet, at an e_n the paper does not tabulate."""
    later = tmp_path / "fits" / "rheology_en0.3.yaml"
    check_scene(SCENES / "mk_n1.yaml", [f"parameters={later}", "e_n=0.3", "numerics.elements=30"])
    with pytest.raises(SceneError, match="not found"):
        load_scene(SCENES / "mk_n1.yaml", [f"parameters={later}", "e_n=0.3"])


def test_cli_run_writes_the_csvs_and_summary(tmp_path):
    out = tmp_path / "run"
    code = main(["run", str(SCENES / "mk_n1.yaml"), "--out", str(out), "--set", "angle=30",
                 "--set", "bed.h_min=10", "--set", "numerics.elements=20",
                 "--set", "numerics.report_times=[10, 100, 3000]",
                 "--set", "outputs.progress=false"])
    assert code == 0
    ts = pd.read_csv(out / "timeseries.csv")
    assert list(ts.columns) == ["t", "h", "v_avg", "v_surface", "v_slip", "I_bulk", "phi_bulk",
                                "steps", "newton_iterations"]
    assert list(ts["t"]) == [10, 100, 3000]
    prof = pd.read_csv(out / "profiles.csv")
    assert list(prof.columns) == ["t", "y", "v", "gdot", "I", "phi", "tau", "P", "eta"]
    assert len(prof) == 3 * 20 and prof.notna().all().all()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steady_reached"] is True
    assert summary["errors_vs_exact_steady"]["v_avg"] < 2e-3
    assert summary["max_relative_mass_error"] < 1e-12
    assert summary["well_posedness"]["flagged"] is False


def test_cli_steady_prints_the_exact_state_and_bad_input_fails_cleanly(tmp_path, capsys):
    assert main(["steady", str(SCENES / "mk_n1.yaml"), "--set", "angle=36"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["steady_state"]["I"] == pytest.approx(0.996, abs=0.01)
    proc = subprocess.run(
        [sys.executable, "-m", "continuum", "run", str(SCENES / "jfp.yaml"), "--out",
         str(tmp_path / "bad"), "--set", "angle=120"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "angle = 120 deg: must be in (0, 90)" in proc.stderr
    assert not (tmp_path / "bad").exists()


def test_cli_figure_draws_a_png_from_run_folders_or_their_files(tmp_path):
    runs = []
    for angle in (24, 30):
        out = tmp_path / f"theta{angle}"
        assert main(["run", str(SCENES / "jfp.yaml"), "--out", str(out), "--set",
                     f"angle={angle}", "--set", "bed.h_min=8", "--set", "numerics.elements=10",
                     "--set", "outputs.progress=false"]) == 0
        runs.append(out)
    png = tmp_path / "fig" / "jfp.png"
    assert main(["figure", str(runs[0] / "timeseries.csv"), str(runs[1]), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
