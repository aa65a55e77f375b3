"""The suite's two tiers (tests/tiers.py): ``make test`` runs every test not marked ``slow``,
``make test-all`` (what CI runs) runs them all; every test file has a quick test or says why
not, in a module constant ``QUICK_TIER_NONE``."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest
from tiers import quick_first

REPO = Path(__file__).resolve().parents[1]


def _collected(*options: str) -> set[str]:
    """The test files pytest collects a test from, with ``options``."""
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:xdist",
         "-p", "no:cacheprovider", *options], cwd=REPO, capture_output=True, text=True,
        timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return {line.split("::")[0] for line in done.stdout.splitlines() if "::" in line}


def _reason_for_no_quick_test(path: Path) -> str | None:
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "QUICK_TIER_NONE" for t in node.targets):
            return ast.literal_eval(node.value)
    return None


def test_every_test_file_has_a_quick_test_or_says_why_not():
    files = {p.relative_to(REPO).as_posix() for p in (REPO / "tests").glob("test_*.py")}
    assert _collected() == files
    quick = _collected("-m", "not slow")
    for name in sorted(files - quick):
        reason = _reason_for_no_quick_test(REPO / name)
        assert reason and len(reason) > 20, f"{name}: no quick test and no QUICK_TIER_NONE"
    for name in sorted(quick):
        assert _reason_for_no_quick_test(REPO / name) is None, f"{name} has a quick test"


def test_quick_first_keeps_each_case_and_marks_all_but_the_first_slow():
    cases = quick_first([pytest.param(1, 2, id="a"), (3, 4), 5,
                         pytest.param(6, marks=pytest.mark.timeout(9), id="d")])
    assert [c.values for c in cases] == [(1, 2), (3, 4), (5,), (6,)]
    assert [c.id for c in cases] == ["a", None, None, "d"]
    assert [[m.name for m in c.marks] for c in cases] == [[], ["slow"], ["slow"],
                                                          ["timeout", "slow"]]
    assert [len(c.marks) for c in quick_first([1, 2, 3], quick=2)] == [0, 0, 1]


def test_ci_runs_the_full_tier_and_the_quick_tier_leaves_out_only_slow():
    assert re.search(r"^make test-all$", (REPO / ".ci" / "run").read_text(), re.M)
    make = (REPO / "Makefile").read_text()
    pytest_command = re.search(r"^PYTEST\s*:?=\s*(.*)$", make, re.M).group(1)
    recipes = {name: body.replace("$(PYTEST)", pytest_command) for name, body in
               re.findall(r"^(test|test-all): .*\n((?:\t.*\n)+)", make, re.M)}
    assert re.search(r'pytest .*-m "not slow"', recipes["test"])
    assert "python -m pytest" in recipes["test-all"]
    assert not re.search(r"pytest .*-m ['\"]", recipes["test-all"])  # no marker selection
