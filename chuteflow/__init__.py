"""chuteflow: the shared layer beneath lammps_inputs, continuum, analysis and compare.

One place per cross-package idea, importing none of those packages:

* ``atomic_io``   atomic, all-or-none outputs that never hold NaN (the one umask helper);
* ``figure_io``   the one figure saver (``save_figure(fig, out)``) and the Agg backend;
* ``dumps``       the reader of LAMMPS ``dump custom`` files (the DEM engines and the analysis);
* ``paper``       the paper's tables (``data/paper_values.yaml``);
* ``definitions`` definitions several packages share (the bulk band, snapshots per window);
* ``observables`` the columns of series.dat, declared once.

Dependencies point one way: ``chuteflow`` <- ``lammps_inputs``, ``continuum`` <- ``analysis``
<- ``compare`` (tests/test_architecture.py fails on any other import between them).
"""
