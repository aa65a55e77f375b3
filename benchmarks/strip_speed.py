"""Strip averaging throughput, two checkouts side by side (a benchmark, not a test).

A worker per checkout (alternating old, new, old, ... so both see the same machine load)
bins the synthetic paper-size window (2000 flowing disks x 60 snapshots, with stress; the
same seeded data in both) through ``analysis.profiles.strip_profile`` and reports the best
particle-snapshots per second; the profiles of both are compared column by column.

    python benchmarks/strip_speed.py --old ../wt-old [--new .] [--rounds 3] [--windows 20]
    (without --old the checkout is timed against itself)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
WINDOW = 60


def worker(root: Path, windows: int, out: Path) -> None:
    from analysis.profiles import (
        strip_profile,  # lazy: in the worker: from the checkout it measures
    )
    from analysis.synthetic import (  # lazy: in the worker: from the checkout it measures
        DUMP_COLUMNS,
        SyntheticBed,
        snapshots,
    )

    bed = SyntheticBed(box_length=40, n_rows=50)
    window = snapshots(bed, WINDOW, np.random.default_rng(0))
    flow = window[0, :, 1] == 1
    cols = {c: window[:, flow, DUMP_COLUMNS.index(c)] for c in DUMP_COLUMNS}
    stress = np.stack([cols["sxx"], cols["syy"], cols["sxy"]], axis=-1)

    def one():
        return strip_profile(cols["y"], cols["radius"], cols["vx"], cols["vy"], 40.0, stress)

    prof = one()  # warm-up (numba cache load)
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(windows):
            one()
        best = min(best, (time.perf_counter() - start) / windows)
    prof.to_csv(out, index=False, float_format="%.17g")
    n_ps = int(flow.sum()) * WINDOW
    print(json.dumps({"per_window": best, "rate": n_ps / best, "disks": int(flow.sum()),
                      "module": str(Path(sys.modules["analysis.profiles"].__file__).parent)}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", type=Path)
    parser.add_argument("--new", type=Path, default=HERE.parent.parent)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--windows", type=int, default=20)
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--csv", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker, args.windows, args.csv)
        return
    if args.old is None:  # one checkout only (make bench): compared with itself
        print("no --old checkout given: timing this checkout against itself", file=sys.stderr)
        args.old = args.new
    import pandas as pd  # lazy: only for the table

    sides = {"old": args.old.resolve(), "new": args.new.resolve()}
    best: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.rounds):
            for side, root in sides.items():
                csv = Path(tmp) / f"{side}.csv"
                res = subprocess.run(
                    [sys.executable, str(HERE), "--worker", str(root), "--csv", str(csv),
                     "--windows", str(args.windows)],
                    env=dict(os.environ, PYTHONPATH=str(root)), cwd="/tmp", check=True,
                    capture_output=True, text=True)
                info = json.loads(res.stdout.strip().splitlines()[-1])
                if Path(info["module"]).resolve() != (root / "analysis").resolve():
                    raise RuntimeError(f"worker for {root} imported {info['module']}")
                print(f"round {k + 1} {side}: {info['rate']:.3g} particle-snapshots/s",
                      flush=True)
                if side not in best or info["rate"] > best[side]["rate"]:
                    best[side] = info
        old = pd.read_csv(Path(tmp) / "old.csv")
        new = pd.read_csv(Path(tmp) / "new.csv")
    worst, where = 0.0, ""
    for col in old.columns:
        a, b = old[col].to_numpy(float), new[col].to_numpy(float)
        scale = max(float(np.abs(a).max()), 1e-300)
        diff = float(np.abs(a - b).max()) / scale
        if diff > worst:
            worst, where = diff, col
    identical = bool(old.equals(new))
    o, n = best["old"], best["new"]
    print(f"\n{o['disks']} disks x {WINDOW} snapshots, best of {args.rounds} rounds x "
          f"{args.windows} windows")
    print(f"old: {o['rate']:.3g} particle-snapshots/s ({1e3 * o['per_window']:.2f} ms/window)")
    print(f"new: {n['rate']:.3g} particle-snapshots/s ({1e3 * n['per_window']:.2f} ms/window)")
    print(f"ratio new/old: {n['rate'] / o['rate']:.2f}x")
    print(f"profiles: {'bit-identical' if identical else 'differ'}; largest difference "
          f"{worst:.2e} of the column's largest value ({where or '-'})")


if __name__ == "__main__":
    main()
