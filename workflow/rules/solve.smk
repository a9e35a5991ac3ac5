# One solve per (gait, speed), chained from the seed speed outward.


rule solve:
    input:
        unpack(solve_inputs),
    output:
        solution=RESULTS + "/solutions/{gait}/v{speed}.h5",
    params:
        warm=lambda wildcards, input: f"--warm-start {input.warm}" if "warm" in input.keys() else "",
        done=lambda wildcards, input: f" && rm -f {input.stale}" if "stale" in input.keys() else "",
    log:
        "logs/" + RESULTS + "/solve/{gait}/v{speed}.log",
    benchmark:
        RESULTS + "/benchmarks/solve/{gait}/v{speed}.tsv"
    threads: 1
    resources:
        runtime=solve_runtime,
        mem_mb=3000,
        cpus_per_task=1,
    shell:
        # exit 3 = did not converge: the file records it and the chain goes on
        "gallop --log-level INFO solve --gait {wildcards.gait} --speed {wildcards.speed} "
        "--config {input.config} {params.warm} --out {output.solution} > {log} 2>&1 "
        "|| test $? -eq 3{params.done}"


rule verify:
    input:
        solution=stored_solution,
    output:
        report=RESULTS + "/verify/{gait}/v{speed}.txt",
    log:
        "logs/" + RESULTS + "/verify/{gait}/v{speed}.log",
    threads: 1
    resources:
        runtime=10,
        mem_mb=1000,
    shell:
        # exit 1 = a check failed: recorded in the report, not a crashed workflow
        "gallop verify {input.solution} > {output.report}.tmp 2> {log} || test $? -eq 1; "
        "mv {output.report}.tmp {output.report}"
