# What accuracy costs (opt-in: `snakemake accuracy --cores 2`, not part of `rule all`).
# Continuum: error against a fine reference versus wall time for grid x tolerance x method on
# three study scenes (MK + N1 + dilatancy + dilation + base slip, h_min = 25, to steady state;
# continuum/accuracy.py). 20-60 s per scene on one core (measured on this 2-core machine).
continuum:
  scenes: [gentle, steep, high_i]     # 24 deg e_n 0.5, 36 deg e_n 0.5, 42 deg e_n 0.1
  grids: [25, 50, 100, 200, 400]      # elements
  tols: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6]
  # ours reaches solve_ivp's error at about a tenth of its rtol (continuum/NUMERICS.md): a
  # finer ladder down to 1e-7 so that every ivp run's error lies on our measured front
  method_tols: {bdf5: [1.0e-3, 3.0e-4, 1.0e-4, 3.0e-5, 1.0e-5, 3.0e-6, 1.0e-6, 1.0e-7]}
  methods: [bdf3, bdf5, ivp, be0.1]   # ours at order <= 3, ours (default, <= 5), solve_ivp BDF,
                                      # fixed-step backward Euler dt = 0.1
  be_grids: [50]                      # the fixed-step run only on the default grid
  repeats: 2                          # best wall time of this many runs
  reference: {elements: 800, rtol: 1.0e-8}
  budget_s: 60                        # an ivp run over this is dropped (said in the log)
# DEM: bulk measures of the last dump window against core-seconds, one knob at a time from the
# base (a tiny bed at 28 deg, e_n = 0.5, 40 time units; analysis/dem_accuracy.py). Errors are
# against each family's finest run; the seed-to-seed spread is the noise floor. 11 LAMMPS runs
# and 6 settled beds: 45 core-s of LAMMPS, about 70 s of wall time in all.
dem:
  e_n: 0.5
  angle: 28
  t_final: 40
  base: {dt: 1.0e-4, k_n: 2.0e+5, L: 10, n_flow: 100, n_snap: 60, seed: 1}
  dt: [5.0e-5, 2.0e-4]                 # halve and double the time step
  k_n: [2.0e+4, 2.0e+6]                # softer and stiffer (dt scaled: same steps per contact)
  beds: [{L: 20, n_flow: 200}, {L: 10, n_flow: 200}]   # double L, double the height
  n_snap: [30, 120]                    # averaging windows of 3 and 12 time units
  seeds: [2, 3]                        # with the base's seed 1: the noise floor
