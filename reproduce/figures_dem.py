"""The paper's figures drawn from the DEM and the laws alone (Figs. 1-4, 16-21).

Importing this module registers them (``python -m reproduce figure figNN_...``); each lives
in its own module:

* ``dem_laws``: Fig. 1, the paper's laws for both e_n with the DEM's steady bulk points;
* ``dem_snapshots``: Figs. 2 and 16, the bed drawn disk by disk;
* ``dem_linear``: Fig. 3, linear mu(I) fit and the Parez one-term solution against the DEM;
* ``dem_parez``: Fig. 4, the Parez series against our numerical solution of the linear law;
* ``dem_oscillations``: Figs. 17 and 18, steady oscillations, Re and slip against I;
* ``dem_spectra``: Figs. 19-21, spectra, dominant frequencies and amplitudes over angles.

The cases are read by ``analysis.case_files`` (and the beds and dumps by
``chuteflow.dem_files``), the stand-in cases and their notes chosen in ``dem_select``.
"""

from __future__ import annotations

from . import (  # noqa: F401 (importing registers the figures)
    dem_laws,
    dem_linear,
    dem_oscillations,
    dem_parez,
    dem_snapshots,
    dem_spectra,
)
