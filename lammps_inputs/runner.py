"""Run the decks: settle a bed once, tilt it per angle, and measure the restitution.

Every output folder is written through :func:`chuteflow.atomic_io.atomic_directory`: LAMMPS
writes into a hidden temporary sibling folder that replaces ``out`` only when the run succeeded
and every documented output is there, so a failed, cancelled (SIGTERM, SIGINT) or killed run
leaves nothing finished-looking behind.  Run by hand, the previous good ``out`` then stays as it
was; under Snakemake it is gone already, because Snakemake deletes a job's outputs before it
runs the job.  A failed run's log is kept beside ``out`` as ``<out>.failed.log``, which the
next successful run of the case removes; the temporary folder of a runner killed with SIGKILL
is removed by the next run of the case, and LAMMPS ends with its runner (:mod:`.guard`).

Every input (arguments, ``--var``, the bed's run.json, the output folder) is checked before
LAMMPS starts; a bad one raises :class:`DeckInputError` naming it.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from chuteflow.dem_files import DENSITY_SERIES, RUN_INFO, SERIES, read_run_info
from chuteflow.observables import SERIES_COLUMNS
from chuteflow.readers import read_text_checked

from . import contact, liggghts_runner
from .engines import ENGINES, get_engine
from .lmp import DECK_DIR, LammpsRunError, RunStats, require_outputs, run_lammps
from .params import (
    CONTACT,
    DeckInputError,
    check_e_n,
    check_overrides,
    check_path,
    check_report_times,
    check_size,
    check_theta,
    check_value,
    deck_knobs,
    format_time,
    is_multiple,
)
from .run_folders import check_out, run_into, settled_line, write_json

#: Profiles start at y = 0, the top of the base, in the dumps' own coordinates.
Y_ORIGIN = 0.0
Y_ORIGIN_DEFINITION = "top of the base: base disk centres on y = -d_base/2, radius d_base/2"


def _contact_vars(e_n: float, dt: float, **kwargs: float) -> dict[str, float]:
    try:
        return contact.contact_vars(e_n, dt, **kwargs)
    except ValueError as err:
        raise DeckInputError(str(err)) from None


def _check_ranks(ranks: int) -> int:
    if int(ranks) != ranks or ranks < 1:
        raise DeckInputError(f"np (MPI ranks) = {ranks} must be a whole number >= 1")
    return int(ranks)


def _knob(values: Mapping[str, object], defaults: Mapping[str, str], key: str) -> float:
    return check_value(key, values.get(key, defaults[key]))


@dataclass
class SettlePlan:
    """A settle run, every input checked: the deck variables and the bed it must build."""

    variables: dict[str, object]
    contact_vars: dict[str, float]
    k_n: float
    dt: float
    L: float
    d_base: float
    n_flow: int
    seed: int


def _plan_settle(e_n: float, size: str, seed: int, overrides: Mapping[str, object]
                 ) -> SettlePlan:
    """Check the bed size, the knobs and the settle times; the deck variables of the run
    (the contact model from ``e_n``, ``k_n``, ``k_t`` and the time step)."""
    variables: dict[str, object] = dict(check_size(size))
    overrides = check_overrides("settle.in", overrides)
    variables.update(overrides)
    defaults = deck_knobs("settle.in")
    dt = _knob(variables, defaults, "dt")
    k_n = _knob(variables, defaults, "k_n")
    k_t = check_value("k_t", variables.get("k_t", contact.K_T_OVER_K_N * k_n))
    gamma_t = _knob(variables, defaults, "gamma_t")
    friction = _knob(variables, defaults, "friction")
    L = _knob(variables, defaults, "L")
    d_base = _knob(variables, defaults, "d_base")
    if L < 2 * d_base:
        raise DeckInputError(f"L = {L:g} must be at least 2 d_base = {2 * d_base:g}")
    check_every = _knob(variables, defaults, "check_every")
    if check_every < dt * (1 - 1e-9):
        raise DeckInputError(f"check_every = {check_every:g} must be at least dt = {dt:g}")
    t_min, t_max = (_knob(variables, defaults, k) for k in ("t_settle_min", "t_settle_max"))
    if t_max <= t_min:
        raise DeckInputError(f"t_settle_max = {t_max:g} must be greater than t_settle_min = "
                             f"{t_min:g}")
    contact_vars = _contact_vars(e_n, dt, k_n=k_n, k_t=k_t, gamma_t=gamma_t)
    contact_vars["friction"] = friction
    variables.update({k: repr(float(v)) for k, v in contact_vars.items()})
    variables.update({"seed": seed, "deckdir": str(check_path(DECK_DIR, "deckdir")),
                      "out": "."})
    n_flow = int(_knob(variables, defaults, "n_flow"))
    return SettlePlan(variables, contact_vars, k_n, dt, L, d_base, n_flow, seed)


def _settle_info(plan: SettlePlan, e_n: float, size: str, settled: dict[str, float],
                 stats: RunStats) -> dict:
    """The run.json of a settled bed."""
    contact_vars, variables = plan.contact_vars, plan.variables
    k_n, dt, L, d_base, n_flow = plan.k_n, plan.dt, plan.L, plan.d_base, plan.n_flow
    return {
        "kind": "settle",
        "engine": "lammps",
        "e_n": e_n,
        "size": size,
        "seed": plan.seed,
        "contact": contact_vars,
        "contact_model": "gran/hooke/history (Silbert et al. 2001, L2)",
        "e_n_guarantee": "phase-averaged restitution of two mobile mean disks at dt",
        "e_n_frozen_partner": float(contact.restitution_discrete(
            contact_vars["gamma_n"], k_n, contact.disk_mass(), dt).mean()),
        "dt": dt,
        "L": L,
        "n_flow": n_flow,
        "n_base": int(math.floor(L / d_base)),
        "d_base": d_base,
        "rho_p": contact.RHO_P,
        "y_origin": Y_ORIGIN,
        "y_origin_definition": Y_ORIGIN_DEFINITION,
        "variables": {k: str(v) for k, v in variables.items() if k not in ("deckdir", "out")},
        "settled": settled,
        "run": stats.as_dict(),
    }


def settle(out: str | Path, e_n: float, size: str = "small", seed: int = 1, *, ranks: int = 1,
           overrides: Mapping[str, object] | None = None, progress: bool = True,
           engine: str | None = None, from_bed: str | Path | None = None) -> dict:
    """Build and settle a bed (settle.in); write ``out/`` = bed.restart, bed.dump, log, run.json.

    ``overrides`` sets further deck knobs (``--var``); the contact model follows from ``e_n``,
    ``k_n`` (default 2e5, k_t = 2/7 k_n unless given) and the time step ``dt``.  ``engine =
    'liggghts'``: the same bed settled again by LIGGGHTS (``liggghts_runner.settle``; ``from_bed``
    = an existing LAMMPS bed to start from).
    """
    if get_engine(engine).name == "liggghts":
        return liggghts_runner.settle(out, e_n, size, seed, ranks=ranks, overrides=overrides,
                                      progress=progress, from_bed=from_bed,
                                      settle_lammps=settle)
    if from_bed is not None:
        raise DeckInputError("from_bed is for engine = 'liggghts' (LAMMPS builds its own bed)")
    ranks = _check_ranks(ranks)
    e_n = check_e_n(e_n)
    seed_value = check_value("seed", seed)
    plan = _plan_settle(e_n, size, int(seed_value), overrides or {})
    out = check_out(out, "settle")
    variables, n_flow = plan.variables, plan.n_flow

    def run(tmp: Path) -> dict:
        stats, lines = run_lammps(DECK_DIR / "settle.in", variables, tmp, ranks=ranks,
                                  label=f"settle {out.name}", progress=progress)
        require_outputs([tmp / "bed.restart", tmp / "bed.dump"], "settle", tmp / "log.lammps")
        settled = settled_line(lines)
        if int(settled.get("n_flow", -1)) != n_flow:
            raise LammpsRunError(f"settle: expected {n_flow} flowing disks, LAMMPS reports "
                                 f"{settled.get('n_flow')}\n" + "\n".join(lines[-20:]))
        info = _settle_info(plan, e_n, size, settled, stats)
        write_json(tmp / RUN_INFO, info)
        return info

    return run_into(out, run)


def read_bed(bed: Path) -> dict:
    """What chute needs of a settled bed's run.json, each value checked (bed.restart too)."""
    info = read_run_info(bed, "settle")
    path = bed / RUN_INFO
    contact_info = info.get("contact")
    missing = [k for k in ("e_n", "contact", "n_flow", "L", "n_base", "d_base", "rho_p")
               if k not in info]
    missing += [f"contact.{k}" for k in ("k_n", "k_t", "gamma_t", "friction")
                if isinstance(contact_info, dict) and k not in contact_info]
    if missing:
        raise DeckInputError(f"{path} lacks {', '.join(missing)}: settle the bed again")
    if not isinstance(contact_info, dict):
        raise DeckInputError(f"{path}: contact = {contact_info!r} is not a mapping")
    try:
        checked = {"e_n": check_e_n(info["e_n"])}
        checked |= {k: check_value(k, info[k]) for k in ("n_flow", "L", "d_base")}
        checked["contact"] = {k: check_value(k, contact_info[k])
                              for k in ("k_n", "k_t", "gamma_t", "friction")}
        for key in ("n_base", "rho_p"):
            checked[key] = check_value(key, info[key])
            if checked[key] <= 0:
                raise DeckInputError(f"{key} = {info[key]} must be > 0")
        if checked["n_base"] != int(checked["n_base"]):
            raise DeckInputError(f"n_base = {info['n_base']} must be a whole number")
    except DeckInputError as err:
        raise DeckInputError(f"{path}: {err}") from None
    if not (bed / "bed.restart").is_file():
        raise DeckInputError(f"bed = {bed} is not a settle output folder (no bed.restart)")
    checked["n_flow"], checked["n_base"] = int(checked["n_flow"]), int(checked["n_base"])
    checked["engine"] = info.get("engine", "lammps")
    if checked["engine"] not in ENGINES:
        raise DeckInputError(f"{path}: engine = {checked['engine']!r} is not one of "
                             f"{', '.join(ENGINES)}")
    return checked


