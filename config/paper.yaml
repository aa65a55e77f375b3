# The paper's full grid (Sec. II, Figs. 3-21): N = 2000 disks, L = 40 d, h ~ 50 d,
# every angle of the figures for both restitution coefficients. Cluster-sized:
# one case runs for hours on one core. `snakemake --cores N --configfile config/paper.yaml`.
dem:
  size: paper
  seed: 1
  t_final: 2000
  report_times: [100, 200, 400, 500, 1000, 2000]
  stress: true
  chunks: false
  cases:
    - {e_n: 0.5, angles: [16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42]}
    - {e_n: 0.1, angles: [20, 22, 24, 26, 28, 30, 34, 38, 42]}

# DEM against continuum: the scene below runs once per DEM case with the DEM's angle,
# e_n, mass (h_min) and fitted base slip.
compare:
  scene: mk_n1
  parameters: paper            # paper | dem (this workflow's own fits; noisy on short laptop runs)
  band_samples: 64             # runs per uncertainty band (fit covariance + slip errors); 0 = none

continuum:
  parameters: paper
  overrides: {bed.h_min: 50}      # the paper's settled layer
  runs:
    - {scene: linear, e_n: 0.5, angles: [20, 24, 28]}
    - {scene: jfp, e_n: 0.5, angles: [16, 18, 20, 22, 24, 26, 28, 30, 32, 34]}
    - {scene: mk_n1, e_n: 0.5, angles: [16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42]}
    - {scene: mk_n1, e_n: 0.1, angles: [20, 22, 24, 26, 28, 30, 34, 38, 42]}
    - {scene: mk_const_h, e_n: 0.5, angles: [20, 24, 28, 32, 36, 40, 42]}   # Figs. 13, 14
    - {scene: mk_no_n1, e_n: 0.5, angles: [20, 24, 28, 30, 32]}              # Fig. 15
