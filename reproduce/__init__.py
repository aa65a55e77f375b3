"""reproduce: the paper, figure by figure and table by table;
``python -m reproduce figure|table|table-html|front-page|fit-design`` (``__main__``).

Draws every figure of the paper our data can make under its number
(``results/paper/figNN_*.png``) and the table ours-against-the-paper
(``results/paper/comparison.csv``) from the workflow's results:

* figures: ``plots_laws`` (Fig. 1), ``plots_snapshots`` (2, 16), ``plots_linear`` (3),
  ``plots_parez`` (4), ``plots_compare`` (5-15), ``plots_oscillations`` (17, 18),
  ``plots_spectra`` (19-21); ``stand_ins`` picks the config's case for a paper angle;
  ``clear_of_data`` moves each legend and inset of a saved figure off the data;
* tables: ``against_paper`` (the table and its HTML page), ``against_paper_rows`` (its rows
  and verdicts), ``reported`` (the numbers the paper's text states), ``steady_bulk`` (the
  steady bulk against the paper's laws, its table and figure), ``fit_forecast`` (could the
  config's angles determine each law), ``summary_table`` (summary.csv: each case's headline
  numbers and verdicts), ``front_page`` (the run's answers on one page, the report's first
  view);
* the flow as a movie (``dem.movie``): ``movie`` (mp4 of a movie run, like the paper's
  supplementary video).

It imports chuteflow, continuum, analysis and compare, and nothing imports it.
"""
