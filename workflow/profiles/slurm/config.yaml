# The same DAG on a SLURM cluster, through snakemake-executor-plugin-slurm (the `cluster`
# extra: pip install -e ".[cluster]"). From the repository on the cluster's login node:
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml
# One SLURM job per bed (settle) and one per DEM case (chute, then its analysis, grouped
# below), each on one core; runtime and mem_mb come from the cost model in
# workflow/lib/cost.py (workflow/rules/cluster.smk), and
# `python workflow/scripts/grid_cost.py --configfile config/paper.yaml` prints the totals.
# The sub-second jobs (continuum runs, fits, figures, scenes) run here, on the login node
# (localrules in workflow/rules/cluster.smk), instead of queueing one SLURM job each.
executor: slurm
jobs: 100                  # SLURM jobs queued or running at once
local-cores: 2             # cores for the local rules on the submitting host
# Site settings go here or on the command line, e.g.
#   --default-resources slurm_partition=short slurm_account=myproject
# Without slurm_account the plugin guesses one from sacct, and submits without an account
# when it cannot (plugin 2.8.0 accepts --slurm-no-account but does not use it).
default-resources:
  runtime: 10              # minutes; every rule that runs on the cluster sets its own
  mem_mb: 1000
# Job status through squeue: works with and without SLURM accounting storage (where there is
# none, sacct cannot answer and Snakemake would wait forever). The plugin falls back to sacct
# itself when MinJobAge is too short for squeue to still see finished jobs.
slurm-status-command: squeue
keep-going: true           # a failed case fails alone; the other cases go on
rerun-incomplete: true
printshellcmds: true
latency-wait: 60           # seconds for a shared file system to show a finished job's outputs
# A case's analysis runs in the same SLURM job, right after its chute (runtimes add up).
groups:
  dem_chute: dem_case
  analysis_case: dem_case
