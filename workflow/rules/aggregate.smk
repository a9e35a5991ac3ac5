# Tables of the sweep.


rule aggregate:
    input:
        solutions=all_solutions(),
        benchmarks=all_benchmarks(),
        verify=[f"{RESULTS}/verify/{g}/v{s}.txt" for g in GAITS for s in SPEEDS],
        validation=all_validations(),
        polish=[f"{RESULTS}/polish/{g}.csv" for g in GAITS],
        mesh=[f"{RESULTS}/mesh/{g}.csv" for g in GAITS],
        config=RESOLVED_CONFIG,
    output:
        cot=report(RESULTS + "/tables/cot.csv", caption="../report/cot_table.rst", category="Tables"),
        wide=report(RESULTS + "/tables/cot_wide.csv", caption="../report/cot_wide.rst", category="Tables"),
        feasible=report(RESULTS + "/tables/feasible_range.csv", caption="../report/feasible.rst",
                        category="Tables"),
        limits=report(RESULTS + "/tables/limits.csv", caption="../report/limits.rst", category="Tables"),
        torso=report(RESULTS + "/tables/torso.csv", caption="../report/torso_table.rst", category="Tables"),
        polish=report(RESULTS + "/tables/polish.csv", caption="../report/polish.rst", category="Tables"),
        mesh=report(RESULTS + "/tables/mesh_check.csv", caption="../report/mesh_check.rst",
                    category="Tables"),
        benchmarks=report(RESULTS + "/tables/benchmarks.csv", caption="../report/benchmarks.rst",
                          category="Tables"),
        verify=report(RESULTS + "/tables/verify.csv", caption="../report/verify.rst", category="Tables"),
        validation=report(RESULTS + "/tables/validation.csv", caption="../report/validation.rst",
                          category="Tables"),
    params:
        outdir=RESULTS + "/tables",
    log:
        "logs/aggregate.log",
    shell:
        "gallop aggregate {input.solutions} --benchmarks {input.benchmarks} "
        "--verify {input.verify} --validation {input.validation} --polish {input.polish} "
        "--mesh {input.mesh} --config {input.config} "
        "--outdir {params.outdir} > {log} 2>&1"
