"""Dependencies between our packages point one way (issue 8):

    chuteflow  <-  lammps_inputs
    chuteflow  <-  continuum  <-  analysis  <-  compare  <-  reproduce

Every import (at any depth, also inside functions) of every module is read with ``ast``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

#: package -> the other packages of ours it may import
ALLOWED = {
    "chuteflow": set(),
    "lammps_inputs": {"chuteflow"},
    "continuum": {"chuteflow"},
    "analysis": {"chuteflow", "continuum"},
    "compare": {"chuteflow", "continuum", "analysis"},
    "reproduce": {"chuteflow", "continuum", "analysis", "compare"},
}


def imported_packages(path: Path) -> set[str]:
    """The top-level names of every absolute import in ``path`` (relative ones stay inside)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
        elif isinstance(node, ast.ImportFrom) and node.level > 1:
            names.add("<relative import above the package>")
    return names


def forbidden_imports(root: Path, package: str) -> list[str]:
    """``module: name`` for every import of ``package``'s modules outside ``ALLOWED``."""
    ours = set(ALLOWED)
    bad = []
    for path in sorted((root / package).rglob("*.py")):
        for name in sorted(imported_packages(path)):
            if (name in ours or name.startswith("<")) and name != package \
                    and name not in ALLOWED[package]:
                bad.append(f"{path.relative_to(root)}: imports {name}")
    return bad


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_package_imports_only_what_lies_beneath_it(package):
    assert (REPO / package / "__init__.py").is_file()
    assert forbidden_imports(REPO, package) == []


def test_a_forbidden_import_is_found_even_inside_a_function(tmp_path):
    for package in ALLOWED:
        (tmp_path / package).mkdir()
        (tmp_path / package / "__init__.py").write_text("")
    (tmp_path / "continuum" / "mod.py").write_text(
        "import numpy\nfrom chuteflow import atomic_io\n\n\ndef f():\n"
        "    from analysis.case import analyse_case\n    return analyse_case\n")
    (tmp_path / "chuteflow" / "deep.py").write_text("import lammps_inputs.runner\n")
    (tmp_path / "compare" / "ok.py").write_text("from analysis import case\nfrom . import ok\n")
    assert forbidden_imports(tmp_path, "continuum") == ["continuum/mod.py: imports analysis"]
    assert forbidden_imports(tmp_path, "chuteflow") == ["chuteflow/deep.py: imports lammps_inputs"]
    assert forbidden_imports(tmp_path, "compare") == []
