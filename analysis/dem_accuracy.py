"""What accuracy costs in the DEM: bulk measures against core-seconds, one knob at a time.

From a base case (``config/accuracy.yaml`` ``dem:``: a bed, e_n, angle and a run whose last
dump window is analysed by ``analysis.case``; the config's base is the default workflow's small
bed, L = 20 d and 500 disks, to t = 100, and a settings file without ``base`` keys gets the
tiny test bed, L = 10 d and 100 disks), each family changes one knob: the time step
dt, the stiffness k_n (with dt scaled to keep the steps per contact), the bed (length L and
number of flowing disks, so height), the averaging window (snapshots of 0.1) and the seed of
the bed. Per run: I_bulk, phi_bulk, v_avg of the last window, the dominant frequency of the
centre-of-mass height, and the core-seconds of LAMMPS (settle + chute, one rank).

Error of a run: its relative deviation from the finest run of its family (smallest dt,
stiffest k_n, largest bed, longest window); the noise floor: the seed-to-seed spread (sample
standard deviation over the seeds, relative to their mean) of the base case; an error below
it is not resolved.

    python -m analysis.dem_accuracy measure --settings config/accuracy.yaml --out dem.csv
    python -m analysis.dem_accuracy figure dem.csv --out dem.png
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from chuteflow.atomic_io import check_output_target, write_text_atomic
from chuteflow.dem_files import read_run_info
from chuteflow.figure_io import save_figure
from chuteflow.readers import read_csv_checked
from chuteflow.yaml_text import settings_block

QUANTITIES = ("I_bulk", "phi_bulk", "v_avg", "frequency")
COLUMNS = ("scene", "family", "setting", "dt", "k_n", "L", "n_flow", "n_snap", "seed",
           "core_s", "I_bulk", "phi_bulk", "v_avg", "frequency", "error_I_bulk", "error_phi",
           "error_v_avg", "error_frequency", "noise_I_bulk", "noise_v_avg", "finest")
SETTINGS_KEYS = {"e_n", "angle", "t_final", "base", "dt", "k_n", "beds", "n_snap", "seeds"}
DT_PER_KN = 1e-4 * math.sqrt(2e5)  # dt sqrt(k_n) of the deck defaults: steps per contact
#: time steps that divide the 0.1 output interval (the decks require it)
ROUND_DT = (1e-3, 5e-4, 2.5e-4, 2e-4, 1e-4, 5e-5, 2.5e-5, 2e-5, 1e-5, 5e-6, 2.5e-6, 1e-6)


def contact_dt(k_n: float) -> float:
    """The largest round dt <= the deck default's dt sqrt(2e5 / k_n) (same steps per contact
    or more): 2.5e-4 for k_n = 2e4, 1e-4 for 2e5, 2.5e-5 for 2e6."""
    raw = DT_PER_KN / math.sqrt(k_n)
    return next((dt for dt in ROUND_DT if dt <= raw * (1 + 1e-9)), ROUND_DT[-1])


@dataclass(frozen=True)
class Run:
    """One DEM run of the study (the base with one knob changed)."""

    family: str
    setting: str
    dt: float
    k_n: float
    L: int
    n_flow: int
    n_snap: int
    seed: int
    settle_vars: dict = field(default_factory=dict, hash=False, compare=False)

    @property
    def bed_key(self) -> tuple:
        return (self.k_n, self.L, self.n_flow, self.seed)


def read_settings(path: str | Path) -> dict:
    """The ``dem:`` block of the settings file, checked, with defaults."""
    block = settings_block(path, "dem", SETTINGS_KEYS)
    base = {"dt": 1e-4, "k_n": 2e5, "L": 10, "n_flow": 100, "n_snap": 60, "seed": 1}
    base.update(block.get("base", {}))
    out = {"e_n": float(block.get("e_n", 0.5)), "angle": float(block.get("angle", 28)),
           "t_final": float(block.get("t_final", 40)), "base": base,
           "dt": [float(x) for x in block.get("dt", [])],
           "k_n": [float(x) for x in block.get("k_n", [])],
           "beds": [dict(b) for b in block.get("beds", [])],
           "n_snap": [int(x) for x in block.get("n_snap", [])],
           "seeds": [int(x) for x in block.get("seeds", [2, 3])]}
    for key in ("dt", "k_n"):
        if any(not x > 0 for x in out[key]):
            raise ValueError(f"{path}: dem.{key}: values must be > 0")
    if any(n < 2 or n * 0.1 > out["t_final"] for n in out["n_snap"] + [base["n_snap"]]):
        raise ValueError(f"{path}: dem.n_snap: 2 .. t_final / 0.1 snapshots")
    for bed in out["beds"]:
        if set(bed) != {"L", "n_flow"}:
            raise ValueError(f"{path}: dem.beds: each bed is {{L: ..., n_flow: ...}}")
    return out


def plan(settings: dict) -> list[Run]:
    """Every run of the study: the base, then each family's variants (no duplicates)."""
    b = settings["base"]

    def run(family, setting, **change):
        args = {**b, **change}
        return Run(family, setting, float(args["dt"]), float(args["k_n"]), int(args["L"]),
                   int(args["n_flow"]), int(args["n_snap"]), int(args["seed"]))

    runs = [run("base", "base")]
    runs += [run("dt", f"dt = {dt:g}", dt=dt) for dt in settings["dt"]]
    runs += [run("k_n", f"k_n = {k:g}, dt = {contact_dt(k):g}", k_n=k, dt=contact_dt(k))
             for k in settings["k_n"]]
    runs += [run("bed", f"L = {bed['L']}, {bed['n_flow']} disks", **bed)
             for bed in settings["beds"]]
    runs += [run("window", f"{n} snapshots", n_snap=n) for n in settings["n_snap"]]
    runs += [run("seed", f"seed {s}", seed=s) for s in settings["seeds"]]
    return runs