def _count_snapshots(path: Path) -> int:
    marker = b"ITEM: TIMESTEP"
    with path.open("rb") as handle:
        return sum(block.count(marker) for block in iter(lambda: handle.read(1 << 22), b""))


def _check_series(path: Path, t_final: float, series_dt: float, n_flow: int) -> None:
    """Rows every series_dt up to t_final, finite, all n_flow disks: every declared column
    (``chuteflow.observables``) named by the header, each found by its name."""
    header = read_text_checked(path, "series").partition("\n")[0]
    names = header[1:].split() if header.startswith("#") else []
    missing = [name for name in SERIES_COLUMNS if name not in names]
    if missing:
        raise LammpsRunError(f"{path.name}: first line {header.strip()!r} does not name the "
                             f"column(s) {' '.join(missing)}")
    try:
        data = np.loadtxt(path, comments="#", ndmin=2)
    except ValueError as err:
        raise LammpsRunError(f"{path.name}: unreadable rows ({err})") from None
    n_expected = int(round(t_final / series_dt)) + 1
    if data.shape[0] == 0 or data.shape[1] != len(names):
        raise LammpsRunError(f"{path.name}: {data.shape[0]} rows of {data.shape[1]} columns, "
                             f"the header names {len(names)}")
    time, counted = data[:, names.index("time")], data[:, names.index("n_flow")]
    problems = []
    if data.shape[0] != n_expected:
        problems.append(f"{data.shape[0]} rows instead of {n_expected}")
    elif not math.isclose(time[-1], t_final, rel_tol=1e-9, abs_tol=1e-9):
        problems.append(f"last time {time[-1]:g} instead of {t_final:g}")
    if not np.isfinite(data).all():
        problems.append("non-finite values")
    if (counted != n_flow).any():
        problems.append(f"n_flow differs from {n_flow} (atoms lost)")
    if problems:
        raise LammpsRunError(f"{path.name}: " + "; ".join(problems))


