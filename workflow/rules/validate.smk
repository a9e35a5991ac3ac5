# MuJoCo validation: the optimised gaits at `simulation.speeds` under the QP controller.
SIM_SPEEDS = [f"{s:.2f}" for s in config["simulation"]["speeds"]]


def all_validations():
    return [f"{RESULTS}/validation/{g}/v{s}.json" for g in GAITS for s in SIM_SPEEDS if s in SPEEDS]


rule simulate:
    input:
        solution=stored_solution,
        polish=polished,  # the point as the polish left it
        config=ancient(RESOLVED_CONFIG),
    output:
        report=RESULTS + "/validation/{gait}/v{speed}.json",
    log:
        "logs/" + RESULTS + "/simulate/{gait}/v{speed}.log",
    benchmark:
        RESULTS + "/benchmarks/simulate/{gait}/v{speed}.tsv"
    threads: 1
    resources:
        runtime=30,
        mem_mb=1500,
        cpus_per_task=1,
    shell:
        "gallop simulate {input.solution} --config {input.config} --record-failed "
        "--out {output.report} > {log} 2>&1"
