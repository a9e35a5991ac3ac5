# Local runs on a 2-core machine: `snakemake --profile profiles/default`
cores: 2                  # one solve per core (each solve is single-threaded)
rerun-incomplete: true    # a killed run resumes without redoing finished solves
# a stored point is re-solved when its provenance is not today's (workflow/rules/common.smk,
# stale_flag), not because a rule's code or params moved: those triggers would re-solve
# every stored point after an edit of the solve rule
rerun-triggers: mtime
keep-going: true          # a failed job does not stop independent chains
printshellcmds: true
latency-wait: 5           # seconds to wait for output files on slow file systems
