# Config validation, the sweep grid and the continuation input function.
import math
from pathlib import Path

from snakemake.utils import validate

from gallop.config import solve_sections, speed_grid, validate_config

validate(config, "../schemas/config.schema.yaml")
validate_config(config)  # cross-key rules (seed inside the sweep, ordered bounds)

SPEEDS = [f"{s:.2f}" for s in speed_grid(config["speeds"])]
SEED = f"{config['speeds']['seed']:.2f}"
GAITS = config["gaits"]


wildcard_constraints:
    gait=r"[TR]G[0GE2](-FL)?",
    speed=r"\d+\.\d\d",


def solution_path(gait, speed):
    return f"results/solutions/{gait}/v{speed}.h5"


def previous_speed_solution(wildcards):
    """The neighbour toward the seed speed: the continuation chain's previous link.

    The seed has none (solved cold). A failed neighbour still serves: `gallop solve`
    follows its `warm_start` record back to the nearest successful solution.
    """
    i, seed = SPEEDS.index(wildcards.speed), SPEEDS.index(SEED)
    if i == seed:
        return {}
    return {"warm": solution_path(wildcards.gait, SPEEDS[i - 1 if i > seed else i + 1])}


def solve_runtime(wildcards):
    """Minutes for a solve job: a cold seed tries every guessed stride period (with
    guess.mirror_twin the twin gait's too, then re-solves its mirror); a warm step that
    fails, its retry with the other line search and each of its half steps can take
    max_iter_warm iterations (8 runs with warm_halvings 2), and so can the two stages
    of the torque restart, at 0.6 s per iteration, twice this machine's."""
    if wildcards.speed == SEED:
        twin = config["guess"]["mirror_twin"]
        return 60 * len(config["guess"]["stride_periods"]) * (2 if twin else 1) + (30 if twin else 0)
    solver = config["solver"]
    runs = (2 ** (solver["warm_halvings"] + 1) - 1 + (1 if solver["warm_retry_line_search"] else 0)
            + (2 if solver["warm_torque_restart"] else 0))
    return max(60, math.ceil(runs * solver["max_iter_warm"] * 0.6 / 60))


def all_solutions():
    return [solution_path(g, s) for g in GAITS for s in SPEEDS]


def all_benchmarks():
    return [f"results/benchmarks/solve/{g}/v{s}.tsv" for g in GAITS for s in SPEEDS]


rule resolved_config:
    """The merged configuration of this run, read by the simulation and figures."""
    output:
        "results/config-full.yaml",
    params:
        config=config,
    log:
        "logs/resolved_config.log",
    run:
        from gallop.config import write_config

        write_config(params.config, output[0])


rule solve_config:
    """The sections of the merged configuration a solution depends on, read by the
    solves: an edit elsewhere (simulation, figure speeds, the sweep's range) re-solves
    nothing (gallop.config.solve_sections)."""
    output:
        "results/config.yaml",
    params:
        config=solve_sections(config),
    log:
        "logs/solve_config.log",
    run:
        from gallop.config import write_config

        write_config(params.config, output[0])
