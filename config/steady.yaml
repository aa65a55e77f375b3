# Steady states at six angles per e_n on the small bed (L = 20 d, 500 disks, h ~ 25 d), so
# that the laws of Tables I-IV can be fitted from steady cases (each parameter's 1-sigma below
# its value where the run determines it; results/paper/comparison.csv says which):
# `snakemake --cores 2 --configfile config/steady.yaml`. Merged over config/config.yaml (its
# continuum runs and compare settings stay). Planned 22,080 DEM time units (12 cases, 342 to
# 4,800 each): 1.5 core-hours at 0.25 s per time unit, about 46 min of LAMMPS on 2 idle cores.
# Measured: 1 h 34 min on 2 cores shared with other work, and only one case of twelve steady
# by the analysis' test (the no-slip twin underestimates the DEM's time to steady; README
# "Configs").
#
# Each case runs as long as it needs: its continuum twin (config/scenes/mk_n1.yaml at the
# case's angle and e_n, the settled bed's height, the paper's parameters) predicts when v_avg
# stays within 2 % of steady (python -m continuum predict-steady); the DEM runs 1.5 times that
# (t_final_factor), at least t_final_min and at most t_final_cap, with a dump window at every
# 5 % of its length (about seven inside the steady part: the bulk means' standard errors).
# The steep angles (I ~ 1) are what fix MK's c2 and I0 and the N1 quadratic's A; 38 deg at
# e_n = 0.5 and 40 deg at e_n = 0.1 (twice as long again) are left to config/paper.yaml.
dem:
  size: small
  t_final: auto
  report_times: auto
  t_final_factor: 1.5
  t_final_min: 200
  t_final_cap: 5000
  report_fractions: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5,
                     0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0]
  cases:
    - {e_n: 0.5, angles: [20, 24, 28, 32, 34, 36]}
    - {e_n: 0.1, angles: [20, 24, 28, 32, 36, 38]}
