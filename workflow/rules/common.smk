# Config validation, the sweep grid, the continuation input function and which stored
# points are valid.
import math
from pathlib import Path

from snakemake.utils import validate

from gallop.config import solve_sections, speed_grid, validate_config, write_config
from gallop.provenance import stale_marker, stored_point_state

validate(config, "../schemas/config.schema.yaml")
validate_config(config)  # cross-key rules (seed inside the sweep, ordered bounds)

# The run's config, written here when its content changes rather than by a rule: a
# fresh clone's modification times say nothing, so the jobs take these files as
# ancient() and a stored point is judged by its provenance (stored_point_state).
RESULTS = config["results_dir"]  # the study's results/, config/test.yaml's results-test/
SOLVE_CONFIG = f"{RESULTS}/config.yaml"  # the sections `gallop solve` reads
RESOLVED_CONFIG = f"{RESULTS}/config-full.yaml"  # all of it, for the simulation and figures
write_config(solve_sections(config), SOLVE_CONFIG, only_if_changed=True)
write_config(config, RESOLVED_CONFIG, only_if_changed=True)

SPEEDS = [f"{s:.2f}" for s in speed_grid(config["speeds"])]
SEED = f"{config['speeds']['seed']:.2f}"
GAITS = config["gaits"]


wildcard_constraints:
    gait=r"[TR]G[0GE2](-FL)?",
    speed=r"\d+\.\d\d",


def solution_path(gait, speed):
    return f"{RESULTS}/solutions/{gait}/v{speed}.h5"


_STATES = {}


def point_state(gait, speed):
    """stored_point_state of a point, read once per run (the DAG reads it many times)."""
    path = solution_path(gait, speed)
    if path not in _STATES:
        _STATES[path] = stored_point_state(path, config)
    return _STATES[path]


def stale_flag(wildcards):
    """{'stale': marker file} when the stored point is from another solver version or
    solve config, else {}. The marker, a file saying why, is written newer than the
    stored solution, so the solve reruns; the solve removes it."""
    marker = stale_marker(solution_path(wildcards.gait, wildcards.speed),
                          f"{RESULTS}/stale/{wildcards.gait}/v{wildcards.speed}.txt", config)
    return {} if marker is None else {"stale": str(marker)}


def stored(gait, speed, path=None):
    """A point's solution file (or another file of the point, `path`) as an input:
    ancient() while the point is valid, so that a fresh clone's modification times
    rerun nothing; a plain input when it is to be solved, so that what reads it
    follows the new file."""
    path = path or solution_path(gait, speed)
    valid = point_state(gait, speed) == "valid" and Path(path).is_file()
    return ancient(path) if valid else path


def stored_solution(wildcards):
    return stored(wildcards.gait, wildcards.speed)


def stored_sweep(wildcards):
    """Every point of a gait's sweep and its verify report (stored()), for the stages
    after its chains."""
    return [stored(wildcards.gait, s) for s in SPEEDS] + [
        stored(wildcards.gait, s, f"{RESULTS}/verify/{wildcards.gait}/v{s}.txt") for s in SPEEDS]


def polished(wildcards):
    """The gait's polish table as an input: ancient() once it exists and every point is
    valid (nothing will re-run the polish), else plain, so that a new polish reruns
    what reads the points after it."""
    path = f"{RESULTS}/polish/{wildcards.gait}.csv"
    done = Path(path).is_file() and all(point_state(wildcards.gait, s) == "valid" for s in SPEEDS)
    return ancient(path) if done else path


def solve_inputs(wildcards):
    """The neighbour toward the seed speed (the continuation chain's previous link, none
    for the seed, solved cold), the solve config, and the stale flag if any.

    A failed neighbour still serves: `gallop solve` follows its `warm_start` record back
    to the nearest successful solution. Both files are ancient(): a stored point is
    re-solved for its provenance (stale_flag), not for its neighbour's or the config
    file's modification time, nor when its neighbour is re-solved.
    """
    inputs = dict(stale_flag(wildcards), config=ancient(SOLVE_CONFIG))
    i, seed = SPEEDS.index(wildcards.speed), SPEEDS.index(SEED)
    if i != seed:
        inputs["warm"] = ancient(solution_path(wildcards.gait, SPEEDS[i - 1 if i > seed else i + 1]))
    return inputs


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
    return [f"{RESULTS}/benchmarks/solve/{g}/v{s}.tsv" for g in GAITS for s in SPEEDS]
