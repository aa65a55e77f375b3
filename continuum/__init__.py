"""continuum: the 1D continuum model of the paper (Sec. III), solved with P1 finite
elements and implicit adaptive time stepping; ``python -m continuum run|steady|predict-steady
|figure`` (``__main__``).

* physics: ``laws`` (the law registry), ``rheology`` (the laws as numpy functions of I),
  ``inertial`` (I from the shear rate and the pressure), ``closure`` (the per-element
  closure), ``dilation`` (the layer's mass balance), ``slip`` (the base slip), ``limits``
  (where the model ends);
* references: ``steady`` (the exact steady state of every model), ``parez`` (Parez et al.'s
  start-up solution), ``wellposedness``, ``references`` (a scene's references together);
* numerics: ``fem`` (P1 elements), ``kernel`` (the compiled stage), ``attempt`` and ``bdf``
  (one compiled step, the BDF bookkeeping), ``stepping`` (the integrator);
* scenes and files: ``scene`` (what to compute, validated), ``parameters`` (the parameter
  tables), ``yaml_files``, ``outputs`` (writes a run) and ``run_files`` (a run folder's
  record and reader), ``time_to_steady`` (the DEM run plan of ``dem.t_final: auto``);
* figures: ``plots`` (a run's figure), ``plots_accuracy``;
* what accuracy costs: ``accuracy`` (the study, ``python -m continuum.accuracy``),
  ``choose`` (the cheapest settings that reach a target).

Numerics and measured costs: NUMERICS.md; the Parez solution: PAREZ.md.
"""
