"""A dump is checked against its contract (lammps_inputs/OUTPUTS.md) before any profile is
made from it: the bed's atom count, ids unique and sorted, every atom inside the box. Each
refusal names the case's file, the snapshot and the first bad row; a layer of a single
flowing disk is analysed, its bulk measures empty with ``bulk_defined = 0``."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from tiers import quick_first

from chuteflow.dumps import DumpError, read_dump, write_dump

ROOT = Path(__file__).resolve().parents[1]
WINDOW = "dumps/window_t12.lammpstrj"


@pytest.fixture
def case(tiny_workflow, tmp_path) -> Path:
    """A writable copy of one DEM case of the tiny workflow."""
    copy = tmp_path / "theta26"
    shutil.copytree(tiny_workflow.work / "results/dem/en0.5/tiny/theta26", copy)
    for path in copy.rglob("*"):
        path.chmod(0o755 if path.is_dir() else 0o644)
    return copy


def rewrite(path: Path, edit) -> None:
    """The dump with ``edit(data, columns, box) -> data`` applied to its atom table."""
    window = read_dump(path)
    data = edit(window.data.copy(), window.columns, window.box[0])
    write_dump(path, window.timesteps, window.times, window.box[0].tolist(), window.columns,
               data)


def analyse(case: Path, out: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis", "case", str(case), "--out",
                           str(out)], cwd=ROOT, capture_output=True, text=True, timeout=300)


def duplicate_row(data, columns, box):
    return np.concatenate([data[:, :1], data], axis=1)


def repeat_an_id(data, columns, box):
    data[:, 5, columns.index("id")] = data[:, 4, columns.index("id")]
    return data


def far_outside_in_x(data, columns, box):
    data[3:, 7, columns.index("x")] += 100 * (box[0, 1] - box[0, 0])
    return data


def under_the_base(data, columns, box):
    data[:, 9, columns.index("y")] = box[1, 0] - 40.0
    return data


@pytest.mark.parametrize(("edit", "words"), quick_first([
    (duplicate_row, ["atoms in every snapshot, the bed has", "(atoms lost or added?)"]),
    (repeat_an_id, ["snapshot 0 (step", "atom row 6: id", "repeats (after id"]),
    (far_outside_in_x, ["snapshot 3 (step", "atom row 8: x =", "is outside the box"]),
    (under_the_base, ["snapshot 0 (step", "atom row 10: y = ", "is outside the box"]),
]))
def test_a_dump_breaking_its_contract_is_refused_naming_file_snapshot_and_row(case, tmp_path,
                                                                              edit, words):
    rewrite(case / WINDOW, edit)
    out = tmp_path / "analysis"
    done = analyse(case, out)
    assert done.returncode == 2, done.stderr[-2000:]
    errors = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and str(case / WINDOW) in errors[0], done.stderr
    for word in words:
        assert word in errors[0], (word, errors[0])
    assert not out.exists()


def test_the_contract_holds_for_the_real_dumps_and_a_disk_just_past_the_box(case):
    path = case / WINDOW
    window = read_dump(path)
    ids = window.column("id")
    assert (np.diff(ids, axis=1) > 0).all()
    # an unwrapped periodic image a fraction of a diameter past the face is the engine's
    # normal state between re-neighbourings
    rewrite(path, lambda d, c, b: _shift(d, c, "x", b[0, 1] + 0.3 - d[:, 2, c.index("x")]))
    assert read_dump(path, expected_atoms=window.n_atoms).n_atoms == window.n_atoms
    with pytest.raises(DumpError, match="the bed has 99"):
        read_dump(path, expected_atoms=99)


def _shift(data, columns, name, by):
    data[:, 2, columns.index(name)] += by
    return data


def test_a_layer_of_one_flowing_disk_has_empty_bulk_measures_flagged(case, tmp_path):
    info = json.loads((case / "run.json").read_text())
    flowing_type = 1

    def keep_one(data, columns, box):
        kind = data[0, :, columns.index("type")]
        disk = int(np.argmax(kind == flowing_type))
        keep = sorted(np.nonzero(kind != flowing_type)[0].tolist() + [disk])
        # sunk between two base disks: its top 0.5 d above the base's top (y_origin), below
        # the centre of the first strip, so that no strip centre lies in [0.2 h, 0.8 h]
        y, r = columns.index("y"), columns.index("radius")
        data[:, disk, y] = info["y_origin"] + 0.5 - data[:, disk, r]
        return data[:, keep]

    for dump in sorted((case / "dumps").glob("*.lammpstrj")):
        rewrite(dump, keep_one)
    info["n_flow"] = 1
    (case / "density_series.dat").unlink()
    info.pop("density_series", None)
    (case / "run.json").write_text(json.dumps(info))
    out = tmp_path / "analysis"
    done = analyse(case, out)
    assert done.returncode == 0, done.stderr[-3000:]
    layer = pd.read_csv(out / "layer.csv", keep_default_na=False)
    assert (layer["bulk_defined"] == 0).all()
    assert (layer["I_bulk"] == "").all() and (layer["mu_bulk"] == "").all()
    assert (layer["h_max"].astype(float) > 0).all()
    assert "nan" not in (out / "layer.csv").read_text().lower()
