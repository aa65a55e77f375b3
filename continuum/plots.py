"""Figures of continuum runs (matplotlib, Agg): v_avg(t), I_bulk(t), h(t), final profiles.

Every run folder is read and checked (``run_files``) before matplotlib is loaded or anything is
drawn; the PNG is written whole through a unique temporary file.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from pathlib import Path

import numpy as np

from .run_files import read_run


def _pyplot():
    """matplotlib.pyplot on the Agg backend, imported only once the runs have been read."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_bytes_atomic(path: Path, data: bytes) -> Path:
    """Write ``data`` through a uniquely named temporary file beside ``path`` and os.replace.

    Two writers never share a temporary file, a reader never sees half a file, and a failed
    write leaves no temporary file behind.
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.fchmod(fd, 0o666 & ~mask)  # as open() would (mkstemp alone gives 0600)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def figure_runs(paths: list[str | Path], out: str | Path) -> Path:
    """One figure for several runs (e.g. the angles of one scene); exact steady states dashed."""
    runs = []
    for path in paths:
        run = read_run(path)
        runs.append((run.summary, run.timeseries, run.profiles))
    runs.sort(key=lambda r: r[0]["angle"])
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    (ax_v, ax_i), (ax_h, ax_p) = axes
    colours = plt.cm.viridis(np.linspace(0, 0.9, max(len(runs), 1)))
    for (summary, ts, prof), colour in zip(runs, colours, strict=True):
        label = f"{summary['angle']:g} deg"
        limit = summary.get("model_limit")
        if isinstance(limit, dict) and isinstance(limit.get("t"), (int, float)):
            label += f" (model limit at t = {limit['t']:.4g})"
        exact = summary.get("exact_steady_state")
        ax_v.plot(ts["t"], ts["v_avg"], "o-", ms=3, color=colour, label=label)
        ax_i.plot(ts["t"], ts["I_bulk"], "o-", ms=3, color=colour)
        ax_h.plot(ts["t"], ts["h"], "o-", ms=3, color=colour)
        if exact:
            for ax, key in ((ax_v, "v_avg"), (ax_i, "I"), (ax_h, "h")):
                ax.axhline(exact[key], color=colour, ls="--", lw=0.8)
        if prof is not None and len(prof):
            last = prof[prof["t"] == prof["t"].max()]
            ax_p.plot(last["v"], last["y"], color=colour)
            if exact:
                y = np.linspace(0.0, exact["h"], 100)
                shape = 1.0 - (1.0 - y / exact["h"]) ** 1.5
                v = exact["v_slip"] + (exact["v_surface"] - exact["v_slip"]) * shape
                ax_p.plot(v, y, "--", color=colour, lw=0.8)
    positive = all((ts["t"] > 0).all() for _, ts, _ in runs)
    for ax, label in ((ax_v, "v_avg / sqrt(g d)"), (ax_i, "bulk I"), (ax_h, "h / d")):
        ax.set(xlabel="t / sqrt(d/g)", ylabel=label)
        if positive:
            ax.set_xscale("log")
    ax_p.set(xlabel="v / sqrt(g d) (last report time)", ylabel="y / d")
    if runs:
        ax_v.legend(fontsize=8)
        s = runs[0][0]
        fig.suptitle(f"continuum {s['scene']}, e_n = {s['e_n']:g} "
                     "(lines: solver, dashed: exact steady state)")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    return write_bytes_atomic(out, buffer.getvalue())