def _check_density_series(path: Path, t_final: float, series_dt: float, n_flow: int) -> None:
    """One ave/chunk block per series row, each counting every flowing disk."""
    heads = [line.split() for line in read_text_checked(path, "density series").splitlines()
             if line and not line.startswith(("#", " "))]
    n_expected = int(round(t_final / series_dt)) + 1
    problems = []
    if len(heads) != n_expected:
        problems.append(f"{len(heads)} profiles instead of {n_expected}")
    lost = [h[0] for h in heads if len(h) != 3 or not _counts(h[2], n_flow)]
    if lost:
        problems.append(f"{len(lost)} profiles (first at step {lost[0]}) do not count all "
                        f"{n_flow} flowing disks: raise density_ymax")
    if problems:
        raise LammpsRunError(f"{path.name}: " + "; ".join(problems))


def _counts(word: str, n_flow: int) -> bool:
    try:
        return float(word) == n_flow
    except ValueError:
        return False


@dataclass
class ChutePlan:
    """A chute run, every input checked: the deck variables and what the run must write."""

    bed_info: dict
    defaults: dict[str, str]
    variables: dict[str, object]
    contact_vars: dict[str, float]
    dt: float
    n_snap: int
    snap_dt: float
    series_dt: float
    times: list[float]
    names: list[str]
    outputs: bool
    density: bool
    dumps: dict[str, str]

    def knob(self, key: str) -> float:
        return _knob(self.variables, self.defaults, key)


