"""DEM accuracy against cost: prints three tables, measured side by side in one run.

1. Output overhead: atom-steps/s of a bare chute run (no series, dumps or chunks) against the
   same run with the default outputs, without the dense density profile (density_series.dat,
   for h_bulk(t)) and with every output on (stress + chunks).  The run is
   12 time units with windows ending at 6 and 12, so every step is inside a dump window: the
   worst case (a real case dumps only 6 of every report interval).
2. Concurrency on two cores: one case alone, two cases side by side, one case on mpirun -np 2.
3. The base-strip slip columns (v_slip, n_slip of series.dat): the default chute deck against
   a copy of the decks without the two columns, same bed, same variables, run by LAMMPS
   directly (the runner would refuse a series.dat without them), interleaved in ABBA order,
   paired ratio; once at the default series_dt and once with a row every step, where the
   columns are evaluated 1000 times as often (their cost per evaluation, above the noise).
4. Time step (0.5, 1, 2 x 1e-4) and stiffness (k_n = 2e4, 2e5, 2e6, with dt scaled to keep
   about 50 steps per contact) against the bulk I and phi of the small bed at 28 deg, from the
   analysis package (analysis.case), and the wall time per simulated time unit.  The small bed
   is still accelerating at t = 40, so this compares the flow at equal time, not the steady
   state; a second bed seed shows the realisation-to-realisation spread.
5. Flow speed and neighbour skin: the small bed at 38 deg set sliding at v (0-300 sqrt(g d),
   a steep case's speeds: 34 deg reaches about 80, 38 deg 150 by t = 2000 and about 200
   steady) for a few time units, no outputs, on copies of the decks with the skin a variable;
   atom-steps per CPU second and time steps per neighbour-list build, ABBA-interleaved. The
   list is rebuilt when a disk has moved half the skin, so a fast bed rebuilds more often.

Usage: python benchmarks/dem_cost.py [--workdir DIR] [--quick] [--tables 1,2,3,4,5]
       [--bed SMALL_BED]   (a few minutes on 2 cores; --bed: an existing small e_n = 0.5 bed,
       used by tables 1-3 instead of settling one)
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from lammps_inputs.engines import get_engine
from lammps_inputs.lmp import DECK_DIR, run_lammps
from lammps_inputs.runner import _plan_chute, chute, settle

#: table 5: the deck's neighbour line, and the fix after which the bed is set sliding
SKIN_LINE = "neighbor      0.2 bin"
SLIDE_AFTER = "fix      2d all enforce2d"
#: the series columns table 3 takes out of a copy of chute.in, and the title names with them
SLIP_FIX_COLUMNS = " v_slip_vx v_slip_n"
SLIP_TITLE_NAMES = " v_slip n_slip"


def _table(title: str, header: list[str], rows: list[list[object]]) -> None:
    print(f"\n### {title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join(" --- " for _ in header) + "|")
    for row in rows:
        cells = [f"{c:.4g}" if isinstance(c, float) else str(c) for c in row]
        print("| " + " | ".join(cells) + " |")
    sys.stdout.flush()


def _chute(out: Path, bed: Path, **kwargs) -> dict:
    return chute(out, bed, progress=False, **kwargs)


def overhead(work: Path, bed: Path, repeats: int) -> None:
    modes = {
        "bare (outputs=0)": {"overrides": {"outputs": 0}},
        "series + dumps, no density_series": {"overrides": {"density_series": 0}},
        "default outputs (series + density_series + dumps)": {},
        "all outputs (+ stress, chunks)": {"stress": True, "chunks": True},
    }
    rates: dict[str, list[float]] = {name: [] for name in modes}
    for k in range(repeats):  # interleaved, so drifting machine load hits every mode alike
        for i, (name, extra) in enumerate(modes.items()):
            info = _chute(work / f"overhead_{k}_{i}", bed,
                          theta=28, t_final=12, report_times=[6, 12], **extra)
            rates[name].append((info["run"]["atom_steps_per_s"],
                                info["run"]["atom_steps_per_cpu_s"]))
    base_wall = statistics.median(r[0] for r in rates["bare (outputs=0)"])
    base_cpu = statistics.median(r[1] for r in rates["bare (outputs=0)"])
    rows = []
    no_density = rates["series + dumps, no density_series"]
    for name, values in rates.items():
        wall = statistics.median(r[0] for r in values)
        cpu = statistics.median(r[1] for r in values)
        rows.append([name, wall / 1e6, f"{100 * (base_wall / wall - 1):+.1f} %", cpu / 1e6,
                     f"{100 * (base_cpu / cpu - 1):+.1f} %"])
    # the density profile alone: paired ratio, run k with and without it back to back
    default = rates["default outputs (series + density_series + dumps)"]
    paired = [a[1] / b[1] - 1 for a, b in zip(no_density, default, strict=True)]
    rows.append(["density_series alone (CPU, paired median)", "", "", "",
                 f"{100 * statistics.median(paired):+.1f} %"])
    _table("1. Output overhead (small bed, 28 deg, 12 time units, all inside dump windows, "
           f"median of {repeats}; per CPU second is robust to a shared machine)",
           ["run", "M atom-steps/s (wall)", "cost (wall)", "M atom-steps per CPU s",
            "cost (CPU)"], rows)


def concurrency(work: Path, bed: Path) -> None:
    args = {"theta": 28, "t_final": 12, "report_times": [6, 12]}
    start = time.monotonic()
    alone = _chute(work / "conc_alone", bed, **args)
    wall_alone = time.monotonic() - start
    start = time.monotonic()
    with ThreadPoolExecutor(max_workers=2) as pool:
        pair = list(pool.map(lambda k: _chute(work / f"conc_pair{k}", bed, **args), (0, 1)))
    wall_pair = time.monotonic() - start
    start = time.monotonic()
    mpi = _chute(work / "conc_np2", bed, ranks=2, **args)
    wall_mpi = time.monotonic() - start
    r_alone = alone["run"]["atom_steps_per_s"] / 1e6
    r_pair = [p["run"]["atom_steps_per_s"] / 1e6 for p in pair]
    r_mpi = mpi["run"]["atom_steps_per_s"] / 1e6
    _table("2. Two cores: one case, two cases side by side, one case on two MPI ranks",
           ["layout", "wall s", "M atom-steps/s per case", "total M atom-steps/s",
            "throughput vs one case"],
           [["1 case, 1 rank", wall_alone, r_alone, r_alone, "1.00x"],
            ["2 cases, 1 rank each", wall_pair, statistics.mean(r_pair), sum(r_pair),
             f"{2 * wall_alone / wall_pair:.2f}x"],
            ["1 case, mpirun -np 2", wall_mpi, r_mpi, r_mpi, f"{wall_alone / wall_mpi:.2f}x"]])


def _deck_copies(work: Path) -> dict[str, Path]:
    """Two copies of the LAMMPS decks: as they are, and chute.in without the slip columns."""
    folders = {}
    for name, strip in (("with v_slip, n_slip (default)", False), ("without", True)):
        folder = work / f"decks_{'without' if strip else 'with'}_slip"
        folder.mkdir(parents=True, exist_ok=True)
        for deck in DECK_DIR.glob("*.in"):
            text = deck.read_text()
            if strip and deck.name == "chute.in":
                cut = text.replace(SLIP_FIX_COLUMNS, "", 1).replace(SLIP_TITLE_NAMES, "", 1)
                if cut.count("\n") != text.count("\n") or len(text) - len(cut) != len(
                        SLIP_FIX_COLUMNS) + len(SLIP_TITLE_NAMES):
                    raise RuntimeError("chute.in's series fix changed: update SLIP_FIX_COLUMNS")
                text = cut
            (folder / deck.name).write_text(text)
        folders[name] = folder
    return folders


def _paired(rates: dict[str, list[tuple[float, float]]], k: int) -> list[float]:
    """Per pair: rate without the columns / rate with them - 1 (the columns' cost)."""
    with_cols, without = rates.values()
    return [b[k] / a[k] - 1 for a, b in zip(with_cols, without, strict=True)]


def slip_column_cost(work: Path, bed: Path, repeats: int, t_final: float = 12.0) -> None:
    """Table 3: the cost of the two slip columns, paired runs with and without them; once at
    the default series_dt (the real cost) and once with a series row every step (the columns
    evaluated 1000 times as often: the cost per evaluation, resolved above the noise)."""
    eng = get_engine("lammps")
    decks = _deck_copies(work)
    rows = []
    for label, series_dt, t_end in (("series_dt = 0.1 (default)", None, t_final),
                                    ("series_dt = dt (every step)", 1e-4, 6.0)):
        overrides = {} if series_dt is None else {"series_dt": series_dt}
        plan = _plan_chute(eng, bed.resolve(), 28.0, t_end, sorted({6.0, t_end}), False, False,
                           overrides)
        rates: dict[str, list[tuple[float, float]]] = {name: [] for name in decks}
        for k in range(repeats):  # ABBA: neither arm always runs first
            order = list(decks.items()) if k % 2 == 0 else list(decks.items())[::-1]
            for i, (name, folder) in enumerate(order):
                run_dir = work / f"slip_cost_{series_dt}_{k}_{i}"
                (run_dir / "dumps").mkdir(parents=True)
                variables = {**plan.variables, "deckdir": str(folder)}
                stats, _ = run_lammps(folder / "chute.in", variables, run_dir, progress=False,
                                      launcher=eng.launcher())
                rates[name].append((stats.atom_steps_per_s, stats.atom_steps_per_cpu_s))
        for name, values in rates.items():
            rows.append([label, name, statistics.median(r[0] for r in values) / 1e6,
                         statistics.median(r[1] for r in values) / 1e6, ""])
        cost = _paired(rates, 1)
        rows.append([label, "cost of the columns (CPU, paired)", "", "",
                     f"{100 * statistics.median(cost):+.2f} % (pairs {100 * min(cost):+.1f} "
                     f".. {100 * max(cost):+.1f} %)"])
    _table(f"3. Slip columns v_slip, n_slip of series.dat (small bed, 28 deg, default outputs, "
           f"median of {repeats} ABBA-interleaved pairs, run by LAMMPS on copies of the decks)",
           ["series", "decks", "M atom-steps/s (wall)", "M atom-steps per CPU s",
            "cost: median (range)"], rows)


def _speed_decks(work: Path) -> Path:
    """A copy of the decks whose chute.in takes the skin (``skin``) and sets the flowing disks
    sliding at ``v_slide`` along x before the run."""
    folder = work / "decks_speed"
    folder.mkdir(parents=True, exist_ok=True)
    for deck in DECK_DIR.glob("*.in"):
        text = deck.read_text()
        if deck.name == "chute.in":
            if text.count(SKIN_LINE) != 1 or text.count(SLIDE_AFTER) != 1:
                raise RuntimeError("chute.in's neighbor line or enforce2d fix changed: update "
                                   "SKIN_LINE / SLIDE_AFTER")
            text = text.replace(SKIN_LINE, "neighbor      ${skin} bin").replace(
                SLIDE_AFTER, SLIDE_AFTER + "\nvelocity flow set ${v_slide} NULL NULL units box")
        (folder / deck.name).write_text(text)
    return folder


def _neighbour_builds(log: Path) -> int:
    """The last 'Neighbor list builds = N' of a LAMMPS log."""
    builds = [line for line in log.read_text().splitlines()
              if line.startswith("Neighbor list builds")]
    if not builds:
        raise RuntimeError(f"{log}: no 'Neighbor list builds' line")
    return int(builds[-1].split("=")[1])


def speed_cost(work: Path, bed: Path, repeats: int, t_final: float,
               speeds=(0.0, 50.0, 100.0, 200.0, 300.0), skins=(0.2, 0.5)) -> None:
    """Table 5: atom-steps per CPU second against the bed's speed, for two skins."""
    eng = get_engine("lammps")
    folder = _speed_decks(work)
    plan = _plan_chute(eng, bed.resolve(), 38.0, t_final, [t_final], False, False,
                       {"outputs": 0})
    runs = [(skin, v) for skin in skins for v in speeds]
    rates: dict[tuple[float, float], list[tuple[float, float]]] = {r: [] for r in runs}
    for k in range(repeats):  # ABBA: drifting load hits every setting alike
        for skin, v in runs if k % 2 == 0 else runs[::-1]:
            run_dir = work / f"speed_{skin:g}_{v:g}_{k}"
            (run_dir / "dumps").mkdir(parents=True)
            variables = {**plan.variables, "deckdir": str(folder), "skin": skin,
                         "v_slide": v}
            stats, _ = run_lammps(folder / "chute.in", variables, run_dir, progress=False,
                                  launcher=eng.launcher())
            builds = _neighbour_builds(run_dir / "log.lammps")
            rates[(skin, v)].append((stats.atom_steps_per_cpu_s, stats.steps / max(builds, 1)))
    base = statistics.median(r[0] for r in rates[(skins[0], speeds[0])])
    rows = []
    for (skin, v), values in rates.items():
        cpu = statistics.median(r[0] for r in values)
        rows.append([f"{skin:g}", f"{v:g}", cpu / 1e6, statistics.median(r[1] for r in values),
                     f"{cpu / base:.2f}"])
    _table(f"5. Flow speed and neighbour skin (small bed at 38 deg set sliding at v, "
           f"{t_final:g} time units, no outputs, median of {repeats} ABBA runs)",
           ["skin (d)", "v (sqrt(g d))", "M atom-steps per CPU s", "steps per list build",
            f"rate / (skin {skins[0]:g}, v {speeds[0]:g})"], rows)


def sensitivity(work: Path, beds: dict[tuple[float, int], Path], t_final: float) -> None:
    from analysis.case import (  # lazy: numba and scipy, only for this table
        CaseSettings,
        analyse_case,
    )

    cases = [  # (label, k_n, bed seed, dt)
        ("dt = 0.5e-4", 2e5, 1, 5e-5),
        ("dt = 1e-4 (deck default)", 2e5, 1, 1e-4),
        ("dt = 2e-4", 2e5, 1, 2e-4),
        ("k_n = 2e4, dt = 2.5e-4", 2e4, 1, 2.5e-4),
        ("k_n = 2e6, dt = 2.5e-5", 2e6, 1, 2.5e-5),
        ("default, other bed seed", 2e5, 2, 1e-4),
    ]
    report = [t for t in (t_final - 20, t_final - 10, t_final) if t >= 6]
    rows = []
    for label, k_n, seed, dt in cases:
        out = work / f"sens_k{k_n:g}_s{seed}_dt{dt:g}"
        info = _chute(out, beds[(k_n, seed)], theta=28, t_final=t_final, report_times=report,
                      stress=True, overrides={"dt": dt})  # P (so I) needs the contact stress
        tables = analyse_case(out, CaseSettings(), progress=lambda _msg: None)
        last = tables.layer.sort_values("t").iloc[-1]
        rows.append([label, float(last["I_bulk"]), float(last["phi_bulk"]),
                     float(last["v_avg"]), info["run"]["wall_s"] / t_final,
                     info["run"]["atom_steps_per_s"] / 1e6])
    _table(f"4. Time step and stiffness: small bed, e_n = 0.5, 28 deg, window ending at "
           f"t = {t_final:g} (analysis.case bulk 0.2-0.8 h)",
           ["case", "I_bulk", "phi_bulk", "v_avg", "wall s per time unit",
            "M atom-steps/s"], rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument("--quick", action="store_true", help="fewer repeats, shorter runs")
    parser.add_argument("--tables", default="1,2,3,4,5", help="which tables (comma separated)")
    parser.add_argument("--bed", type=Path, default=None,
                        help="an existing small e_n = 0.5 bed for tables 1-3 (else settled)")
    args = parser.parse_args()
    tables = {int(t) for t in args.tables.split(",")}
    with tempfile.TemporaryDirectory(prefix="dem_cost.") as tmp:
        work = args.workdir or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        start = time.monotonic()
        beds = {(2e5, 1): args.bed} if args.bed else {}
        wanted = ((2e5, 1), (2e5, 2), (2e4, 1), (2e6, 1)) if 4 in tables else ((2e5, 1),)
        for k_n, seed in (key for key in wanted if key not in beds):
            dt = {2e4: 2.5e-4, 2e5: 1e-4, 2e6: 2.5e-5}[k_n]
            out = work / f"bed_k{k_n:g}_s{seed}"
            info = settle(out, e_n=0.5, size="small", seed=seed, progress=False,
                          overrides={"k_n": k_n, "dt": dt})
            beds[(k_n, seed)] = out
            print(f"settled small bed k_n = {k_n:g}, seed {seed}: t = {info['settled']['time']:g},"
                  f" h_max = {info['settled']['h_max']:.3g}, wall {info['run']['wall_s']:.1f} s",
                  file=sys.stderr)
        if 1 in tables:
            overhead(work, beds[(2e5, 1)], repeats=1 if args.quick else 3)
        if 2 in tables:
            concurrency(work, beds[(2e5, 1)])
        if 3 in tables:
            slip_column_cost(work, beds[(2e5, 1)], repeats=2 if args.quick else 5)
        if 4 in tables:
            sensitivity(work, beds, t_final=20 if args.quick else 40)
        if 5 in tables:
            speed_cost(work, beds[(2e5, 1)], repeats=2 if args.quick else 4,
                       t_final=6.0 if args.quick else 10.0)
        print(f"\n(total benchmark wall time {time.monotonic() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
