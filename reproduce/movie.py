"""The flowing layer as a movie, like the paper's supplementary video: every snapshot of a DEM
movie run (``dem.movie``: one dump window of regular snapshots from ``from`` to ``to``), the
frozen base disks black and the flowing disks coloured by their velocity along the slope,
encoded as H.264 mp4 by ffmpeg through matplotlib's FFMpegWriter.

The colour scale is fixed over the movie (0 to the 99th percentile of v_x over every frame),
so a frame's colours compare with every other's; the chute frame (x along the slope) as in
Fig. 16.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from chuteflow.atomic_io import check_output_target, write_bytes_atomic
from chuteflow.dumps import DumpWindow, read_dump
from chuteflow.figure_io import pyplot

#: frames per second of the video: 10 snapshots 0.5 apart make 5 time units a second
FPS = 10
BASE_TYPE = 2


class MovieError(ValueError):
    """A movie run that cannot be rendered (no dump, no ffmpeg)."""


def movie_dump(case_dir: Path) -> Path:
    """The one dump window of a movie run folder."""
    dumps = sorted((Path(case_dir) / "dumps").glob("window_t*.lammpstrj*"))
    if len(dumps) != 1:
        raise MovieError(f"{case_dir}: a movie run has one dump window, found {len(dumps)} "
                         f"in {Path(case_dir) / 'dumps'}")
    return dumps[0]


def colour_limit(window: DumpWindow) -> float:
    """Top of the colour scale: the 99th percentile of the flowing disks' v_x, at least 1e-9."""
    flowing = window.column("type") != BASE_TYPE
    speeds = window.column("vx")[flowing]
    return float(max(np.percentile(speeds, 99.0), 1e-9)) if speeds.size else 1.0


def write_movie(case_dir: Path, out: Path, fps: int = FPS, dpi: int = 100) -> int:
    """Render every snapshot of the movie run in ``case_dir`` to ``out`` (mp4, encoded in a
    temporary folder, then written atomically); the number of frames."""
    from matplotlib import animation, cm, colors  # lazy: matplotlib, only when drawn
    from matplotlib.collections import EllipseCollection  # lazy: matplotlib, only when drawn

    out = Path(out)
    check_output_target(out)
    if not animation.writers.is_available("ffmpeg"):
        raise MovieError("ffmpeg not found on PATH: the movie needs it (apt-get install ffmpeg)")
    window = read_dump(movie_dump(case_dir))
    x, y, r = window.column("x"), window.column("y"), window.column("radius")
    kind, vx = window.column("type"), window.column("vx")
    (xlo, xhi), top = window.box[0, 0], float((y + r).max())
    bottom = float((y - r).min())
    plt = pyplot()
    width = max(3.0, 7.0 * (xhi - xlo) / (top - bottom)) + 1.2
    pixels = [2 * round(inches * dpi / 2) for inches in (width, 7.0)]  # H.264: even sizes
    fig, ax = plt.subplots(figsize=(pixels[0] / dpi, pixels[1] / dpi))
    ax.set(xlim=(xlo, xhi), ylim=(bottom, top), xlabel="x / d", ylabel="y / d", aspect="equal")
    disks = EllipseCollection(2 * r[0], 2 * r[0], np.zeros(window.n_atoms), units="xy",
                              offsets=np.column_stack([x[0], y[0]]),
                              offset_transform=ax.transData, edgecolors="none")
    ax.add_collection(disks)
    scale = cm.ScalarMappable(colors.Normalize(0.0, colour_limit(window)), "viridis")
    fig.colorbar(scale, ax=ax, label="v_x / sqrt(g d) (base: black)", shrink=0.8)
    title = ax.set_title("")
    times = window.times if window.times is not None else window.timesteps.astype(float)
    writer = animation.FFMpegWriter(fps=fps, codec="libx264",
                                    extra_args=["-pix_fmt", "yuv420p"])
    try:
        with tempfile.TemporaryDirectory(prefix="chuteflow-movie-") as folder:
            tmp = Path(folder) / "movie.mp4"
            with writer.saving(fig, tmp, dpi):
                for k in range(window.n_snapshots):
                    colours = scale.to_rgba(vx[k])
                    colours[kind[k] == BASE_TYPE] = (0.0, 0.0, 0.0, 1.0)
                    disks.set_offsets(np.column_stack([x[k], y[k]]))
                    disks.set_facecolor(colours)
                    title.set_text(f"t = {times[k]:.1f} sqrt(d/g)")
                    writer.grab_frame()
            write_bytes_atomic(out, tmp.read_bytes())
    finally:
        plt.close(fig)
    return window.n_snapshots
