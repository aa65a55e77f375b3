# Default (laptop) scenes: `snakemake --cores 2` regenerates every result below (about 18 min on
# 2 cores; results in results/). The paper's full grid is config/paper.yaml. Every quantity
# is dimensionless (d, sqrt(d/g), sqrt(g d), rho_p g d).

# DEM and its analysis: one settled bed per e_n, tilted once per angle.
dem:
  size: small                  # lammps_inputs bed: tiny | small (L = 20 d, 500 disks) | paper
  engine: lammps               # lammps | liggghts (twin decks, apt-get install liggghts)
  seed: 1                      # the bed's seed (results/dem/en<e>/<size>/)
  seeds: []                    # further realisations, e.g. [2, 3]: every angle on each bed
                               # (.../<size>/seed<k>/), fits on the ensembles; a second seed
                               # doubles the DEM (grid_cost.py: 0.20 -> 0.35 h on 2 cores)
  t_final: 300                 # sqrt(d/g); about 0.25 s of one core per time unit per case
  report_times: [100, 200, 300]  # each ends a 60-snapshot dump window (6 time units)
  stress: true                 # dump the per-atom contact stress (needed for mu, P, N1 fits)
  chunks: false                # LAMMPS's own bin/1d profiles (a cross-check; off by default)
  cases:
    - {e_n: 0.5, angles: [20, 24, 28, 32, 36]}   # transients, far from steady at t = 300
    - {e_n: 0.1, angles: [20, 26, 32, 38, 42]}

# Simple-shear rheometer (lammps_inputs/rheometer.in): the local laws at any I, including the
# high-I end a chute reaches only after hours; one run per e_n and target I, 13-60 s each.
rheometer:
  size: small                  # 256 disks in a periodic Lees-Edwards cell
  pressure: 10                 # imposed P_yy, rho_p g d (~12 d below a chute's surface)
  cases:
    - {e_n: 0.5, inertial_numbers: [0.05, 0.1, 0.2, 0.4, 0.8, 1.5]}
    - {e_n: 0.1, inertial_numbers: [0.05, 0.1, 0.2, 0.4, 0.8, 1.5]}

# The rheology fits (results/analysis/en<e>/<size>/fit.yaml): rheometer points and every bulk
# strip of the chute windows (chute_steady adds the cases' steady states).
fit:
  sources: [rheometer, chute_window]

# DEM against continuum: the scene below runs once per DEM case with the DEM's angle,
# e_n, mass (h_min) and fitted base slip.
compare:
  scene: mk_n1
  parameters: paper            # paper | dem (this workflow's own fits; noisy on short laptop runs)
  band_samples: 64             # runs per uncertainty band (fit covariance + slip errors); 0 = none

# Continuum predictions. Each run names a scene template in config/scenes/,
# the restitution coefficient whose parameter table it takes, and the angles in degrees.
# The paper's Figs. 13-15 need mk_n1 against mk_const_h at 20, 24, 28, 32, 36 deg and against
# mk_no_n1 at 20, 24, 28, 30, 32 deg (workflow/rules/paper_compare.smk).
continuum:
  parameters: paper            # 'paper' = chuteflow/data/paper_values.yaml
  runs:
    - {scene: mk_n1, e_n: 0.5, angles: [20, 24, 28, 30, 32, 36, 40, 42]}
    - {scene: mk_n1, e_n: 0.1, angles: [20, 28, 36, 42]}
    - {scene: mk_const_h, e_n: 0.5, angles: [20, 24, 28, 32, 36, 42]}
    - {scene: mk_no_n1, e_n: 0.5, angles: [20, 24, 28, 30, 32, 36]}
    - {scene: jfp, e_n: 0.5, angles: [20, 24, 28, 32]}
    - {scene: linear, e_n: 0.5, angles: [20, 24, 28]}
