# SLURM through snakemake-executor-plugin-slurm: `snakemake --profile profiles/slurm`
executor: slurm
jobs: 100                 # solve jobs queued at once (chains limit real parallelism)
retries: 1                # resubmit a job once (node failure, preemption)
rerun-incomplete: true
# a stored point is re-solved when its provenance is not today's (workflow/rules/common.smk,
# stale_flag), not because a rule's code or params moved: those triggers would re-solve
# every stored point after an edit of the solve rule
rerun-triggers: mtime
keep-going: true
latency-wait: 60          # shared file systems can be slow to show new files
printshellcmds: true
default-resources:
  runtime: 60             # minutes, per job unless the rule says otherwise
  mem_mb: 3000
  cpus_per_task: 1        # each solve is single-threaded (MUMPS, one Ipopt)
# A cluster without accounting (e.g. a one-node test cluster) also needs:
#   slurm-no-account: true
#   slurm-status-command: squeue
