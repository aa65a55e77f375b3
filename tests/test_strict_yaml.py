"""Every YAML the project reads is read strictly (chuteflow.yaml_text.strict_load): a key given
twice in one mapping is an error naming the key and both lines, in the config (tests of the
workflow), scenes, parameter files, fit files, settings files and ``--set`` values."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from analysis.fit_files import read_fit
from chuteflow.readers import read_yaml_checked
from chuteflow.yaml_text import DuplicateKeyError, settings_block, strict_load, yaml_problem
from continuum.parameters import ParameterError, load_parameters
from continuum.scene import SceneError, load_scene, parse_override

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(("text", "line", "key", "first"), [
    ("a: 1\nb: 2\na: 3\n", 3, "a", 1),
    ("dem:\n  t_final: 12\n  seed: 1\n  t_final: 18\n", 4, "t_final", 2),
    ("runs:\n  - {scene: x, angles: [1], scene: y}\n", 2, "scene", 2),
    ("1: a\n1.0: b\n", 2, 1.0, 1),  # equal as YAML values, not as text
])
def test_a_key_given_twice_is_refused_naming_both_lines(text, line, key, first):
    with pytest.raises(DuplicateKeyError) as caught:
        strict_load(text)
    assert yaml_problem(caught.value).startswith(f" at line {line}, column ")
    assert f"duplicate key {key!r} (first given at line {first})" in yaml_problem(caught.value)


def test_what_plain_yaml_allows_is_read_as_before():
    text = ("base: &b {x: 1, y: 2}\nmerged:\n  <<: *b\n  y: 3\nlist: [{a: 1}, {a: 2}]\n"
            "nested: {a: {a: 1}}\nempty:\n")
    assert strict_load(text) == yaml.safe_load(text)
    assert strict_load("") is None and strict_load("3") == 3


def _twice(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_every_reader_refuses_a_key_given_twice(tmp_path):
    fit = _twice(tmp_path, "fit.yaml", "rheology:\n  mk: {mu_s: 0.3}\n  mk: {mu_s: 0.4}\n")
    with pytest.raises(ValueError, match=r"fit.yaml: malformed YAML at line 3, column 3: "
                                         r"duplicate key 'mk' \(first given at line 2\)"):
        read_fit(fit)
    with pytest.raises(ValueError, match="duplicate key 'mk'"):
        read_yaml_checked(fit)
    with pytest.raises(ParameterError, match=r"fit.yaml' is not valid YAML at line 3.*"
                                             r"duplicate key 'mk'"):
        load_parameters(fit)
    scene = (ROOT / "config" / "scenes" / "linear.yaml").read_text()
    twice = _twice(tmp_path, "scene.yaml", scene + "angle: 20\n")
    with pytest.raises(SceneError, match=r"scene.yaml' is not valid YAML at line \d+, column 1: "
                                         r"duplicate key 'angle' \(first given at line \d+\)"):
        load_scene(twice)
    with pytest.raises(SceneError, match="duplicate key 'slip'"):
        parse_override("effects={slip: none, slip: exponential}")
    settings = _twice(tmp_path, "accuracy.yaml", "continuum:\n  scenes: [a]\n  scenes: [b]\n")
    with pytest.raises(ValueError, match=r"accuracy.yaml: malformed YAML at line 3.*'scenes'"):
        settings_block(settings, "continuum", {"scenes"})


def test_a_scene_with_a_key_given_twice_is_refused_by_the_cli_before_any_work(tmp_path):
    scene = (ROOT / "config" / "scenes" / "linear.yaml").read_text()
    twice = _twice(tmp_path, "twice.yaml", scene + "angle: 20\n")
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "continuum", "run", str(twice), "--out",
                           str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "duplicate key 'angle'" in done.stderr and str(twice) in done.stderr
    assert not out.exists()


def _yaml_parses(path: Path) -> list[int]:
    """Lines of ``path`` calling yaml.safe_load, yaml.load, yaml.full_load or
    yaml.unsafe_load (a rule file, not Python, by its text)."""
    if path.suffix != ".py":
        return [k for k, line in enumerate(path.read_text().splitlines(), 1)
                if re.search(r"\byaml\.(safe_|full_|unsafe_)?load\(", line)]
    lines = []
    for node in ast.walk(ast.parse(path.read_text())):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and isinstance(node.func.value, ast.Name) and node.func.value.id == "yaml"
                and node.func.attr in ("safe_load", "load", "full_load", "unsafe_load")):
            lines.append(node.lineno)
    return lines


def test_no_module_parses_yaml_but_through_strict_load(tmp_path):
    """The packages and the workflow (benchmarks import the checkout they measure)."""
    sources = [p for package in ("chuteflow", "lammps_inputs", "continuum", "analysis",
                                 "compare", "reproduce", "workflow")
               for p in sorted((ROOT / package).rglob("*.py"))]
    sources += sorted((ROOT / "workflow").rglob("*.smk")) + [ROOT / "Snakefile"]
    found = {str(p.relative_to(ROOT)): lines for p in sources
             if (lines := _yaml_parses(p)) and p.name != "yaml_text.py"}
    assert found == {}
    bad = tmp_path / "bad.py"
    bad.write_text("import yaml\n\n\ndef f(t):\n    return yaml.safe_load(t)\n")
    assert _yaml_parses(bad) == [5]
