# What accuracy costs (opt-in: `snakemake accuracy --cores 2`, not part of `rule all`).
# Continuum: error against a fine reference versus wall time for grid x tolerance x method on
# three study scenes (MK + N1 + dilatancy + dilation + base slip, h_min = 25, to steady state;
# continuum/accuracy.py). 20-60 s per scene on one core (measured on this 2-core machine).
continuum:
  scenes: [gentle, steep, high_i]     # 24 deg e_n 0.5, 36 deg e_n 0.5, 42 deg e_n 0.1
  grids: [25, 50, 100, 200, 400]      # elements
  tols: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6]
  # ours reaches solve_ivp's error at about a tenth of its rtol (continuum/NUMERICS.md): a
  # finer ladder down to 1e-7 so that every ivp run's error lies on our measured front (the
  # ratio is read off measured runs only: a gap in the ladder understates it)
  method_tols: {bdf5: [1.0e-3, 3.0e-4, 1.0e-4, 3.0e-5, 1.0e-5, 3.0e-6, 1.5e-6, 1.0e-6, 7.0e-7,
                       5.0e-7, 3.0e-7, 2.0e-7, 1.0e-7]}
  methods: [bdf3, bdf5, ivp, be0.1]   # ours at order <= 3, ours (default, <= 5), solve_ivp BDF,
                                      # fixed-step backward Euler dt = 0.1
  be_grids: [50]                      # the fixed-step run only on the default grid
  repeats: 2                          # best wall time of this many runs (ours and solve_ivp)
  reference: {elements: 800, rtol: 1.0e-8}
  budget_s: 60                        # an ivp run over this is dropped (said in the log)
# DEM: bulk measures of the last dump window against core-seconds, one knob at a time from the
# base (the default workflow's small bed, L = 20 d and 500 disks, at 28 deg, e_n = 0.5, to
# t = 100; analysis/dem_accuracy.py). Errors are against each family's finest run; the
# seed-to-seed spread (four beds) is the noise floor. 11 LAMMPS runs and 7 settled beds:
# 345 core-s measured (24 min of wall time on this 2-core machine under a load of 6-9).
# Measured: seed spread 5.0 % in I_bulk, 1.2 % in v_avg (the tiny bed to t = 40: ~25 %);
# k_n = 2e4 against 2e6 moves I_bulk by 10 % and v_avg by 9 % (resolved), k_n = 2e5 against
# 2e6 and dt = 1e-4 against 5e-5 move v_avg by 2.7 % (about twice the floor) and I_bulk by
# 1 % or less (below it).
dem:
  e_n: 0.5
  angle: 28
  t_final: 100
  base: {dt: 1.0e-4, k_n: 2.0e+5, L: 20, n_flow: 500, n_snap: 60, seed: 1}
  dt: [5.0e-5, 2.0e-4]                 # halve and double the time step
  k_n: [2.0e+4, 2.0e+6]                # softer and stiffer (dt scaled: same steps per contact)
  beds: [{L: 40, n_flow: 1000}]        # double L at the same height
  n_snap: [30, 120]                    # averaging windows of 3 and 12 time units
  seeds: [2, 3, 4]                     # with the base's seed 1: the noise floor
