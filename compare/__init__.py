"""compare package: DEM against continuum (Sec. V, Figs. 10-12).

``scene`` composes the continuum scene of one DEM case (its angle, e_n, mass and base slip;
the rheology fitted to the DEM), ``bands`` samples the uncertainty band of its continuum run
(the fit's covariance and the slip errors), ``figure`` draws the DEM layer series against the
continuum runs and their bands, ``readers`` reads the comparison's input files checked, and
``__main__`` is the CLI (``python -m compare scene|band|figure``) that
workflow/rules/compare.smk calls.
"""
