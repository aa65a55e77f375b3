"""What a no-op run costs: `snakemake -n` on a finished results tree, this checkout's workflow
against another's side by side (a benchmark).

Each round times, in the finished tree, `snakemake --version` (Snakemake's own start-up), then
`snakemake -n` with each checkout's Snakefile (`-s CHECKOUT/Snakefile`), alternating the
checkouts so both see the same load on a shared machine; the table gives each command's median
and best over the rounds. Every run must say "Nothing to be done": a run that plans jobs is
reported as such, since its time is not a no-op's. The tree's own packages are the code the
rules run, so both checkouts hash the same code.

    python benchmarks/noop_time.py --tree results_tree_folder [--old ../wt-old] [--rounds 7]
    (the tree: a work folder where `make results` has finished, e.g. a fresh clone)
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()


def timed(command: list[str], cwd: Path) -> tuple[float, str]:
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    said = done.stdout + done.stderr
    if done.returncode != 0:
        return wall, f"failed: {said.strip().splitlines()[-1:]}"
    noop = "Nothing to be done" in said or "--version" in command
    return wall, "no-op" if noop else "planned jobs"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tree", type=Path, required=True, help="a finished work folder")
    parser.add_argument("--new", type=Path, default=HERE.parents[1], help="this checkout")
    parser.add_argument("--old", type=Path, help="another checkout to set beside it")
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args(argv)
    snakemake = str(Path(sys.executable).parent / "snakemake")
    commands = {"snakemake --version": [snakemake, "--version"]}
    for label, root in (("new", args.new), ("old", args.old)):
        if root is not None:
            commands[f"snakemake -n ({label}: {root})"] = [
                snakemake, "-n", "--cores", "2", "-s", str(root.resolve() / "Snakefile")]
    times: dict[str, list[float]] = {name: [] for name in commands}
    outcome: dict[str, set[str]] = {name: set() for name in commands}
    for _ in range(args.rounds):
        for name, command in commands.items():
            wall, said = timed(command, args.tree)
            times[name].append(wall)
            outcome[name].add(said)
    print(f"tree {args.tree.resolve()}, {args.rounds} rounds\n")
    print(f"{'command':<60} {'median s':>9} {'best s':>7}  outcome")
    for name in commands:
        print(f"{name:<60} {statistics.median(times[name]):9.2f} {min(times[name]):7.2f}  "
              f"{', '.join(sorted(outcome[name]))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
