import numpy as np
import pandas as pd
import pytest

from analysis.atomic_io import NonFiniteOutputError, atomic_directory, write_csv_atomic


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
