# After a gait's chains: basin jumps and chain ends re-solved, then the mesh check.


rule polish:
    """Re-solves a gait's points that sit above their neighbours' line, from each
    neighbour, and its chain ends where no new limit binds, cold (gallop/polish.py).
    A better point replaces its file and verify report in place."""
    input:
        solutions=stored_sweep,
        config=ancient(RESOLVED_CONFIG),
    output:
        table=RESULTS + "/polish/{gait}.csv",
    log:
        "logs/" + RESULTS + "/polish/{gait}.log",
    benchmark:
        RESULTS + "/benchmarks/polish/{gait}.tsv"
    threads: 1
    resources:
        runtime=24 * 60,  # two cold solves and their chains, or a few basin jumps
        mem_mb=3000,
        cpus_per_task=1,
    params:
        results=RESULTS,
    shell:
        "gallop --log-level INFO polish --gait {wildcards.gait} --config {input.config} "
        "--results {params.results} --out {output.table} > {log} 2>&1"


rule mesh_check:
    """A gait's highest verified speed and one low speed re-solved on the doubled grid
    (gallop/mesh.py), after its polish."""
    input:
        polish=polished,
        config=ancient(RESOLVED_CONFIG),
    output:
        table=RESULTS + "/mesh/{gait}.csv",
    log:
        "logs/" + RESULTS + "/mesh/{gait}.log",
    benchmark:
        RESULTS + "/benchmarks/mesh/{gait}.tsv"
    threads: 1
    resources:
        runtime=8 * 60,  # up to max_iter_regrid iterations on four times the nodes, twice
        mem_mb=4000,
        cpus_per_task=1,
    params:
        results=RESULTS,
    shell:
        "gallop --log-level INFO mesh-check --gait {wildcards.gait} --config {input.config} "
        "--results {params.results} --out {output.table} > {log} 2>&1"