def _settle_vars(r: Run) -> dict:
    return {"L": r.L, "n_flow": r.n_flow, "k_n": r.k_n, "dt": contact_dt(r.k_n)}


def _run_dem(args: list[str], knobs: dict, out: Path) -> dict:
    """One DEM run through the runner's CLI (the analysis imports no DEM code), its run.json."""
    variables = [word for key, value in knobs.items() for word in ("--var", f"{key}={value}")]
    done = subprocess.run([sys.executable, "-m", "lammps_inputs", *args, *variables, "--quiet",
                           "--out", str(out)], capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"python -m lammps_inputs {args[0]} failed: {done.stderr.strip()}")
    return read_run_info(out)


def execute(settings: dict, work: Path, say=None) -> list[dict]:
    """Run every planned case (one settled bed per bed key), analyse its last window."""
    from .case import (  # lazy: numba and scipy, only when runs are measured
        CaseSettings,
        analyse_case,
    )

    say = say or (lambda msg: print(msg, file=sys.stderr, flush=True))
    beds: dict[tuple, tuple[Path, float]] = {}
    rows = []
    runs = plan(settings)
    for k, r in enumerate(runs, 1):
        if r.bed_key not in beds:
            bed_dir = work / f"bed_{len(beds)}"
            # the bed is the run's L and n_flow (--var), whatever preset --size names
            info = _run_dem(["settle", "--e-n", str(settings["e_n"]), "--size", "tiny",
                             "--seed", str(r.seed)], _settle_vars(r), bed_dir)
            beds[r.bed_key] = (bed_dir, float(info["run"]["cpu_s"]))
        bed_dir, settle_cpu = beds[r.bed_key]
        out = work / f"run_{k}"
        t_final = settings["t_final"]
        info = _run_dem(["chute", "--bed", str(bed_dir), "--theta", str(settings["angle"]),
                         "--t-final", str(t_final), "--report-times", str(t_final), "--stress"],
                        {"dt": r.dt, "n_snap": r.n_snap}, out)
        tables = analyse_case(out, CaseSettings(snapshots=r.n_snap), progress=lambda _m: None)
        last = tables.layer.sort_values("t").iloc[-1]
        steady = tables.steady.iloc[0]
        row = {"family": r.family, "setting": r.setting, "dt": r.dt, "k_n": r.k_n, "L": r.L,
               "n_flow": r.n_flow, "n_snap": r.n_snap, "seed": r.seed,
               "core_s": float(info["run"]["cpu_s"]) + settle_cpu,
               "I_bulk": float(last["I_bulk"]), "phi_bulk": float(last["phi_bulk"]),
               "v_avg": float(last["v_avg"]),
               "frequency": float(steady.get("com_y_f_peak", math.nan))}
        rows.append(row)
        say(f"[dem accuracy] {k}/{len(runs)} {r.family}: {r.setting}: I_bulk = "
            f"{row['I_bulk']:.4g}, v_avg = {row['v_avg']:.4g}, {row['core_s']:.1f} core-s")
    return rows


