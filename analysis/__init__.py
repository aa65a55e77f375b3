"""analysis package: LAMMPS dump reading, partial-area strip profiles, layer measures, time
series (steady state, FFT), Reynolds number and rheology fits (Sections II, IV, V).

Modules, one idea each: ``dumps`` (reader), ``strips`` (exact disk/strip geometry),
``profiles`` (strip averages over a window), ``layer`` (heights, bulk, v_avg, slip),
``series`` (steady detection, spectra), ``reynolds``, ``laws`` + ``fits`` (rheology fits),
``case`` (one DEM case folder -> CSVs), ``readers`` (checked input files), ``atomic_io``
(atomic, all-or-none outputs, never NaN), ``synthetic`` (contract-format test input) and the
CLI in ``__main__`` (``python -m analysis case|fit|figure|scene``). Outputs:
analysis/OUTPUTS.md.
"""
