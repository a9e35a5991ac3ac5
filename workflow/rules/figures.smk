# Figures of the sweep (PNG for the report, PDF beside them).
FIGURES = ["cot_vs_speed", "torso_motion", "gait_diagrams", "duty_period"]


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
