# `make results` runs with this profile (`snakemake --workflow-profile workflow/profiles/default`);
# a plain `snakemake --cores 2` runs without it, i.e. stops at the first failed job.
# Threads and resources live here, not in config/: a laptop has two cores, and one LAMMPS
# case per core uses them best (two cases side by side: 2.1x one case; one case on two MPI
# ranks: 1.04x, benchmarks/dem_cost.py).
cores: 2
# A failed case (say a LAMMPS run that lost atoms) fails alone; the other cases go on.
keep-going: true
rerun-incomplete: true
# One banner per job (its rule, outputs and log) and the progress; why each job runs is left
# out here (`snakemake -n` lists it; the last job's reason would list every result).
quiet: [reason]
