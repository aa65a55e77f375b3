# Steady states at five (e_n 0.5) and six (e_n 0.1) angles on the small bed (L = 20 d, 500
# disks, h ~ 25 d), so that the laws of Tables I-IV can be fitted from steady cases
# (results/paper/comparison.csv says which parameters the runs determine):
# `snakemake --cores 2 --configfile config/steady.yaml`. Merged over config/config.yaml (its
# continuum runs and compare settings stay). Planned time units and core-hours:
# `python workflow/scripts/grid_cost.py --configfile config/steady.yaml` (54,400 time units:
# 5.3 core-hours at its conservative 15 M atom-steps/s; measured here 17-27 M, so 1.5-2.3 h
# on 2 cores, the README's configs section has the run).
#
# Each case runs as long as it needs: its continuum twin (config/scenes/mk_n1.yaml at the
# case's angle and e_n, the settled bed's height, the paper's parameters) predicts when v_avg
# stays within 2 % of steady (python -m continuum predict-steady); the DEM runs 7 times that
# (t_final_factor), at least t_final_min and at most t_final_cap, with a dump window at every
# 5 % of its length (about ten inside the steady part: the bulk means' standard errors).
# The verdicts quoted below were measured with the earlier KE-only steady test (KE drift over
# the last half within 5 %); the analysis now tests KE, v_com, h_bulk, phi_bulk and the report
# windows' I, mu, N1/P for a trend beyond their errors (false-alarm rate 5 %,
# analysis/OUTPUTS.md `is_steady`), so a case may now pass or fail differently.
# Why 7 and 3000. At 1.5 times the prediction one case of twelve passed the analysis' steady
# test; at 4 times (min 1000, 20-36 / 20-38 deg) seven of sixteen. Two kinds of failure, read
# from those runs (the steady test on the first 30-100 % of each series, and steady.csv's
# ke_drift +- ke_drift_err):
# * 24-28 deg ran 1400-2300 time units, and their verdicts flipped with the truncation point:
#   the KE drift over the last half had a 1-sigma of 1.6-2.5 % against the 5 % tolerance
#   (the 500-disk bed's slow fluctuations). At t_final_min 3000 all six pass, but three
#   within about one sigma of the tolerance (26 deg: +4.5 +- 2.1 % at e_n 0.5, -4.6 +- 2.2 %
#   at e_n 0.1; 24 deg, e_n 0.1: -3.8 +- 3.9 %): the noise fell less than 1 / sqrt(length).
# * 30-34 deg approach more slowly than the twin (the base slip keeps growing; the twin has
#   none): an exponential fit to the second half of the factor-4 runs needed 5.5-6.5 twin
#   predictions. Factor 7 gives 4900-5700 at 30 deg and the 8000 cap at 34 deg.
# Left out: 20 deg never passes (KE drift +8.6 +- 10.3 % at e_n 0.1 and +12.6 +- 7.4 % at
# e_n 0.5 over 3000 time units: an intermittent flow near arrest); 32 deg stays unsteady at
# 6600-8000 (+10 +- 4.5 % at e_n 0.1, -6 +- 5.5 % at e_n 0.5: two to three times the
# neighbouring angles' noise); 36 deg at e_n 0.5 needs about 13,000 (exponential fit at the
# 8000 cap). A case that is not steady enters no steady fit, so each costs time for nothing.
# Measured with bounded steady windows and effective sigmas (results/paper/comparison.csv):
# e_n 0.1 determines every law of Tables II-IV (each 1-sigma below its value, as
# fit_forecast.csv forecast; MK's I0 2.2 sigma and alpha 2.7 sigma from the paper's, the rest
# within 2 sigma). e_n 0.5 (steady I 0.19-0.75) does not determine MK's c1, c2, I0 nor N1's A,
# and JFP fits outside its domain (mu_s < 0) at both e_n: the DEM's mu(I) has a maximum there.
# The forecast (results/analysis/en<e>/small/fit_forecast.csv, python -m reproduce fit-design)
# at the measured sigmas: e_n 0.5 needs a steady case at 38 deg as well (I 1.25; 36 deg alone
# is not enough), and on this bed 38 deg is not steady within a laptop run. Measured with
#   - {e_n: 0.5, angles: [38], t_final_cap: 16000}
# (1.9 time units per second, about 10 M atom-steps/s; stopped at t = 13,834 after 1 h 50 min):
# the v_com means of successive 1000-unit blocks rose 222, 229, 236, 241, 246, 248, 250, 251
# between t ~ 6,000 and 13,000, KE 25,900 -> 33,100; the increments decay with a time
# constant of 3,500-4,000 (the fit to t <= 2,250 said 1,600), towards v_com ~ 256. The KE
# drift over 8,000-13,834 is +14 % and over the last half +20 %, against the 5 % tolerance: a
# steady last half needs 30,000 time units or more, 4-5 h of one core. 36 deg at e_n 0.5 needs
# about 13,000 (exponential fit at the 8000 cap). The tiny bed (size: tiny, h ~ 10.6) is no
# way round: of the same cases plus 36 and 38 deg two of seven were steady (24 deg comes to
# rest, 26 deg fails the last-block test at a KE noise of 13 %, 28-30 deg drift +11 +- 6-8 %, 38 deg
# +11.0 +- 2.7 % at 9,000 with phi_bulk 0.31). So e_n 0.5's MK c1, c2, I0 and N1's A are left
# to config/paper.yaml on a cluster (README, "What is missing").
dem:
  size: small
  t_final: auto
  report_times: auto
  t_final_factor: 7.0
  t_final_min: 3000
  t_final_cap: 8000
  report_fractions: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5,
                     0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0]
  cases:
    - {e_n: 0.5, angles: [24, 26, 28, 30, 34]}
    - {e_n: 0.1, angles: [24, 26, 28, 30, 34, 38]}
