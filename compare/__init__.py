"""compare: the DEM against the continuum (Sec. V, the paper's Figs. 5-15);
``python -m compare scene|band|figure`` (``__main__``, called by workflow/rules/compare.smk).

* ``scene`` composes the continuum scene of one DEM case (its angle, e_n, mass, base slip
  and the rheology fitted to the DEM);
* ``bands`` samples the uncertainty band of its continuum run (the fit's covariance, the
  slip errors) and ``band_files`` is a band's record and reader;
* drawing, for the workflow's comparison figure and the paper's figures alike: ``plots``
  (the comparison figure), ``plots_series``, ``plots_profiles``, ``plots_slip``,
  ``plots_ablation``, ``plot_style``; ``matching`` pairs DEM cases with continuum runs and
  picks the stand-in of a missing angle.
"""
