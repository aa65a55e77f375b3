"""analysis package: partial-area strip profiles of LAMMPS dumps, layer measures, time
series (steady state, FFT), Reynolds number and rheology fits (Sections II, IV, V).

Modules, one idea each: ``strips`` (exact disk/strip geometry),
``profiles`` (strip averages over a window), ``layer`` (heights, bulk, v_avg, slip),
``series`` (steady detection, spectra), ``reynolds``, ``laws`` + ``fits`` (rheology fits),
``case`` (one DEM case folder -> CSVs), ``readers`` (checked input files), ``synthetic``
(contract-format test input) and the CLI in ``__main__`` (``python -m analysis
case|fit|figure``). Outputs: analysis/OUTPUTS.md. The dump reader and atomic outputs are the
shared layer's (``chuteflow``); the DEM-vs-continuum step is the ``compare`` package.
"""
