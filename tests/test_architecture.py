"""The structure of the code, read with ``ast`` (every import, also inside functions):

* dependencies between our packages point one way:

    chuteflow  <-  lammps_inputs
    chuteflow  <-  continuum  <-  analysis  <-  compare  <-  reproduce

* no import circle inside a package;
* each result file is read by the one module that owns its folder's record;
* a function-level import says why it is not at the top of its module;
* each package's docstring names its modules;
* the project speaks of itself only: no issue numbers, sessions, landings or commit hashes.
"""

from __future__ import annotations

import ast
import re
import subprocess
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


# --- no import circle inside a package --------------------------------------------------------

def module_name(root: Path, path: Path) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_imports(root: Path, package: str) -> dict[str, set[str]]:
    """module -> the modules of the same package it imports (anywhere in its code)."""
    modules = {module_name(root, p): p for p in sorted((root / package).rglob("*.py"))}
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        here = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parent = here.split(".")[: len(here.split(".")) - node.level + 1]
                    base = ".".join([*parent, *([base] if base else [])])
                targets = [base, *(f"{base}.{alias.name}" for alias in node.names)]
            for target in targets:
                if target in modules and target != name and target != package:
                    graph[name].add(target)
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected set of two or more modules (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph[node]):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            group = []
            while True:
                item = stack.pop()
                on_stack.discard(item)
                group.append(item)
                if item == node:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_no_import_circle_inside_a_package(package):
    assert circles(package_imports(REPO, package)) == []


def test_a_circle_through_a_function_level_import_is_found(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    (tmp_path / "pkg" / "a.py").write_text("from .b import g\n\n\ndef f():\n    return g\n")
    (tmp_path / "pkg" / "b.py").write_text("def g():\n    from . import a\n    return a\n")
    (tmp_path / "pkg" / "c.py").write_text("import pkg.a\n")
    assert circles(package_imports(tmp_path, "pkg")) == [["pkg.a", "pkg.b"]]


# --- each result file is read by the owner of its folder's record -----------------------------

#: a result file -> the modules that may read it: the record and reader of its folder (and,
#: where noted, the writer checking what it has just written)
OWNERS = {
    **dict.fromkeys(("steady.csv", "layer.csv", "spectrum.csv"), {"analysis/case_files.py"}),
    # the analysis folder and the continuum's run folder both hold these names
    **dict.fromkeys(("profiles.csv", "timeseries.csv", "summary.json"),
                    {"analysis/case_files.py", "continuum/run_files.py"}),
    **dict.fromkeys(("run.json", "bed.dump"), {"chuteflow/dem_files.py"}),
    "series.dat": {"analysis/series.py", "lammps_inputs/runner.py"},  # runner: its own check
    "density_series.dat": {"analysis/bulk_series.py", "lammps_inputs/runner.py"},
    **dict.fromkeys(("band.csv", "band.json"), {"compare/band_files.py"}),
}
#: the calls that read a file
READ_CALLS = {"read_csv_checked", "read_json_checked", "read_yaml_checked", "read_csv",
              "read_text", "read_bytes", "loads", "load", "safe_load", "open", "read_dump",
              "read_table", "read_summary", "read_series", "read_density_series", "loadtxt",
              "read_series_file", "read_mapping"}


def _constants(tree: ast.AST) -> dict[str, str]:
    """Module-level NAME = "text" bindings."""
    found = {}
    for node in getattr(tree, "body", []):
        if (isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant)
                and isinstance(node.value.value, str)):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    found[target.id] = node.value.value
    return found


def files_read(path: Path, constants: dict[str, str]) -> set[str]:
    """The result file names ``path`` passes to a call that reads a file."""
    tree = ast.parse(path.read_text())
    known = {**constants, **_constants(tree)}
    found = set()
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
        if name not in READ_CALLS:
            continue
        parts = [*node.args, *(k.value for k in node.keywords)]
        if isinstance(func, ast.Attribute):
            parts.append(func.value)  # (folder / "x.csv").read_text()
        for part in parts:
            for sub in ast.walk(part):
                text = None
                if isinstance(sub, ast.Constant) and isinstance(sub.value, str):
                    text = sub.value
                elif isinstance(sub, ast.Name):
                    text = known.get(sub.id)
                if text and text.rsplit("/", 1)[-1] in OWNERS:
                    found.add(text.rsplit("/", 1)[-1])
    return found


