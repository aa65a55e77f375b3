"""Run the LIGGGHTS twin decks (``lammps_inputs/liggghts/``) where their flow differs from the
LAMMPS runner's: the bed and the two-disk collisions.  The chute runs go through
:func:`lammps_inputs.runner.chute` with ``engine='liggghts'``.

The bed: LIGGGHTS 3.8 cannot build the bed of a seed again (its ``random()`` takes only primes
> 10000 and is another generator; no ``delete_atoms random count``), so the bed is LAMMPS's own
for the same (e_n, size, seed), handed over at full precision and settled again by LIGGGHTS
under its own contact model (which builds its own tangential contact history).  That is the
more faithful of the two ways to give both engines "the same bed": the settled packing is the
same to a small fraction of d (recorded as ``resettle_max_displacement``), where a bed built
by LIGGGHTS from the seed would be another random packing, and a chute started straight from
the data file would start without the static friction forces that hold the settled bed.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from chuteflow.atomic_io import write_text_atomic
from chuteflow.dem_files import read_run_info
from chuteflow.dumps import read_dump

from . import contact, liggghts_io
from .engines import get_engine
from .lmp import LammpsRunError, require_outputs, run_lammps
from .params import (
    DeckInputError,
    check_e_n,
    check_overrides,
    check_path,
    check_value,
    deck_knobs,
)
from .run_folders import check_out, run_into, settled_line

#: The LAMMPS bed a LIGGGHTS bed was settled from, kept inside it (when the runner made it).
LAMMPS_BED = "lammps_bed"
#: The LIGGGHTS data file of that bed (read by liggghts/settle.in), kept for the record.
BED_DATA = "bed.data"


def _export_bed(lammps_bed: Path, data: Path, rho_p: float) -> liggghts_io.BedAtoms:
    """LAMMPS bed.restart -> LIGGGHTS data file (via write_data at full precision)."""
    deck = get_engine("liggghts").deck("export_bed.in")
    with tempfile.TemporaryDirectory(prefix="export_bed.") as tmp:
        run_lammps(deck, {"bed": str(check_path(lammps_bed / "bed.restart", "bed")),
                          "out": "bed.lammps.data"}, tmp, label="export bed", progress=False)
        return liggghts_io.write_liggghts_data(Path(tmp) / "bed.lammps.data", data, rho_p)


def _max_displacement(before: liggghts_io.BedAtoms, dump: Path, L: float) -> float:
    """Largest distance (periodic in x) a disk moved between ``before`` and ``dump``."""
    after = read_dump(dump, expected_snapshots=1)
    order = np.argsort(before.atoms[:, 0])
    ids = before.atoms[order, 0]
    if not np.array_equal(ids, after.column("id")[0]):
        raise LammpsRunError(f"{dump}: not the atoms of the bed it was settled from")
    dx = after.column("x")[0] - before.atoms[order, 4]
    dx -= L * np.round(dx / L)
    dy = after.column("y")[0] - before.atoms[order, 5]
    return float(np.hypot(dx, dy).max())


def _check_source(from_bed: Path, e_n: float, size: str, seed: int) -> dict:
    info = read_run_info(from_bed)
    if info.get("kind") != "settle" or info.get("engine", "lammps") != "lammps":
        raise DeckInputError(f"from_bed = {from_bed} is not a LAMMPS settle output folder")
    mine = {"e_n": e_n, "size": size, "seed": seed}
    theirs = {k: info.get(k) for k in mine}
    if theirs != mine:
        raise DeckInputError(f"from_bed = {from_bed} is the bed of {theirs}, not of {mine}")
    return info


def settle(out: str | Path, e_n: float, size: str = "small", seed: int = 1, *, ranks: int = 1,
           overrides: Mapping[str, object] | None = None, progress: bool = True,
           from_bed: str | Path | None = None,
           settle_lammps: Callable[..., dict] | None = None) -> dict:
    """The bed of (e_n, size, seed) settled by LIGGGHTS; writes ``out/`` = bed.restart
    (LIGGGHTS restart), bed.dump, bed.data, log.lammps, run.json and, unless ``from_bed`` (an
    existing LAMMPS bed of the same e_n, size, seed) is given, lammps_bed/ (LAMMPS's settle,
    made by ``settle_lammps``: ``runner.settle``, which calls this function).

    ``overrides`` are the knobs of ../settle.in (all go to the LAMMPS bed; those that
    liggghts/settle.in also has, such as dt, ke_settle and the contact knobs, to LIGGGHTS too).
    """
    engine = get_engine("liggghts")
    out = check_out(out, "settle")
    engine.check_ranks(int(ranks))
    e_n = check_e_n(e_n)
    seed = int(check_value("seed", seed))
    overrides = check_overrides("settle.in", overrides or {})
    launcher = engine.launcher()  # a missing binary is named before anything starts
    source = None if from_bed is None else check_path(Path(from_bed).resolve(), "from_bed")
    if source is not None:
        _check_source(source, e_n, size, seed)
        if overrides:
            raise DeckInputError("--var with from_bed: the bed's knobs are already fixed")
    if source is None and settle_lammps is None:
        raise DeckInputError("a LIGGGHTS bed starts from a LAMMPS bed: give from_bed or "
                             "settle_lammps")
    own_knobs = deck_knobs(engine.deck_key("settle.in"))

    def run(tmp: Path) -> dict:
        lammps_bed = source
        if lammps_bed is None:
            lammps_bed = tmp / LAMMPS_BED
            settle_lammps(lammps_bed, e_n, size, seed, overrides=overrides, progress=progress)
        bed_info = read_run_info(lammps_bed)
        before = _export_bed(lammps_bed, tmp / BED_DATA, bed_info["rho_p"])
        bed_vars = {k: v for k, v in bed_info["variables"].items() if k in own_knobs}
        dt = float(bed_vars.get("dt", own_knobs["dt"]))
        contact_vars = dict(bed_info["contact"])
        variables = {**bed_vars, **{k: repr(float(v)) for k, v in contact_vars.items()},
                     "deckdir": str(check_path(engine.deck_dir, "deckdir")), "out": ".",
                     "bed_data": BED_DATA}
        stats, lines = run_lammps(engine.deck("settle.in"), variables, tmp,
                                  label=f"settle {out.name} (liggghts)", progress=progress,
                                  launcher=launcher)
        require_outputs([tmp / "bed.restart", tmp / "bed.dump"], "settle (liggghts)",
                        tmp / "log.lammps")
        settled = settled_line(lines)
        if int(settled.get("n_flow", -1)) != bed_info["n_flow"]:
            raise LammpsRunError(f"settle (liggghts): expected {bed_info['n_flow']} flowing "
                                 f"disks, LIGGGHTS reports {settled.get('n_flow')}")
        liggghts_io.finish_dump(tmp / "bed.dump", dt, {})
        info = {
            **{k: v for k, v in bed_info.items() if k not in ("run", "settled", "variables")},
            "engine": "liggghts",
            "contact_model": "gran model hooke/stiffness tangential history (LIGGGHTS; "
                             "the L2 law of gran/hooke/history)",
            "lammps_bed": LAMMPS_BED if source is None else str(source),
            "settled_lammps": bed_info["settled"],
            "settled": settled,
            "resettle_max_displacement": _max_displacement(before, tmp / "bed.dump",
                                                           bed_info["L"]),
            "variables": {k: str(v) for k, v in variables.items() if k not in ("deckdir", "out")},
            "run": stats.as_dict(),
        }
        write_text_atomic(tmp / "run.json", json.dumps(info, indent=2, sort_keys=True) + "\n")
        return info

    return run_into(out, run)  # the runner's atomic folder + failed log


def _run_collide(variables: dict[str, object], tmp: str) -> list[str]:
    engine = get_engine("liggghts")
    variables = {**variables, "deckdir": str(check_path(engine.deck_dir, "deckdir")),
                 "out": "."}
    _, lines = run_lammps(engine.deck("collide.in"), variables, tmp, label="collide (liggghts)",
                          progress=False, launcher=engine.launcher())
    return lines


def collide(e_n: float, partner: str = "mobile", *, dt: float = 1e-4,
            k_n: float = contact.K_N_PAPER, n_pairs: int = 8,
            gamma_n: float | None = None) -> np.ndarray:
    """Restitution of ``n_pairs`` head-on collisions with LIGGGHTS (liggghts/collide.in), the
    twin of :func:`lammps_inputs.runner.collide` (same arguments, same gamma_n from e_n)."""
    contact_vars = contact.contact_vars(e_n, dt, k_n=k_n)
    if gamma_n is not None:
        contact_vars["gamma_n"] = gamma_n
    variables: dict[str, object] = {k: repr(float(v)) for k, v in contact_vars.items()}
    variables.update({"frozen": int(partner == "frozen"), "dt": repr(dt),
                      "n_pairs": int(n_pairs)})
    with tempfile.TemporaryDirectory(prefix="collide.") as tmp:
        lines = _run_collide(variables, tmp)
    values = [float(line.split()[2]) for line in lines if line.startswith("RESTITUTION ")]
    if len(values) != n_pairs:
        raise LammpsRunError(f"collide: {len(values)} RESTITUTION lines instead of {n_pairs}")
    return np.array(values)


def spin_inertia_ratio(e_n: float = 0.5, offset: float = 0.5, *, dt: float = 1e-4,
                       n_pairs: int = 4) -> np.ndarray:
    """m r^2 / I of LIGGGHTS's disks, measured per pair of an oblique frictional collision
    (liggghts/collide.in with ``offset``): the contact forces conserve the pair's angular
    momentum, so the orbital part it loses over the spin it gains is I (m r^2 / I = 2 for a
    disk, 2.5 for a sphere)."""
    contact_vars = contact.contact_vars(e_n, dt)
    variables: dict[str, object] = {k: repr(float(v)) for k, v in contact_vars.items()}
    variables.update({"frozen": 0, "dt": repr(dt), "n_pairs": int(n_pairs),
                      "offset": repr(float(offset))})
    with tempfile.TemporaryDirectory(prefix="spin.") as tmp:
        _run_collide(variables, tmp)
        states = [read_dump(Path(tmp) / f"{name}.dump", required=("id", "mass", "radius"),
                            expected_snapshots=1) for name in ("initial", "final")]

    def per_pair(dump, name: str) -> np.ndarray:
        return dump.column(name)[0].reshape(n_pairs, 2)  # ids 2k-1, 2k collide

    def orbital(dump) -> np.ndarray:
        x, y, vx, vy, m = (per_pair(dump, c) for c in ("x", "y", "vx", "vy", "mass"))
        return (m * (x * vy - y * vx)).sum(axis=1)

    before, after = states
    spin = per_pair(after, "omegaz").sum(axis=1) - per_pair(before, "omegaz").sum(axis=1)
    inertia = (orbital(before) - orbital(after)) / spin
    mass, radius = per_pair(after, "mass")[:, 0], per_pair(after, "radius")[:, 0]
    return mass * radius**2 / inertia