def _plan_chute(eng, bed: Path, theta: float, t_final: float, report_times: Iterable[float],
                stress: bool, chunks: bool, overrides: Mapping[str, object]) -> ChutePlan:
    """Check the bed and the time grid; the deck variables of the run (contact from the bed,
    gamma_n recomputed for this run's time step)."""
    overrides = check_overrides(eng.deck_key("chute.in"), overrides)
    fixed = sorted(set(overrides) & set(CONTACT))
    if fixed:
        raise DeckInputError(f"--var {', '.join(fixed)}: the contact model belongs to the bed "
                             "(it was settled with it); settle a new bed with these --var")
    bed_info = read_bed(bed)
    if bed_info["engine"] != eng.name:
        raise DeckInputError(f"bed = {bed} was settled by {bed_info['engine']}, whose restart "
                             f"{eng.name} cannot read: settle it with --engine {eng.name}")
    defaults = deck_knobs(eng.deck_key("chute.in"))
    variables: dict[str, object] = dict(overrides)
    dt = _knob(variables, defaults, "dt")
    n_snap = int(_knob(variables, defaults, "n_snap"))
    snap_dt = _knob(variables, defaults, "snap_dt")
    series_dt = _knob(variables, defaults, "series_dt")
    if not is_multiple(series_dt, dt):
        raise DeckInputError(f"series_dt = {series_dt} must be a whole multiple of dt = {dt}")
    if not is_multiple(t_final, dt):
        raise DeckInputError(f"t_final = {t_final} must be a whole multiple of dt = {dt}")
    times = check_report_times(report_times, t_final, n_snap, snap_dt, dt)
    bed_contact = bed_info["contact"]
    contact_vars = _contact_vars(bed_info["e_n"], dt, k_n=bed_contact["k_n"],
                                 k_t=bed_contact["k_t"], gamma_t=bed_contact["gamma_t"])
    contact_vars["friction"] = bed_contact["friction"]
    variables.update({k: repr(float(v)) for k, v in contact_vars.items()})
    names = [format_time(t) for t in times]
    variables.update({
        "deckdir": str(check_path(eng.deck_dir, "deckdir")), "out": ".",
        "bed": str(bed / "bed.restart"), "theta": repr(theta), "t_final": repr(t_final),
        "report_times": names, "stress": int(stress), "chunks": int(chunks),
    })
    with_outputs = int(_knob(variables, defaults, "outputs")) != 0
    with_density = with_outputs and int(_knob(variables, defaults, "density_series")) != 0
    dumps = {name: f"dumps/window_t{name}.lammpstrj" for name in names} if with_outputs else {}
    return ChutePlan(bed_info, defaults, variables, contact_vars, dt, n_snap, snap_dt,
                     series_dt, times, names, with_outputs, with_density, dumps)


