"""The two DEM engines the decks exist for: LAMMPS (default) and LIGGGHTS (its twin decks in
``lammps_inputs/liggghts/``).  Here: which binary each runs, how it is launched, how to install
it when it is missing, and the column map from LIGGGHTS's native output names to the ones of
the output contract (``lammps_inputs/OUTPUTS.md``).

Both binaries print the same thermo lines (``step time ke ...``) and ``Loop time of ...``
lines, so :func:`lammps_inputs.lmp.run_lammps` streams the progress of either; only the
command line differs.  LIGGGHTS has no ``-nonbuf`` switch and its stdout is block-buffered
when piped, so it runs under ``stdbuf -oL`` (coreutils) when that exists: progress then
arrives line by line and an ``ERROR`` line is not lost when it aborts through ``MPI_Abort``.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from . import liggghts_io
from .lmp import DECK_DIR, LammpsNotFoundError, LammpsRunError, find_executable
from .params import DeckInputError

#: The engine a run uses when none is named (config ``dem.engine``, ``--engine``).
DEFAULT_ENGINE = "lammps"
#: Environment variable naming the LIGGGHTS executable (default: ``liggghts`` on PATH).
LIGGGHTS_ENV = "LIGGGHTS_EXECUTABLE"
LIGGGHTS_INSTALL_HINT = (
    "install it with `apt-get install liggghts` (Debian/Ubuntu package, LIGGGHTS-PUBLIC 3.8.0), "
    f"or set {LIGGGHTS_ENV} to its path"
)

#: LIGGGHTS dump column -> contract column (``dump_modify colname`` does not exist in 3.8).
LIGGGHTS_DUMP_COLUMNS = {
    "c_stress_atom[1]": "sxx",
    "c_stress_atom[2]": "syy",
    "c_stress_atom[4]": "sxy",
}


class LiggghtsNotFoundError(LammpsNotFoundError):
    """The LIGGGHTS executable is not installed (or ``LIGGGHTS_EXECUTABLE`` is wrong)."""


@dataclass(frozen=True)
class Engine:
    """One DEM engine: its name, the folder of its decks and how to start it."""

    name: str
    deck_dir: Path
    #: largest MPI rank count the runner can launch it with
    max_ranks: int

    def deck(self, name: str) -> Path:
        """The path of this engine's deck ``name`` (e.g. ``chute.in``)."""
        return self.deck_dir / name

    def deck_key(self, name: str) -> str:
        """``name`` relative to the LAMMPS deck folder (what ``params.deck_knobs`` takes)."""
        return str(self.deck(name).relative_to(DECK_DIR))

    def launcher(self) -> list[str]:
        """The command line before ``-in DECK -log LOG -var ...``."""
        if self.name == "lammps":
            return [find_executable("lmp"), "-nocite", "-nonbuf"]
        binary = find_liggghts()
        stdbuf = shutil.which("stdbuf")
        return ([stdbuf, "-oL"] if stdbuf else []) + [binary, "-nocite"]

    def finish_chute(self, folder: Path, *, dt: float, dumps: Sequence[str],
                     names: Sequence[str], outputs: bool, density: bool, chunks: bool,
                     density_ymax: float, chunk_dy: float, chunk_ymax: float) -> None:
        """Put a finished chute run's raw outputs in the contract's formats (LAMMPS: as is).

        ``dumps`` are the dump files relative to ``folder``, ``names`` the report times as
        spelled in the file names (the chunk windows)."""
        if self.name == "lammps" or not outputs:
            return
        try:
            liggghts_io.finish_series(folder)
            if density:
                liggghts_io.finish_density_series(folder, density_ymax)
            if chunks:
                liggghts_io.finish_chunks(folder, names, chunk_dy, chunk_ymax)
            for rel in dumps:
                liggghts_io.finish_dump(folder / rel, dt, LIGGGHTS_DUMP_COLUMNS)
        except (OSError, liggghts_io.ConversionError) as err:
            raise LammpsRunError(f"LIGGGHTS outputs in {folder} could not be converted: {err}"
                                 ) from None

    def check_ranks(self, ranks: int) -> None:
        if ranks > self.max_ranks:
            raise DeckInputError(
                f"np = {ranks}: the {self.name} engine runs on at most {self.max_ranks} rank(s) "
                "here (Debian's liggghts is built against Open MPI, the venv's mpirun is "
                "MPICH's); run several cases side by side instead"
            )


ENGINES: dict[str, Engine] = {
    "lammps": Engine("lammps", DECK_DIR, max_ranks=1 << 20),
    "liggghts": Engine("liggghts", DECK_DIR / "liggghts", max_ranks=1),
}


def get_engine(name: str | None) -> Engine:
    """The engine called ``name`` (None: the default, LAMMPS); a clear error otherwise."""
    key = DEFAULT_ENGINE if name is None else name
    if key not in ENGINES:
        raise DeckInputError(f"engine = {name!r} is not one of {', '.join(ENGINES)}")
    return ENGINES[key]


def find_liggghts() -> str:
    """The LIGGGHTS executable: ``$LIGGGHTS_EXECUTABLE`` if set, else ``liggghts`` on PATH."""
    named = os.environ.get(LIGGGHTS_ENV)
    if named:
        if Path(named).is_file() and os.access(named, os.X_OK):
            return named
        raise LiggghtsNotFoundError(
            f"{LIGGGHTS_ENV} = {named!r} is not an executable file; {LIGGGHTS_INSTALL_HINT}")
    found = shutil.which("liggghts")
    if found is None:
        raise LiggghtsNotFoundError(
            f"the LIGGGHTS engine needs the 'liggghts' executable, which is not on PATH; "
            f"{LIGGGHTS_INSTALL_HINT}")
    return found


def liggghts_available() -> str | None:
    """None when LIGGGHTS can be run here, else the reason it cannot (for test skips)."""
    try:
        find_liggghts()
    except LiggghtsNotFoundError as err:
        return str(err)
    return None
