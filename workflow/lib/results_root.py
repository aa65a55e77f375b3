"""Where one run's results live, so that runs of different config files and engines never
replace each other's files.

- the default config (config/config.yaml alone) on LAMMPS: ``results/``;
- every other config file: ``results-<its stem>/`` (``--configfile config/paper.yaml`` ->
  ``results-paper/``; several files join their stems: ``results-steady-mine/``);
- another DEM engine: ``-<engine>`` appended (``results-liggghts/``, ``results-paper-liggghts/``).

Every rule's path starts with this root; ``--config key=value`` overrides stay in the root of
their config file (they edit that run, and its results rerun as the edit requires).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

#: The config file the Snakefile always reads first.
DEFAULT_CONFIG = Path("config/config.yaml")
#: The DEM engine whose results need no suffix.
DEFAULT_ENGINE = "lammps"


def config_name(configfile: str | Path, workdir: Path) -> str | None:
    """The name a config file gives its results: its stem, characters other than letters,
    digits, '.', '_' and '-' replaced by '_'; None for the workflow's own config/config.yaml."""
    path = Path(configfile)
    if not path.is_absolute():
        path = workdir / path
    if path.resolve() == (workdir / DEFAULT_CONFIG).resolve():
        return None
    return re.sub(r"[^A-Za-z0-9._-]", "_", path.stem) or "config"


def results_root(configfiles: Sequence[str | Path], engine: str, workdir: Path) -> str:
    """The folder (relative to the working directory) every result of this run goes under."""
    names = [name for f in configfiles if (name := config_name(f, workdir))]
    if engine != DEFAULT_ENGINE:
        names.append(engine)
    return "-".join(["results", *dict.fromkeys(names)])
