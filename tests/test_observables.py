"""The series observables are declared once (chuteflow/observables.py): the decks, the
LIGGGHTS conversion, the runner's check and OUTPUTS.md must say the same."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from chuteflow.observables import SERIES_COLUMNS, SERIES_HEADER, SERIES_OBSERVABLES
from lammps_inputs import liggghts_io
from lammps_inputs.lmp import LammpsRunError
from lammps_inputs.runner import _check_series

DECKS = Path(__file__).resolve().parents[1] / "lammps_inputs"


def commands(path: Path) -> list[str]:
    """The deck's commands with ``&`` continuations joined, comments dropped."""
    joined, pending = [], ""
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0]  # observables.in quotes no '#'
        if line.rstrip().endswith("&"):
            pending += line.rstrip()[:-1] + " "
            continue
        joined.append(" ".join((pending + line).split()))
        pending = ""
    return [c for c in joined if c]


def test_observables_in_defines_every_variable_as_declared():
    defined = {}
    for command in commands(DECKS / "observables.in"):
        if m := re.match(r"variable (\w+)\s+equal (.+)$", command):
            defined[m.group(1)] = m.group(2).strip()
    for obs in SERIES_OBSERVABLES:
        assert defined.get(obs.variable) == obs.expression, obs.name


def test_the_lammps_series_fix_writes_the_declared_columns_in_order():
    text = " ".join((DECKS / "chute.in").read_text().replace("&\n", " ").split())
    fix = re.search(r"fix series flow ave/time \S+ 1 \S+ (.+?) file ", text)
    assert fix is not None
    assert fix.group(1).split() == [f"v_{o.variable}" for o in SERIES_OBSERVABLES]
    title = re.search(r'title1 "([^"]+)"', text)
    assert title is not None and title.group(1) == SERIES_HEADER


def test_the_liggghts_series_prints_the_declared_columns_in_order():
    text = " ".join((DECKS / "liggghts" / "chute.in").read_text().replace("&\n", " ").split())
    printed = re.findall(r'"(\$\{step\}[^"]*)"', text)
    assert len(printed) == 2  # the t = 0 row and the fix print rows
    wanted = " ".join(f"${{{v}}}" for v in ("step", *(o.variable for o in SERIES_OBSERVABLES)))
    assert printed == [wanted, wanted]
    assert re.search(r'title "([^"]+)"', text).group(1) == SERIES_HEADER
    assert liggghts_io.N_SERIES_COLUMNS == len(SERIES_COLUMNS)


def test_outputs_md_documents_every_column():
    text = (DECKS / "OUTPUTS.md").read_text()
    section = text.split("### `series.dat`", 1)[1].split("\n### ", 1)[0]
    assert f"`{SERIES_HEADER}`" in " ".join(section.split())
    documented = [name for row in re.findall(r"^\| (`[^|]+`) \|", section, flags=re.M)
                  for name in re.findall(r"`(\w+)`", row)]
    assert documented == list(SERIES_COLUMNS)


def write_series(path: Path, names: list[str], n_flow: int = 3) -> Path:
    rows = [" ".join(str(n_flow if n == "n_flow" else (0.1 * k if n == "time" else k))
                     for n in names) for k in range(11)]
    path.write_text("# " + " ".join(names) + "\n\n" + "\n".join(rows) + "\n")
    return path


def test_the_runner_checks_series_columns_by_name(tmp_path):
    reordered = [*reversed(SERIES_COLUMNS)]  # found by name, not position
    _check_series(write_series(tmp_path / "series.dat", reordered), 1.0, 0.1, 3)
    lacking = [n for n in SERIES_COLUMNS if n != "vcom_y"]
    with pytest.raises(LammpsRunError, match="does not name the column.s. vcom_y"):
        _check_series(write_series(tmp_path / "series.dat", lacking), 1.0, 0.1, 3)
    with pytest.raises(LammpsRunError, match="n_flow differs from 4"):
        _check_series(write_series(tmp_path / "series.dat", list(SERIES_COLUMNS)), 1.0, 0.1, 4)


def test_the_stress_decks_add_the_stress_columns_to_the_dump_list_of_chute_in():
    def dump_cols(path: Path) -> str:
        return re.search(r'^variable dump_cols string "([^"]+)"', path.read_text(),
                         flags=re.M).group(1)

    stress = "c_stress_atom[1] c_stress_atom[2] c_stress_atom[4]"
    assert dump_cols(DECKS / "stress.in") == f"${{dump_cols}} {stress}"  # appended, not restated
    for folder in (DECKS, DECKS / "liggghts"):
        assert dump_cols(DECKS / "liggghts" / "stress.in") == (
            f"{dump_cols(folder / 'chute.in')} {stress}")
