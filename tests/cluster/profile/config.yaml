# profiles/slurm plus what a one-node test cluster without accounting needs.
executor: slurm
jobs: 4
retries: 0
rerun-incomplete: true
latency-wait: 10
printshellcmds: true
slurm-no-account: true              # no slurmdbd: submit without --account
slurm-status-command: squeue        # sacct needs accounting; squeue does not
slurm-init-seconds-before-status-checks: 5
slurm-keep-successful-logs: true    # the test reads the job ids from these logs
default-resources:
  runtime: 60
  mem_mb: 3000
  cpus_per_task: 1
