# gallop: energy-optimal gallops of the Unitree A1. Wiring only; logic is in gallop/.
from snakemake.utils import min_version

min_version("9.0")


configfile: "config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/solve.smk"
include: "workflow/rules/polish.smk"
include: "workflow/rules/validate.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        rules.aggregate.output,
        rules.figures.output,
        [f"{RESULTS}/figures/animations/{g}.gif" for g in GAITS if DIAGRAM_SPEED in SPEEDS],
