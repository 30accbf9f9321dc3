# Snakemake profile for a Slurm cluster: snakemake --profile profiles/slurm
# Needs the executor plugin (pinned in environment.txt). Set your account and
# partition below, or on the command line:
#   snakemake --profile profiles/slurm --default-resources slurm_account=<acct> slurm_partition=<part>
executor: slurm
jobs: 50
latency-wait: 60
default-resources:
  slurm_account: "none"      # replace with your account
  runtime: 30                # minutes per job
  mem_mb: 2000
# The timing rules ask for every core given with --cores; on a cluster give them a node's worth
# (the everyday scaling sweep and the summary's twins run on one core).
set-threads:
  summary_runs: 8
  summary_runs_benchmark: 8
  scaling_benchmark: 8
