"""One point of the study, end to end: build, solve, check, write the solution file.

Public names: build_problem, solution_record, solve_to_file.
"""

import logging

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
    traj.update(x=result.x, lam_x=result.lam_x, lam_g=result.lam_g)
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
