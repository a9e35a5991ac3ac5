"""One point of the study, end to end: build, solve, check, write the solution file.

Public names: build_problem, solution_record, solve_to_file, solve_point.
"""

import logging
from pathlib import Path

import numpy as np

from gallop.metrics import footfall_from_events
from gallop.robot import coordinate_names

log = logging.getLogger(__name__)


def build_problem(config, gait, speed):
    """Robot, compiled node functions and the transcription of `gait` at `speed`."""
    from gallop.compiled import node_functions
    from gallop.dynamics import build_dynamics
    from gallop.robot import build_robot
    from gallop.transcription import build_nlp

    from gallop.config import REPO_ROOT

    robot = build_robot(config)
    cache = REPO_ROOT / config["solver"]["cache_dir"]  # relative paths: from the repository
    funcs = node_functions(robot, build_dynamics(robot), config["solver"]["compile"], cache)
    return robot, build_nlp(robot, funcs, gait, speed, config)


def solution_record(tr, result, attrs):
    """Solution dict (gallop.solution/1 layout) of a SolveResult on transcription `tr`."""
    traj = tr.unpack(result.x)
    traj["footfall"] = footfall_from_events(tr.gait, traj["durations"])
    x = np.asarray(result.x, float)
    # the entries of x the trajectory does not give back (the impulses' pyramid edge
    # weights, 4 per foot for 3 components): a warm start then resumes at x itself
    off = np.flatnonzero(np.abs(tr.pack(traj) - x) > 1e-12 * np.maximum(1.0, np.abs(x)))
    traj["solver"] = dict(lam_x=result.lam_x, lam_g=result.lam_g, x_index=off, x_value=x[off])
    traj["attrs"] = dict(attrs, gait=tr.gait.id, speed=float(tr.speed), success=bool(result.success),
                         solver_status=result.status, cot=float(result.cot),
                         iterations=int(result.iterations), solve_time_s=float(result.solve_time_s),
                         intervals=np.array(tr.intervals))
    return traj


def _verified(tr, config, provenance):
    from gallop.verify import verify_solution

    def accept(result):
        record = solution_record(tr, result, {"provenance": provenance, "warm_start": "cold"})
        checks, _ = verify_solution(record, config)
        bad = [c.name for c in checks if not c.ok]
        if bad:
            log.warning("converged but failed verify: %s", ", ".join(bad))
        return not bad

    return accept


def solve_to_file(config, gait, speed, out, seed=None, seed_path=None, provenance=None,
                  attempt=True):
    """Solve and write `out` atomically, converged or not; return the SolveResult.

    With `attempt` false the warm step is given up: `out` records its start point
    as a failure (gallop.solve.not_attempted).
    """
    from gallop.solve import not_attempted, solve_cold, solve_warm
    from gallop.storage import write_solution
    from gallop.verify import verify_solution

    robot, tr = build_problem(config, gait, speed)
    if seed is None:
        result = solve_cold(tr, config, accept=_verified(tr, config, provenance))
    elif not attempt:
        result = not_attempted(tr, seed)
    else:
        result = solve_warm(tr, config, seed, accept=_verified(tr, config, provenance))
    provenance = dict(provenance or {}, stages=result.stages)
    record = solution_record(tr, result, {"warm_start": str(seed_path) if seed_path else "cold",
                                          "provenance": provenance})
    _, derived = verify_solution(record, config)
    record["attrs"]["impact_energy_loss_J"] = float(derived["impact_energy_loss_J"])
    write_solution(out, record, coordinate_names(robot.model), robot.joint_names)
    return result


def _last_success(seed, path):
    """Follow the warm-start records of failed solves back to a converged one.

    A failed solve stores the file it started from, so a chain continues from the
    nearest success between it and the seed; (None, None) when there is none.
    """
    from gallop.storage import read_solution

    seen = set()
    while not seed["attrs"]["success"]:
        log.warning("%s did not converge; following its warm start", path)
        path = seed["attrs"]["warm_start"]
        if path == "cold" or path in seen or not Path(path).is_file():
            return None, None
        seen.add(path)
        seed = read_solution(path)
    return seed, path


def solve_point(config, gait, speed, out, warm_start=None, provenance=None):
    """One point of a continuation chain: cold without `warm_start` (a solution file),
    else warm from it or, when it failed, from the nearest success it leads back to.

    Past a run of failures (a gait's end of range) a step from farther away than
    `solver.warm_gap_max` is not attempted (each such step had cost 1000 + 1000
    iterations), and a step over failed speeds gets no half steps: the intermediate
    speeds failed at every half already, and the same halves from the same seed would
    repeat those runs exactly. Returns the SolveResult; `out` is written either way. The
    file's provenance keeps the run's config (`provenance`, made by the caller), so
    that such a step's point stays valid; the decision is in the log.
    """
    from gallop.config import merge
    from gallop.errors import InputError
    from gallop.storage import read_solution

    if warm_start is None:
        return solve_to_file(config, gait, speed, out, None, None, provenance)
    start = read_solution(warm_start)
    if start["attrs"]["gait"] != gait.id:
        raise InputError(f"warm-start file {warm_start} is gait {start['attrs']['gait']}, not {gait.id}")
    failed = not start["attrs"]["success"]
    seed, seed_path = _last_success(start, warm_start)
    attempt = True
    if seed is None:
        # nothing converged down to the chain's cold seed: no start to continue from,
        # so the step is recorded as given up from the file it was handed
        log.warning("no converged solve in the warm-start chain of %s: not attempted", warm_start)
        seed, seed_path, attempt = start, warm_start, False
    elif failed:
        gap = abs(speed - float(seed["attrs"]["speed"]))
        if gap > config["solver"]["warm_gap_max"] + 1e-9:
            log.warning("nearest converged speed %.2f m/s is %.2f m/s away (solver.warm_gap_max "
                        "%.2f): not attempted", seed["attrs"]["speed"], gap,
                        config["solver"]["warm_gap_max"])
            attempt = False
        elif config["solver"]["warm_halvings"]:
            log.warning("stepping over failed speeds from %.2f m/s: no half steps",
                        seed["attrs"]["speed"])
            config = merge(config, {"solver": {"warm_halvings": 0}})
    return solve_to_file(config, gait, speed, out, seed, seed_path, provenance, attempt)
