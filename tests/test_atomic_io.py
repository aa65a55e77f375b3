import numpy as np
import pandas as pd
import pytest

from chuteflow.atomic_io import NonFiniteOutputError, atomic_directory, write_csv_atomic


def test_csv_with_nan_is_refused_and_old_file_kept(tmp_path):
    path = tmp_path / "out.csv"
    write_csv_atomic(pd.DataFrame({"a": [1.0, 2.0]}), path)
    with pytest.raises(NonFiniteOutputError, match="column\\(s\\) b"):
        write_csv_atomic(pd.DataFrame({"a": [1.0], "b": [np.nan]}), path)
    assert pd.read_csv(path)["a"].tolist() == [1.0, 2.0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_failed_directory_leaves_previous_result(tmp_path):
    target = tmp_path / "case"
    with atomic_directory(target) as tmp:
        (tmp / "x.txt").write_text("good")
    with pytest.raises(RuntimeError), atomic_directory(target) as tmp:
        (tmp / "x.txt").write_text("garbage")
        raise RuntimeError("job died")
    assert (target / "x.txt").read_text() == "good"
    assert [p.name for p in tmp_path.iterdir()] == ["case"]


def test_written_files_are_readable_like_plain_writes(tmp_path):
    path = write_csv_atomic(pd.DataFrame({"a": [1.0]}), tmp_path / "out.csv")
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    assert path.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777


def test_directories_are_readable_like_plain_mkdir(tmp_path):
    with atomic_directory(tmp_path / "case") as tmp:
        (tmp / "x.txt").write_text("x")
    plain = tmp_path / "plain"
    plain.mkdir()
    assert (tmp_path / "case").stat().st_mode & 0o777 == plain.stat().st_mode & 0o777


def test_empty_cells_only_where_their_flag_says_undefined(tmp_path):
    from chuteflow.atomic_io import blank_undefined

    frame = pd.DataFrame({"ok": [1, 0], "v": [1.5, np.nan], "w": [2.0, 3.0]})
    path = write_csv_atomic(blank_undefined(frame, {"ok": ["v"]}), tmp_path / "t.csv")
    assert path.read_text() == "ok,v,w\n1,1.5,2.0\n0,,3.0\n"
    for bad in (frame.assign(ok=[1, 1]), frame.assign(w=[2.0, np.nan]),
                frame.assign(v=[np.inf, np.nan])):
        with pytest.raises(NonFiniteOutputError):
            write_csv_atomic(blank_undefined(bad, {"ok": ["v"]}), tmp_path / "t.csv")
    with pytest.raises(NonFiniteOutputError, match="column\\(s\\) name"):  # missing text too
        write_csv_atomic(pd.DataFrame({"name": ["a", None]}), tmp_path / "t.csv")


def test_several_files_are_written_all_or_none(tmp_path):
    from chuteflow.atomic_io import OutputFolderError, write_files_atomic

    (tmp_path / "a.txt").write_text("old a")
    (tmp_path / "b.txt").mkdir()  # the second target cannot be a file
    with pytest.raises(OutputFolderError, match="b.txt: it is a folder"):
        write_files_atomic({tmp_path / "a.txt": "new a", tmp_path / "b.txt": "new b"})
    assert (tmp_path / "a.txt").read_text() == "old a"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]
    (tmp_path / "b.txt").rmdir()
    (tmp_path / "stale.txt").write_text("x")
    write_files_atomic({tmp_path / "a.txt": "new a", tmp_path / "b.txt": b"new b"},
                       remove=[tmp_path / "stale.txt"])
    assert (tmp_path / "a.txt").read_text() == "new a"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]
