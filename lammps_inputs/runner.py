"""Run the decks: settle a bed once, tilt it per angle, and measure the restitution.

Every output folder is written through :func:`analysis.atomic_io.atomic_directory`: LAMMPS
writes into a temporary sibling folder that replaces ``out`` only when the run succeeded and
every documented output is there, so a failed run leaves nothing finished-looking behind (and a
previous good result stays).  The failed run's log is kept beside it as ``<out>.failed.log``.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from analysis.atomic_io import atomic_directory, write_text_atomic

from . import contact
from .engines import get_engine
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

RUN_INFO = "run.json"
#: Solids-fraction profile every series_dt (density_series.in), written with series.dat.
DENSITY_SERIES = "density_series.dat"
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


def _write_json(path: Path, info: Mapping[str, object]) -> None:
    write_text_atomic(path, json.dumps(info, indent=2, sort_keys=True) + "\n")


def _keep_failed_log(tmp: Path, out: Path) -> Path | None:
    log = tmp / "log.lammps"
    if not log.is_file():
        return None
    kept = out.with_name(f"{out.name}.failed.log")
    shutil.copyfile(log, kept)
    return kept


def _run_into(out: Path, label: str, run) -> dict:
    """Call ``run(tmp)`` inside an atomic directory for ``out``; keep the log if it fails."""
    with atomic_directory(out) as tmp:
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)  # mkdtemp makes it private; results are for everyone
        try:
            return run(tmp)
        except LammpsRunError as err:
            kept = _keep_failed_log(tmp, out)
            note = f"\n(full log kept in {kept})" if kept else ""
            raise LammpsRunError(f"{err}{note}") from None


def _settled_line(lines: Sequence[str]) -> dict[str, float]:
    for line in reversed(lines):
        if line.startswith("SETTLED "):
            words = line.split()[1:]
            return {words[i]: float(words[i + 1]) for i in range(0, len(words) - 1, 2)}
    return {}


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
        from .liggghts_runner import settle as settle_liggghts  # it calls this function

        return settle_liggghts(out, e_n, size, seed, ranks=ranks, overrides=overrides,
                               progress=progress, from_bed=from_bed)
    if from_bed is not None:
        raise DeckInputError("from_bed is for engine = 'liggghts' (LAMMPS builds its own bed)")
    out = check_path(Path(out), "out")
    ranks = _check_ranks(ranks)
    e_n = check_e_n(e_n)
    seed_value = check_value("seed", seed)
    if seed_value < 1:
        raise DeckInputError(f"seed = {seed} must be a whole number >= 1")
    variables: dict[str, object] = dict(check_size(size))
    overrides = check_overrides("settle.in", overrides or {})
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
    contact_vars = _contact_vars(e_n, dt, k_n=k_n, k_t=k_t, gamma_t=gamma_t)
    contact_vars["friction"] = friction
    variables.update({k: repr(float(v)) for k, v in contact_vars.items()})
    variables.update({"seed": int(seed_value), "deckdir": str(check_path(DECK_DIR, "deckdir")),
                      "out": "."})
    n_flow = int(_knob(variables, defaults, "n_flow"))

    def run(tmp: Path) -> dict:
        stats, lines = run_lammps(DECK_DIR / "settle.in", variables, tmp, ranks=ranks,
                                  label=f"settle {out.name}", progress=progress)
        require_outputs([tmp / "bed.restart", tmp / "bed.dump"], "settle", tmp / "log.lammps")
        settled = _settled_line(lines)
        if int(settled.get("n_flow", -1)) != n_flow:
            raise LammpsRunError(f"settle: expected {n_flow} flowing disks, LAMMPS reports "
                                 f"{settled.get('n_flow')}\n" + "\n".join(lines[-20:]))
        info = {
            "kind": "settle",
            "engine": "lammps",
            "e_n": e_n,
            "size": size,
            "seed": int(seed_value),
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
        _write_json(tmp / RUN_INFO, info)
        return info

    return _run_into(out, "settle", run)


def read_run_info(folder: str | Path) -> dict:
    """The run.json of a settle or chute output folder."""
    path = Path(folder) / RUN_INFO
    if not path.is_file():
        raise DeckInputError(f"{path} not found: is {folder} a finished settle/chute output?")
    return json.loads(path.read_text())


def _count_snapshots(path: Path) -> int:
    marker = b"ITEM: TIMESTEP"
    with path.open("rb") as handle:
        return sum(block.count(marker) for block in iter(lambda: handle.read(1 << 22), b""))


def _check_series(path: Path, t_final: float, series_dt: float, n_flow: int) -> None:
    data = np.loadtxt(path, comments="#", ndmin=2)
    n_expected = int(round(t_final / series_dt)) + 1
    problems = []
    if data.shape[0] != n_expected:
        problems.append(f"{data.shape[0]} rows instead of {n_expected}")
    elif not math.isclose(data[-1, 1], t_final, rel_tol=1e-9, abs_tol=1e-9):
        problems.append(f"last time {data[-1, 1]:g} instead of {t_final:g}")
    if not np.isfinite(data).all():
        problems.append("non-finite values")
    if (data[:, -1] != n_flow).any():
        problems.append(f"n_flow differs from {n_flow} (atoms lost)")
    if problems:
        raise LammpsRunError(f"{path.name}: " + "; ".join(problems))


def _check_density_series(path: Path, t_final: float, series_dt: float, n_flow: int) -> None:
    """One ave/chunk block per series row, each counting every flowing disk."""
    heads = [line.split() for line in path.read_text().splitlines()
             if line and not line.startswith(("#", " "))]
    n_expected = int(round(t_final / series_dt)) + 1
    problems = []
    if len(heads) != n_expected:
        problems.append(f"{len(heads)} profiles instead of {n_expected}")
    lost = [h[0] for h in heads if len(h) != 3 or float(h[2]) != n_flow]
    if lost:
        problems.append(f"{len(lost)} profiles (first at step {lost[0]}) do not count all "
                        f"{n_flow} flowing disks: raise density_ymax")
    if problems:
        raise LammpsRunError(f"{path.name}: " + "; ".join(problems))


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
    out = check_path(Path(out), "out")
    ranks = _check_ranks(ranks)
    eng.check_ranks(ranks)
    bed = check_path(Path(bed).resolve(), "bed")
    theta = check_theta(theta)
    t_final = check_value("t_final", t_final)
    overrides = check_overrides(eng.deck_key("chute.in"), overrides or {})
    fixed = sorted(set(overrides) & set(CONTACT))
    if fixed:
        raise DeckInputError(f"--var {', '.join(fixed)}: the contact model belongs to the bed "
                             "(it was settled with it); settle a new bed with these --var")
    bed_info = read_run_info(bed)
    if bed_info.get("kind") != "settle" or not (bed / "bed.restart").is_file():
        raise DeckInputError(f"bed = {bed} is not a settle output folder (no bed.restart)")
    bed_engine = bed_info.get("engine", "lammps")
    if bed_engine != eng.name:
        raise DeckInputError(f"bed = {bed} was settled by {bed_engine}, whose restart {eng.name} "
                             f"cannot read: settle it with --engine {eng.name}")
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
    # same contact model as the bed, gamma_n recomputed for this run's time step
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
    n_flow = int(bed_info["n_flow"])
    with_outputs = int(_knob(variables, defaults, "outputs")) != 0
    with_density = with_outputs and int(_knob(variables, defaults, "density_series")) != 0
    dumps = {name: f"dumps/window_t{name}.lammpstrj" for name in names} if with_outputs else {}
    launcher = eng.launcher()  # a missing binary is named before anything starts

    def run(tmp: Path) -> dict:
        (tmp / "dumps").mkdir()
        stats: RunStats
        stats, _ = run_lammps(eng.deck("chute.in"), variables, tmp, ranks=ranks,
                              label=f"chute {out.name}", t_end=t_final, progress=progress,
                              launcher=launcher)
        eng.finish_chute(tmp, dt=dt, dumps=list(dumps.values()), names=names,
                         outputs=with_outputs, density=with_density, chunks=chunks,
                         density_ymax=_knob(variables, defaults, "density_ymax"),
                         chunk_dy=_knob(variables, defaults, "chunk_dy"),
                         chunk_ymax=_knob(variables, defaults, "chunk_ymax"))
        expected = [tmp / "series.dat", *(tmp / p for p in dumps.values())]
        if with_density:
            expected.append(tmp / DENSITY_SERIES)
        if chunks:
            expected.append(tmp / "chunks.dat")
        if with_outputs:  # outputs = 0 is the bare baseline of benchmarks/dem_cost.py
            require_outputs(expected, "chute", tmp / "log.lammps")
            _check_series(tmp / "series.dat", t_final, series_dt, n_flow)
            if with_density:
                _check_density_series(tmp / DENSITY_SERIES, t_final, series_dt, n_flow)
        for name, rel in dumps.items():
            found = _count_snapshots(tmp / rel)
            if found != n_snap:
                raise LammpsRunError(f"{rel}: {found} snapshots instead of {n_snap} (T = {name})")
        info = {
            "kind": "chute",
            "engine": eng.name,
            "theta": theta,
            "e_n": bed_info["e_n"],
            "bed": str(bed),
            "contact": contact_vars,
            "dt": dt,
            "t_final": t_final,
            "report_times": times,
            "dumps": dumps,
            "density_series": DENSITY_SERIES if with_density else None,
            "n_snap": n_snap,
            "snap_dt": snap_dt,
            "series_dt": series_dt,
            "outputs": with_outputs,
            "stress": bool(stress),
            "chunks": bool(chunks),
            "L": bed_info["L"],
            "n_flow": n_flow,
            "n_base": bed_info["n_base"],
            "d_base": bed_info["d_base"],
            "rho_p": bed_info["rho_p"],
            "y_origin": Y_ORIGIN,
            "y_origin_definition": Y_ORIGIN_DEFINITION,
            "variables": {k: (v if isinstance(v, list) else str(v)) for k, v in variables.items()
                          if k not in ("deckdir", "out")},
            "run": stats.as_dict(),
        }
        _write_json(tmp / RUN_INFO, info)
        return info

    return _run_into(out, "chute", run)


def collide(e_n: float, partner: str = "mobile", *, dt: float = 1e-4,
            k_n: float = contact.K_N_PAPER, n_pairs: int = 8,
            gamma_n: float | None = None, engine: str | None = None) -> np.ndarray:
    """Restitution of ``n_pairs`` head-on collisions (one per start phase) with the decks'
    contact model (collide.in includes contact.in).  ``partner``: 'mobile' or 'frozen'."""
    e_n = check_e_n(e_n)
    if partner not in ("mobile", "frozen"):
        raise DeckInputError(f"partner = {partner!r} must be 'mobile' or 'frozen'")
    eng = get_engine(engine)
    if eng.name == "liggghts":
        from .liggghts_runner import collide as collide_liggghts

        return collide_liggghts(e_n, partner, dt=dt, k_n=k_n, n_pairs=n_pairs, gamma_n=gamma_n)
    contact_vars = _contact_vars(e_n, dt, k_n=k_n)
    if gamma_n is not None:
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
