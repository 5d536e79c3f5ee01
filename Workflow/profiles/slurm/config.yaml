# Snakemake 7 profile for a Slurm cluster (Debian 12 ships Snakemake 7.21): every rule becomes one sbatch
# job with the rule's threads, memory (resources.mem_mb) and time limit (resources.runtime, minutes).
#   snakemake --snakefile Workflow/Snakefile --configfile my-config.yaml --profile Workflow/profiles/slurm
# Set your partition/account in `cluster` below (or with --cluster on the command line). The smsm program
# and the data must be on a file system the compute nodes see.
cluster: >-
  mkdir -p slurm-logs &&
  sbatch --parsable
  --job-name=smsm-{rule}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output=slurm-logs/{rule}-%j.out
cluster-cancel: scancel
jobs: 50
latency-wait: 60
restart-times: 1
rerun-incomplete: true
keep-going: true
printshellcmds: true
max-jobs-per-second: 5
max-status-checks-per-second: 2
default-resources:
  - mem_mb=2000
  - runtime=60
