# Figures of the sweep (PNG for the report, PDF beside them).
FIGURES = ["cot_vs_speed", "torso_motion", "gait_diagrams", "duty_period"]
DIAGRAM_SPEED = f"{config['validation']['diagram_speed']:.2f}"


rule figures:
    input:
        table=rules.aggregate.output.cot,
        solutions=all_solutions(),
        config=RESOLVED_CONFIG,
    output:
        **{
            name: report(f"{RESULTS}/figures/{name}.png", caption=f"../report/{name}.rst",
                         category="Figures")
            for name in FIGURES
        },
        pdf=[f"{RESULTS}/figures/{name}.pdf" for name in FIGURES],
    params:
        outdir=RESULTS + "/figures",
    log:
        "logs/figures.log",
    shell:
        "gallop figures --table {input.table} {input.solutions} --config {input.config} "
        "--outdir {params.outdir} > {log} 2>&1"


rule animate:
    """One optimised stride of a gait at `validation.diagram_speed`, rendered headless."""
    input:
        solution=lambda wildcards: stored(wildcards.gait, DIAGRAM_SPEED),
        polish=polished,  # the point as the polish left it
        config=ancient(RESOLVED_CONFIG),
    output:
        report(RESULTS + "/figures/animations/{gait}.gif", caption="../report/animation.rst",
               category="Animations", labels={"gait": "{gait}"}),
    log:
        "logs/" + RESULTS + "/animate/{gait}.log",
    threads: 1
    resources:
        runtime=10,
        mem_mb=1500,
    shell:
        "gallop animate {input.solution} --config {input.config} --record-failed --out {output} "
        "> {log} 2>&1"
