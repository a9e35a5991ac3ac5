# Local runs on a 2-core machine: `snakemake --profile profiles/default`
cores: 2                  # one solve per core (each solve is single-threaded)
rerun-incomplete: true    # a killed run resumes without redoing finished solves
keep-going: true          # a failed job does not stop independent chains
printshellcmds: true
latency-wait: 5           # seconds to wait for output files on slow file systems