def _check_chute_outputs(tmp: Path, plan: ChutePlan, t_final: float, chunks: bool) -> None:
    """Every documented output is there and complete (series rows, all disks, snapshots)."""
    n_flow = plan.bed_info["n_flow"]
    expected = [tmp / SERIES, *(tmp / p for p in plan.dumps.values())]
    if plan.density:
        expected.append(tmp / DENSITY_SERIES)
    if chunks:
        expected.append(tmp / "chunks.dat")
    if plan.outputs:  # outputs = 0 is the bare baseline of benchmarks/dem_cost.py
        require_outputs(expected, "chute", tmp / "log.lammps")
        _check_series(tmp / SERIES, t_final, plan.series_dt, n_flow)
        if plan.density:
            _check_density_series(tmp / DENSITY_SERIES, t_final, plan.series_dt, n_flow)
    for name, rel in plan.dumps.items():
        found = _count_snapshots(tmp / rel)
        if found != plan.n_snap:
            raise LammpsRunError(f"{rel}: {found} snapshots instead of {plan.n_snap} "
                                 f"(T = {name})")


def _chute_info(engine: str, plan: ChutePlan, bed: Path, theta: float, t_final: float,
                stress: bool, chunks: bool, stats: RunStats) -> dict:
    """The run.json of a chute run."""
    bed_info, variables = plan.bed_info, plan.variables
    return {
        "kind": "chute",
        "engine": engine,
        "theta": theta,
        "e_n": bed_info["e_n"],
        "bed": str(bed),
        "contact": plan.contact_vars,
        "dt": plan.dt,
        "t_final": t_final,
        "report_times": plan.times,
        "dumps": plan.dumps,
        "density_series": DENSITY_SERIES if plan.density else None,
        "n_snap": plan.n_snap,
        "snap_dt": plan.snap_dt,
        "series_dt": plan.series_dt,
        "outputs": plan.outputs,
        "stress": bool(stress),
        "chunks": bool(chunks),
        "L": bed_info["L"],
        "n_flow": bed_info["n_flow"],
        "n_base": bed_info["n_base"],
        "d_base": bed_info["d_base"],
        "rho_p": bed_info["rho_p"],
        "y_origin": Y_ORIGIN,
        "y_origin_definition": Y_ORIGIN_DEFINITION,
        "variables": {k: (v if isinstance(v, list) else str(v)) for k, v in variables.items()
                      if k not in ("deckdir", "out")},
        "run": stats.as_dict(),
    }


