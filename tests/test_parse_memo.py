"""The parse memo (workflow/lib/parse_memo.py): a stored closure, hash or check is used only
for the same bytes, and a broken store never stops a run."""

from __future__ import annotations

import json
import sys

import yaml
from tiers import slow
from workflow_helpers import REPO, TINY, make_workdir, snakemake

sys.path.insert(0, str(REPO / "workflow" / "lib"))

from parse_memo import ParseMemo, content_key  # noqa: E402


def counting(value):
    calls = []

    def make():
        calls.append(1)
        return value
    return make, calls


def test_a_value_is_made_once_per_key_and_kept_across_instances(tmp_path):
    store = tmp_path / ".snakemake" / "memo.json"
    make, calls = counting(["a.py", "b.py"])
    assert ParseMemo(store).get("closure x", "k1", make) == ["a.py", "b.py"]
    assert ParseMemo(store).get("closure x", "k1", make) == ["a.py", "b.py"]
    assert len(calls) == 1
    assert ParseMemo(store).get("closure x", "k2", make) == ["a.py", "b.py"]
    assert len(calls) == 2


def test_the_key_follows_every_byte_of_the_files_and_their_names(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "m.py").write_text("x = 1\n")
    (package / "__pycache__").mkdir()
    (package / "__pycache__" / "m.pyc").write_bytes(b"\0")
    first = content_key("p", folders=[package])
    (package / "__pycache__" / "m.pyc").write_bytes(b"\1")  # byte code does not count
    assert content_key("p", folders=[package]) == first
    (package / "m.py").write_text("x = 2\n")  # same size, same second: other bytes
    assert content_key("p", folders=[package]) != first
    (package / "m.py").write_text("x = 1\n")
    assert content_key("p", folders=[package]) == first
    (package / "n.py").write_text("")  # a new module
    assert content_key("p", folders=[package]) != first
    assert content_key("q", folders=[package]) != content_key("p", folders=[package])
    missing = content_key(files=[tmp_path / "none.yaml"])
    (tmp_path / "none.yaml").write_text("")
    assert content_key(files=[tmp_path / "none.yaml"]) != missing


def test_a_corrupt_or_foreign_store_is_ignored_and_rewritten(tmp_path):
    store = tmp_path / "memo.json"
    for text in ("{not json", "[1, 2]", json.dumps({"format": -1, "entries": {}}),
                 json.dumps({"format": 1, "entries": [1]}), "\0\0"):
        store.write_text(text)
        make, calls = counting(3)
        assert ParseMemo(store).get("n", "k", make) == 3 and calls == [1]
        assert json.loads(store.read_text())["entries"]["n"] == {"key": "k", "value": 3}


def test_a_store_that_cannot_be_written_costs_only_time(tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("")
    make, calls = counting(5)
    memo = ParseMemo(blocked / "memo.json")  # its folder is a file
    assert memo.get("n", "k", make) == 5
    assert memo.get("n", "k", make) == 5 and len(calls) == 1  # kept in this process
    assert list(tmp_path.iterdir()) == [blocked]


@slow
def test_a_bad_scene_fails_every_time_after_a_passed_check_was_stored(tmp_path):
    work = make_workdir(tmp_path, TINY)
    assert snakemake(work, "-n").returncode == 0
    memo = json.loads((work / ".snakemake" / "chuteflow_parse_memo.json").read_text())
    assert memo["entries"]["continuum scenes checked"]["value"] is True
    scene = work / "config" / "scenes" / "mk_n1.yaml"
    text = yaml.safe_load(scene.read_text())
    text["effects"]["rheology"] = "no_such_law"
    scene.write_text(yaml.safe_dump(text))
    for _ in range(2):
        run = snakemake(work, "-n")
        assert run.returncode != 0
        assert "no_such_law" in run.stdout + run.stderr, (run.stdout + run.stderr)[-2000:]
