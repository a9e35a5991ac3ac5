# `snakemake --report results/report.html` gathers every output marked with report().
report: "../report/workflow.rst"
