# Steady states at eight angles per e_n on the small bed (L = 20 d, 500 disks, h ~ 25 d), so
# that the laws of Tables I-IV can be fitted from steady cases (each parameter's 1-sigma below
# its value where the run determines it; results/paper/comparison.csv says which):
# `snakemake --cores 2 --configfile config/steady.yaml`. Merged over config/config.yaml (its
# continuum runs and compare settings stay). Planned time units and core-hours:
# `python workflow/scripts/grid_cost.py --configfile config/steady.yaml`.
#
# Each case runs as long as it needs: its continuum twin (config/scenes/mk_n1.yaml at the
# case's angle and e_n, the settled bed's height, the paper's parameters) predicts when v_avg
# stays within 2 % of steady (python -m continuum predict-steady); the DEM runs 4 times that
# (t_final_factor), at least t_final_min and at most t_final_cap, with a dump window at every
# 5 % of its length (about ten inside the steady part: the bulk means' standard errors).
# Why 4: the first version ran 1.5 times the prediction at 20-36 / 20-38 deg and only one case
# of twelve passed the analysis' steady test. Fitting sqrt(KE) = V (1 - B exp(-t/tau)) to the
# second half of those runs gave a slow tail (tau 50-930 at 24-34 deg, mostly the base slip
# still growing) that the no-slip twin does not see. At 4 times, 24-34 deg (12 cases, 39,200
# time units, 1 h 20 min on 2 idle cores) gave 6 steady cases; the other six drift 5-10 % over
# their last half (at 26 deg, e_n = 0.1, 7.6 +- 2.2 %: a real drift, not noise). With I only
# 0.19-0.75 the mu(I) laws ran outside their domain (mu_s < 0), so 20 deg (I ~ 0.1: pins mu_s)
# and 36 / 38 deg (I ~ 1, at the 8,000 cap: about 2.5 predictions) are back in.
dem:
  size: small
  t_final: auto
  report_times: auto
  t_final_factor: 4.0
  t_final_min: 1000
  t_final_cap: 8000
  report_fractions: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5,
                     0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0]
  cases:
    - {e_n: 0.5, angles: [20, 24, 26, 28, 30, 32, 34, 36]}
    - {e_n: 0.1, angles: [20, 24, 26, 28, 30, 32, 34, 38]}
