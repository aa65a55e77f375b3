# Steady states at seven angles per e_n on the small bed (L = 20 d, 500 disks, h ~ 25 d), so
# that every law of Tables I-IV is determined by the fit (each parameter's 1-sigma below its
# value): `snakemake --cores 2 --configfile config/steady.yaml`. Merged over config/config.yaml
# (its continuum runs and compare settings stay). Estimated 47,500 DEM time units: 3.3
# core-hours at the measured 0.25 s per time unit, about 1.7 h on 2 cores (4.6 core-hours,
# 2.3 h at workflow/lib/cost.py's slowest rate); the longest case 9,542 (README, "Configs").
#
# Each case runs as long as it needs: its continuum twin (config/scenes/mk_n1.yaml at the
# case's angle and e_n, the settled bed's height, the paper's parameters) predicts when v_avg
# stays within 2 % of steady (python -m continuum predict-steady); the DEM runs twice that
# (t_final_factor), at least t_final_min and at most t_final_cap, with a dump window at every
# 5 % of its length (about ten inside the steady window: the bulk means' standard errors).
# The steep angles (I ~ 1-1.3) are what fixes MK's c2 and I0 and the N1 quadratic's A.
dem:
  size: small
  t_final: auto
  report_times: auto
  t_final_factor: 2.0
  t_final_min: 200
  t_final_cap: 10000
  report_fractions: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5,
                     0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0]
  cases:
    - {e_n: 0.5, angles: [20, 24, 28, 32, 34, 36, 38]}
    - {e_n: 0.1, angles: [20, 24, 28, 32, 36, 38, 40]}