def _rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b) if b and math.isfinite(a) and math.isfinite(b) else math.nan


FINEST = {"dt": lambda r: -r["dt"], "k_n": lambda r: r["k_n"],
          "bed": lambda r: r["L"] * r["n_flow"], "window": lambda r: r["n_snap"]}


def errors(rows: list[dict], scene: str) -> list[dict]:
    """Add the errors against each family's finest run and the seed noise floor."""
    base = next(r for r in rows if r["family"] == "base")
    seeds = [base] + [r for r in rows if r["family"] == "seed"]
    noise = {}
    for q in ("I_bulk", "v_avg"):
        values = [r[q] for r in seeds if math.isfinite(r[q])]
        noise[q] = (statistics.stdev(values) / abs(statistics.mean(values))
                    if len(values) >= 2 else math.nan)
    out = []
    for family in ("dt", "k_n", "bed", "window", "seed"):
        members = [base] + [r for r in rows if r["family"] == family]
        finest = (max(members, key=FINEST[family]) if family in FINEST
                  else base)
        for r in members:
            if r is base and family != "seed" and len(members) == 1:
                continue
            row = dict(r, scene=scene, family=family if r is not base else family,
                       setting=r["setting"] if r is not base else f"base ({family})")
            row["error_I_bulk"] = _rel(r["I_bulk"], finest["I_bulk"])
            row["error_phi"] = _rel(r["phi_bulk"], finest["phi_bulk"])
            row["error_v_avg"] = _rel(r["v_avg"], finest["v_avg"])
            row["error_frequency"] = _rel(r["frequency"], finest["frequency"])
            row["noise_I_bulk"] = noise["I_bulk"]
            row["noise_v_avg"] = noise["v_avg"]
            row["finest"] = int(r is finest)
            out.append(row)
    return out


def write_table(rows: list[dict], path: Path) -> None:
    """CSV (atomic); undefined values (a frequency without a peak, a zero reference) are
    written as empty cells."""

    frame = pd.DataFrame(rows, columns=list(COLUMNS))
    write_text_atomic(path, frame.to_csv(index=False, na_rep=""))


def figure(path: str | Path, out: str | Path) -> Path:
    """Error of I_bulk and v_avg against core-seconds per family, the noise floor as a band."""
    import matplotlib  # lazy: matplotlib, only when the figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: matplotlib, only when the figure is drawn

    frame = read_csv_checked(path)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4))
    for ax, q in zip(axes, ("I_bulk", "v_avg"), strict=True):
        for family, rows in frame[frame["family"] != "seed"].groupby("family"):
            rows = rows.sort_values("core_s")
            shown = rows[rows["finest"] == 0]
            ax.plot(shown["core_s"], shown[f"error_{q}"].clip(lower=1e-6), "o-", label=family)
            for _, r in shown.iterrows():
                ax.annotate(r["setting"], (r["core_s"], max(r[f"error_{q}"], 1e-6)), fontsize=6)
        noise = frame[f"noise_{q}"].dropna()
        if len(noise):
            ax.axhline(noise.iloc[0], color="grey", ls="--", label="seed-to-seed spread")
        ax.set(yscale="log", xscale="log", xlabel="core-seconds (settle + chute)",
               ylabel=f"relative error of {q} vs the family's finest run", title=q)
        ax.grid(alpha=0.3, which="both")
    axes[1].legend(fontsize=7)
    fig.tight_layout()

    return save_figure(fig, out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.dem_accuracy",
                                     description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure")
    m.add_argument("--settings", required=True)
    m.add_argument("--out", required=True)
    f = sub.add_parser("figure")
    f.add_argument("csv")
    f.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    try:
        if args.command == "measure":
            settings = read_settings(args.settings)
            check_output_target(args.out)
            with tempfile.TemporaryDirectory(prefix="dem_accuracy.") as tmp:
                rows = execute(settings, Path(tmp))
            scene = f"dem_en{settings['e_n']:g}_theta{settings['angle']:g}"
            write_table(errors(rows, scene), Path(args.out))
        else:
            figure(args.csv, args.out)
    except (ValueError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
