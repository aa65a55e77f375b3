"""DEM of the 2D periodic chute (paper Sec. II): LAMMPS decks and their Python runner.

The decks (``settle.in``, ``chute.in``, ``collide.in`` and their includes) live in this folder
and are meant to be edited; ``python -m lammps_inputs --help`` runs them.  Output formats:
``OUTPUTS.md`` in this folder.
"""

from chuteflow.dem_files import read_run_info

from .lmp import LammpsNotFoundError, LammpsRunError
from .params import SIZES, DeckInputError
from .runner import chute, collide, settle

__all__ = ["SIZES", "DeckInputError", "LammpsNotFoundError", "LammpsRunError", "chute",
           "collide", "read_run_info", "settle"]
