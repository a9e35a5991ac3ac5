# Tables of the sweep.


rule aggregate:
    input:
        solutions=all_solutions(),
        benchmarks=all_benchmarks(),
        verify=[f"results/verify/{g}/v{s}.txt" for g in GAITS for s in SPEEDS],
        validation=all_validations(),
    output:
        cot=report("results/tables/cot.csv", caption="../report/cot_table.rst", category="Tables"),
        wide=report("results/tables/cot_wide.csv", caption="../report/cot_wide.rst", category="Tables"),
        feasible=report("results/tables/feasible_range.csv", caption="../report/feasible.rst",
                        category="Tables"),
        benchmarks=report("results/tables/benchmarks.csv", caption="../report/benchmarks.rst",
                          category="Tables"),
        verify=report("results/tables/verify.csv", caption="../report/verify.rst", category="Tables"),
        validation=report("results/tables/validation.csv", caption="../report/validation.rst",
                          category="Tables"),
    log:
        "logs/aggregate.log",
    shell:
        "gallop aggregate {input.solutions} --benchmarks {input.benchmarks} "
        "--verify {input.verify} --validation {input.validation} --outdir results/tables > {log} 2>&1"