def chute(out: str | Path, bed: str | Path, theta: float, t_final: float,
          report_times: Iterable[float], *, stress: bool = False, chunks: bool = False,
          ranks: int = 1, overrides: Mapping[str, object] | None = None,
          progress: bool = True, engine: str | None = None) -> dict:
    """Tilt the settled ``bed`` (a settle output folder) to ``theta`` and run to ``t_final``.

    Writes ``out/`` = series.dat, density_series.dat, dumps/window_t<T>.lammpstrj per report
    time, chunks.dat (if ``chunks``), log.lammps, run.json.  ``stress`` adds the contact
    stress to the dumps.  ``engine``: 'lammps' (default) or 'liggghts' (the twin decks in
    liggghts/, same outputs; the bed must have been settled by the same engine).
    """
    eng = get_engine(engine)
    ranks = _check_ranks(ranks)
    eng.check_ranks(ranks)
    bed = check_path(Path(bed).resolve(), "bed")
    theta = check_theta(theta)
    t_final = check_value("t_final", t_final)
    plan = _plan_chute(eng, bed, theta, t_final, report_times, stress, chunks, overrides or {})
    if Path(os.path.abspath(out)).resolve() in (bed, *bed.parents):
        raise DeckInputError(f"out = {out} would replace the bed {bed} it runs from")
    out = check_out(out, "chute")
    launcher = eng.launcher()  # a missing binary is named before anything starts

    def run(tmp: Path) -> dict:
        (tmp / "dumps").mkdir()
        stats: RunStats
        stats, _ = run_lammps(eng.deck("chute.in"), plan.variables, tmp, ranks=ranks,
                              label=f"chute {out.name}", t_end=t_final, progress=progress,
                              launcher=launcher)
        eng.finish_chute(tmp, dt=plan.dt, dumps=list(plan.dumps.values()), names=plan.names,
                         outputs=plan.outputs, density=plan.density, chunks=chunks,
                         density_ymax=plan.knob("density_ymax"),
                         chunk_dy=plan.knob("chunk_dy"), chunk_ymax=plan.knob("chunk_ymax"))
        _check_chute_outputs(tmp, plan, t_final, chunks)
        info = _chute_info(eng.name, plan, bed, theta, t_final, stress, chunks, stats)
        write_json(tmp / RUN_INFO, info)
        return info

    return run_into(out, run)


def gamma_n(e_n: float, dt: float = 1e-4, k_n: float = contact.K_N_PAPER) -> float:
    """The gamma_n that contact.in needs for restitution ``e_n`` at time step ``dt``."""
    e_n, dt, k_n = check_e_n(e_n), check_value("dt", dt), check_value("k_n", k_n)
    return _contact_vars(e_n, dt, k_n=k_n)["gamma_n"]


def collide(e_n: float, partner: str = "mobile", *, dt: float = 1e-4,
            k_n: float = contact.K_N_PAPER, n_pairs: int = 8,
            gamma_n: float | None = None, engine: str | None = None) -> np.ndarray:
    """Restitution of ``n_pairs`` head-on collisions (one per start phase) with the decks'
    contact model (collide.in includes contact.in).  ``partner``: 'mobile' or 'frozen'."""
    e_n, dt, k_n = check_e_n(e_n), check_value("dt", dt), check_value("k_n", k_n)
    if partner not in ("mobile", "frozen"):
        raise DeckInputError(f"partner = {partner!r} must be 'mobile' or 'frozen'")
    if int(n_pairs) != n_pairs or n_pairs < 1:
        raise DeckInputError(f"n_pairs = {n_pairs} must be a whole number >= 1")
    if get_engine(engine).name == "liggghts":
        return liggghts_runner.collide(e_n, partner, dt=dt, k_n=k_n, n_pairs=n_pairs,
                                       gamma_n=gamma_n)
    contact_vars = _contact_vars(e_n, dt, k_n=k_n)
    if gamma_n is not None:
        if not (math.isfinite(gamma_n) and gamma_n >= 0):
            raise DeckInputError(f"gamma_n = {gamma_n} must be finite and >= 0")
        contact_vars["gamma_n"] = gamma_n
    variables = {k: repr(float(v)) for k, v in contact_vars.items()}
    variables.update({"deckdir": str(check_path(DECK_DIR, "deckdir")), "partner": partner,
                      "dt": repr(dt), "n_pairs": int(n_pairs)})
    with tempfile.TemporaryDirectory(prefix="collide.") as tmp:
        _, lines = run_lammps(DECK_DIR / "collide.in", variables, tmp, label="collide",
                              progress=False)
    values = [float(line.split()[2]) for line in lines if line.startswith("RESTITUTION ")]
    if len(values) != n_pairs:
        raise LammpsRunError(f"collide: {len(values)} RESTITUTION lines instead of {n_pairs}")
    return np.array(values)