def _shared_constants(root: Path) -> dict[str, str]:
    """The file-name constants of the folder records (imported by name elsewhere)."""
    names = {}
    for rel in ("chuteflow/dem_files.py", "analysis/case_files.py", "compare/band_files.py"):
        names.update(_constants(ast.parse((root / rel).read_text())))
    return names


def misread(root: Path) -> list[str]:
    constants = _shared_constants(root)
    bad = []
    for package in ALLOWED:
        for path in sorted((root / package).rglob("*.py")):
            rel = path.relative_to(root).as_posix()
            for name in sorted(files_read(path, constants)):
                if rel not in OWNERS[name]:
                    bad.append(f"{rel} reads {name} (owners: {', '.join(sorted(OWNERS[name]))})")
    return bad


def test_each_result_file_is_read_only_by_the_record_of_its_folder():
    assert misread(REPO) == []


def test_a_second_reader_of_a_result_file_is_found(tmp_path):
    for package in ALLOWED:
        (tmp_path / package).mkdir()
        (tmp_path / package / "__init__.py").write_text("")
    for rel in ("chuteflow/dem_files.py", "analysis/case_files.py", "compare/band_files.py"):
        (tmp_path / rel).write_text('RUN_INFO = "run.json"\n')
    (tmp_path / "compare" / "x.py").write_text(
        "import json\nimport pandas as pd\nfrom chuteflow.dem_files import RUN_INFO\n\n\n"
        "def f(folder):\n    a = pd.read_csv(folder / 'steady.csv')\n"
        "    return a, json.loads((folder / RUN_INFO).read_text())\n")
    assert misread(tmp_path) == [
        "compare/x.py reads run.json (owners: chuteflow/dem_files.py)",
        "compare/x.py reads steady.csv (owners: analysis/case_files.py)"]


# --- a function-level import says why ---------------------------------------------------------

def unexplained_imports(root: Path) -> list[str]:
    """``file:line`` of every import inside a function whose first line has no comment with a
    reason (``# lazy: <why>``)."""
    bad = []
    for package in ALLOWED:
        for path in sorted((root / package).rglob("*.py")):
            lines = path.read_text().splitlines()
            for node in ast.walk(ast.parse("\n".join(lines))):
                if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    for sub in ast.walk(node):
                        if isinstance(sub, ast.Import | ast.ImportFrom) and \
                                "lazy: " not in lines[sub.lineno - 1]:
                            bad.append(f"{path.relative_to(root)}:{sub.lineno}")
    return sorted(set(bad))


def test_a_function_level_import_says_why_it_is_not_at_the_top():
    assert unexplained_imports(REPO) == []


# --- each package's docstring names its modules -----------------------------------------------

@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_the_package_docstring_names_every_module(package):
    doc = ast.get_docstring(ast.parse((REPO / package / "__init__.py").read_text())) or ""
    names = sorted(p.stem for p in (REPO / package).glob("*.py") if p.stem != "__init__")
    assert [n for n in names if f"``{n}``" not in doc] == []


# --- the project speaks of itself only --------------------------------------------------------

PROCESS_WORDS = re.compile(
    r"\b(issue|session|ticket|stop)s? #?\d+\b|\bland(ed|ing)\b|\bissue notes\b"
    r"|\b(commit|revision) [0-9a-f]{7,40}\b|\(\b(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7}\b\)",
    re.IGNORECASE)


def process_words(root: Path, files: list[str]) -> list[str]:
    found = []
    for rel in files:
        path = root / rel
        if path.suffix in (".png", ".gz") or not path.is_file():
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if match := PROCESS_WORDS.search(line):
                found.append(f"{rel}:{number}: {match.group(0)}")
    return found


def test_the_project_speaks_of_itself_only():
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout.split()
    here = Path(__file__).relative_to(REPO).as_posix()  # its examples below are such words
    assert process_words(REPO, [f for f in tracked if f != here]) == []


def test_process_words_are_found(tmp_path):
    (tmp_path / "a.md").write_text("Measured in session 5 (e7b1e88).\nstart_new_session=True\n"
                                   "Issue 12 landed; 0.5 in 12 steps.\n")
    assert process_words(tmp_path, ["a.md"]) == [
        "a.md:1: session 5", "a.md:3: Issue 12"]
