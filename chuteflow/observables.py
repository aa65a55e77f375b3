"""The columns of series.dat, declared once: name, the LAMMPS variable and its expression in
lammps_inputs/observables.in, unit and meaning.

From this declaration: the runner's checks of series.dat (by column name), the LIGGGHTS
series header, the analysis' pass-through to timeseries.csv and the synthetic test cases'
series.dat. The decks (``fix ave/time`` in chute.in, ``fix print`` in liggghts/chute.in,
observables.in) and the table of lammps_inputs/OUTPUTS.md are static text that the workflow
hashes; tests/test_observables.py fails when they disagree with this declaration.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Observable:
    """One column of series.dat (everything dimensionless: d, sqrt(d/g), m g d)."""

    name: str
    variable: str  # the equal-style variable of observables.in (v_<variable> in the fix)
    expression: str  # its definition there
    unit: str
    meaning: str
    #: what the analysis does with it: "required" (read; timeseries.csv), "passed" (copied to
    #: timeseries.csv when present), "" (not used)
    analysis: str = ""


#: series.dat after the step column, in the order the decks write them.
SERIES_OBSERVABLES: tuple[Observable, ...] = (
    Observable("time", "time", "time", "sqrt(d/g)", "t", "required"),
    Observable("ke", "ke", "(c_sums[1]+c_sums[2])/mass(flow)", "m g d",
               "kinetic energy (translation + rotation) per flowing disk", "required"),
    Observable("ke_rot", "ke_rot", "c_sums[2]/mass(flow)", "m g d", "the rotational part of ke"),
    Observable("com_x", "com_x", "xcm(flow,x)", "d",
               "centre of mass of the flowing disks, x unwrapped"),
    Observable("com_y", "com_y", "xcm(flow,y)", "d",
               "centre of mass of the flowing disks, y from the top of the base", "required"),
    Observable("vcom_x", "vcom_x", "vcm(flow,x)", "sqrt(g d)",
               "centre-of-mass velocity of the flowing disks", "passed"),
    Observable("vcom_y", "vcom_y", "vcm(flow,y)", "sqrt(g d)",
               "centre-of-mass velocity of the flowing disks"),
    Observable("h_max", "h_max", "c_top", "d", "max over flowing disks of y + radius",
               "required"),
    Observable("n_flow", "n_flow_now", "count(flow)", "1",
               "number of flowing disks (constant; a loss stops the run)", "passed"),
    Observable("v_slip", "slip_vx", "vcm(flow,x,slip_strip)",
               "sqrt(g d)",
               "mass-weighted x-velocity of the flowing disks whose centre lies in the base "
               "strip 0 <= y <= 1 (0 when the strip is empty: see n_slip)", "passed"),
    Observable("n_slip", "slip_n", "count(flow,slip_strip)", "1",
               "number of flowing disks whose centre lies in the base strip 0 <= y <= 1",
               "passed"),
)

#: the base strip of ``v_slip`` / ``n_slip``: disk centres in [y0, y0 + thickness] with y0 = 0
#: the top of the base (run.json y_origin), in d; the profile's first strip has the same bounds
SLIP_STRIP = (0.0, 1.0)

#: every column of series.dat: LAMMPS's step first (fix ave/time writes it)
SERIES_COLUMNS: tuple[str, ...] = ("step", *(o.name for o in SERIES_OBSERVABLES))
#: the first line of series.dat
SERIES_HEADER = "# " + " ".join(SERIES_COLUMNS)


def analysis_columns(role: str) -> tuple[str, ...]:
    """The series.dat columns the analysis uses in ``role`` ("required" or "passed")."""
    return tuple(o.name for o in SERIES_OBSERVABLES if o.analysis == role)
