"""The movie of the flow (dem.movie; reproduce/movie.py): asked for, a LAMMPS run of regular
snapshots and its mp4, checked by decoding it; not asked for, nothing runs."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest
import yaml
from tiers import slow
from workflow_helpers import REPO, copy_workflow, planned_jobs, snakemake

sys.path.insert(0, str(REPO / "workflow" / "lib"))

from config_checks import ConfigError, movie_plan  # noqa: E402

KNOBS = {"dt": "1e-4", "series_dt": "0.1", "n_snap": "60", "snap_dt": "0.1"}
needs_ffmpeg = pytest.mark.skipif(shutil.which("ffmpeg") is None or shutil.which("ffprobe")
                                  is None, reason="ffmpeg not installed (apt-get install ffmpeg)")


def test_the_plan_is_one_window_of_regular_snapshots_from_from_to_to():
    assert movie_plan({"e_n": 0.5, "angles": [30]}, KNOBS) == {
        "t_final": 60.0, "n_snap": 121, "snap_dt": 0.5}
    assert movie_plan({"every": 0.2, "from": 10, "to": 16}, KNOBS) == {
        "t_final": 16.0, "n_snap": 31, "snap_dt": 0.2}


@pytest.mark.parametrize(("movie", "message"), [
    ({"from": 20, "to": 10}, "dem.movie.to = 10: must come after dem.movie.from = 20"),
    ({"every": 0.3, "to": 10}, "dem.movie.every = 0.3: to - from = 10 must be a whole number"),
    ({"every": 0.00015, "to": 0.3}, "snap_dt = 0.00015 must be a whole multiple of dt"),
    ({"every": 0.025, "to": 10.025}, "dem.movie.to = 10.025: must be a multiple of the series"),
])
def test_a_movie_off_the_decks_grids_is_refused_by_key(movie, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(".", r"\.")):
        movie_plan(movie, KNOBS)


def with_movie(work, movie):
    path = work / "config" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config["dem"]["movie"] = movie
    path.write_text(yaml.safe_dump(config))


def frames_of(path):
    done = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                           "-show_entries", "stream=codec_name,width,height,nb_read_frames",
                           "-of", "default=noprint_wrappers=1", str(path)],
                          capture_output=True, text=True, check=True)
    return dict(line.split("=", 1) for line in done.stdout.split())


@slow
@needs_ffmpeg
def test_a_movie_asked_for_is_run_and_encoded_frame_by_frame(tiny_workflow, tmp_path):
    work = copy_workflow(tiny_workflow, tmp_path)
    assert "dem_movie" not in planned_jobs(work, "--forceall")  # not asked for: no movie
    with_movie(work, {"e_n": 0.5, "angles": [29], "every": 0.5, "from": 1, "to": 7})
    # the bed is reused; the config page shows the new key
    assert planned_jobs(work) == {"dem_movie": 1, "movie_render": 1, "report_config": 1}
    run = snakemake(work)
    assert run.returncode == 0, run.stderr[-3000:]
    movie = work / "results" / "movie" / "en0.5" / "tiny" / "theta29.mp4"
    stream = frames_of(movie)
    assert stream["codec_name"] == "h264" and int(stream["nb_read_frames"]) == 13
    assert int(stream["width"]) % 2 == 0 and int(stream["height"]) % 2 == 0
    dumps = list((movie.parent / "theta29" / "dumps").iterdir())
    assert [d.name for d in dumps] == ["window_t7.lammpstrj"]
    log = (work / "results" / "logs" / "movie" / "en0.5_tiny_theta29.log").read_text()
    assert "13 frames, 1.3 s at 10 fps" in log


def test_a_movie_folder_without_its_window_is_named(tmp_path):
    (tmp_path / "run" / "dumps").mkdir(parents=True)
    done = subprocess.run([sys.executable, "-m", "reproduce", "movie", str(tmp_path / "run"),
                           "--out", str(tmp_path / "m.mp4")], capture_output=True, text=True,
                          cwd=REPO)
    assert done.returncode == 2
    assert "a movie run has one dump window, found 0" in done.stderr
    assert not (tmp_path / "m.mp4").exists()
