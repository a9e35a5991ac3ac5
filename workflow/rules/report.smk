# `snakemake --report results/report.html` (results-test/ with the test config) gathers every output marked with report().
report: "../report/workflow.rst"
