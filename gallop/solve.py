"""Solving one gait at one speed with Ipopt (MUMPS, exact Hessian, one thread).

Cold: from the generated guess, a squared-torque stage, then the CoT stage (|power|
in the form of `objective.power_abs`, plus a small torque regulariser), first on
`guess.coarse_grid` and then on the study's grid; each guessed stride period in
`guess.stride_periods` is tried, and with `guess.mirror_twin` the twin gait's cold
solve mirrored, and the lowest-CoT verified result kept.
Warm: the CoT stage from a stored neighbour (primal and multipliers when the grids
match, resampled per domain otherwise); a failed warm step (not converged, or
rejected by the caller's check) is retried with the other of Ipopt's line searches
(`solver.warm_retry_line_search`), in two half steps of speed (`solver.warm_halvings`),
then from the squared-torque stage at the target speed (`solver.warm_torque_restart`)
and, optionally, from Ipopt's restoration phase (`solver.warm_retry_restoration`).

Public names: SolveResult, ipopt_options, solve_cold, solve_warm, not_attempted,
warm_start_vector.
"""

import logging
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from gallop.guess import guess_trajectory
from gallop.quadrature import resample_domain

log = logging.getLogger(__name__)

OTHER_LINE_SEARCH = {"filter": "cg-penalty", "cg-penalty": "filter"}  # Ipopt's line_search_method


@dataclass
class SolveResult:
    """What a solve returns, converged or not.

    `stages` lists every Ipopt run behind it as (name, status, iterations, seconds,
    CoT of its end point); the solution file keeps it in its provenance. `violation`
    is the largest constraint or bound violation at x (`_violation`), inf where x is
    not a point of this problem's own run.
    """

    success: bool
    status: str
    iterations: int
    solve_time_s: float
    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    cot: float
    stages: list = field(default_factory=list)
    violation: float = float("inf")


def ipopt_options(solver_cfg, warm, max_iter, restoration_start=False, from_solution=False):
    """Ipopt options of one run.

    `warm`: from a neighbour's solution with its multipliers; `from_solution`: from a
    converged point of another grid without them (a refinement, a resampled seed);
    `restoration_start`: begin with Ipopt's feasibility restoration.
    """
    opts = {
        "ipopt.tol": solver_cfg["tol"],
        "ipopt.constr_viol_tol": solver_cfg["constr_viol_tol"],
        "ipopt.max_iter": max_iter,
        "ipopt.linear_solver": solver_cfg["linear_solver"],
        "ipopt.print_level": solver_cfg["print_level"],
        "ipopt.hessian_approximation": "exact",
        # CoT ~ 0.3 spread over thousands of power slacks: without scaling the barrier
        # term outweighs their objective gradient and holds them far above |u qdot|
        "ipopt.obj_scaling_factor": solver_cfg["objective_scale"],
        "ipopt.mumps_mem_percent": 200,
        "ipopt.mu_strategy": solver_cfg["mu_strategy"],
        # from a guess the filter; from a neighbour's optimum whichever converged more
        # steps (the penalty under box 600, the filter under 3e4: config.yaml, README)
        "ipopt.line_search_method": solver_cfg["line_search_warm" if warm else "line_search_cold"],
        "print_time": False,
    }
    if warm:
        # Ipopt clips starting multipliers at warm_start_mult_init_max (default 1e6); ours
        # reach 1.6e4, 1.6e6 after the objective scaling, and the clipped ones made a
        # converged point look 1e5 dual-infeasible (17 iterations to re-solve it, not 2).
        # mu_init acts only under mu_strategy monotone: the adaptive barrier sets its own
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                     "ipopt.warm_start_mult_init_max": 1e20,
                     # how far the neighbour's point and multipliers are moved off their
                     # bounds: in the slack form of |p| 1e-6 halved the warm iterations
                     # against 1e-8 (config.yaml, solver.warm_bound_push)
                     "ipopt.warm_start_bound_push": solver_cfg["warm_bound_push"],
                     "ipopt.warm_start_mult_bound_push": solver_cfg["warm_bound_push"],
                     "ipopt.warm_start_slack_bound_push": solver_cfg["warm_bound_push"]})
    elif from_solution:
        # Ipopt's default moves a start 1e-2 (relative) off its bounds and slacks, which
        # undoes much of a converged coarse point: refining RGE's 3/2 point onto 10/5
        # took 435 iterations at 1e-6 against 750 (config.yaml, solver.refine_bound_push)
        push = solver_cfg["refine_bound_push"]
        opts.update({"ipopt.bound_push": push, "ipopt.bound_frac": push,
                     "ipopt.slack_bound_push": push, "ipopt.slack_bound_frac": push})
    if restoration_start:
        # first the feasibility problem with a proximity term to the start: the point
        # nearest the neighbour's that meets the new speed, then the CoT; Ipopt's
        # restoration phase exists only in its filter line search
        opts.update({"ipopt.start_with_resto": "yes", "ipopt.line_search_method": "filter"})
    return opts


def _run(tr, stage, x0, solver_cfg, max_iter, lam=None, restoration_start=False,
         from_solution=False):
    opts = ipopt_options(solver_cfg, lam is not None, max_iter, restoration_start, from_solution)
    if stage == "torque":  # only a starting point for the CoT stage: a loose tolerance
        opts.update({"ipopt.tol": 1e-4, "ipopt.acceptable_tol": 1e-3})
    derivs = tr.derivatives(stage)  # structured exact derivatives (gallop.derivatives)
    opts.update(jac_g=derivs["jac_g"], hess_lag=derivs["hess_lag"])
    solver = ca.nlpsol(f"gallop_{stage}", "ipopt", tr.nlp(stage), opts)
    args = dict(x0=np.clip(x0, tr.lbx, tr.ubx), lbx=tr.lbx, ubx=tr.ubx, lbg=tr.lbg, ubg=tr.ubg)
    if lam is not None:
        args.update(lam_x0=lam[0], lam_g0=lam[1])
    start = time.perf_counter()
    sol = solver(**args)
    elapsed = time.perf_counter() - start
    stats = solver.stats()
    x = np.array(sol["x"]).ravel()
    cot = _cot(tr, x)
    log.info("%s stage: %s, %d iterations, %.1f s, CoT %.4f", stage, stats["return_status"],
             stats["iter_count"], elapsed, cot)
    success = stats["return_status"] == "Solve_Succeeded" or (
        stage == "torque" and stats["return_status"] == "Solved_To_Acceptable_Level")
    return SolveResult(success, stats["return_status"],
                       int(stats["iter_count"]), elapsed, x, np.array(sol["lam_x"]).ravel(),
                       np.array(sol["lam_g"]).ravel(), cot,
                       [(stage, stats["return_status"], int(stats["iter_count"]), elapsed, cot)],
                       _violation(tr, x))


def _violation(tr, x):
    """The largest violation of tr's constraints and bounds at x, in the NLP's units.

    Not Ipopt's inf_pr: on RG2's test-config NLP that was 0.80 times this, in every
    iterate, for the constraint that set it (presumably Ipopt's gradient-based scaling).
    """
    g = np.array(ca.Function("g", [tr.x], [tr.g])(x)).ravel()
    return float(max(np.max(tr.lbg - g, initial=0.0), np.max(g - tr.ubg, initial=0.0),
                     np.max(tr.lbx - x, initial=0.0), np.max(x - tr.ubx, initial=0.0)))


def _cot(tr, x):
    # CoT of the trajectory itself (|u qdot|, not the slacks the torque stage leaves loose)
    return float(ca.Function("cot", [tr.x], [tr.objectives["cot_exact"]])(x))


def not_attempted(tr, seed):
    """The result of a warm step given up before solving: its start point, recorded
    as a failure (status Not_Attempted), so that the chain's file exists."""
    x0, lam = warm_start_vector(tr, seed)
    x0 = np.clip(x0, tr.lbx, tr.ubx)
    lam_x, lam_g = lam if lam is not None else (np.zeros(x0.size), np.zeros(tr.lbg.size))
    cot = _cot(tr, x0)
    return SolveResult(False, "Not_Attempted", 0, 0.0, x0, lam_x, lam_g, cot,
                       [("not attempted", "Not_Attempted", 0, 0.0, cot)])


def _combine(first, second):
    second.iterations += first.iterations
    second.solve_time_s += first.solve_time_s
    second.stages = first.stages + second.stages
    return second


def _torque_then_cot(tr, config, traj, torque_max_iter, cot_max_iter, cot_from_solution=False):
    """Squared-torque stage from the trajectory `traj`, then the CoT stage from its end.

    The torque stage runs without power slacks, which it leaves loose for the barrier
    to wander in (TG2, RG2 on 3/2: 800 to 1052 iterations with them, 35 to 70 without).
    """
    from gallop.transcription import build_nlp

    plain = tr
    if tr.slack_abs:
        plain = build_nlp(tr.robot, tr.funcs, tr.gait, tr.speed,
                          dict(config, objective=dict(config["objective"], power_abs="smooth")))
    first = _run(plain, "torque", plain.pack(traj), config["solver"], torque_max_iter)
    x0 = tr.pack(plain.unpack(first.x)) if plain is not tr else first.x
    return _combine(first, _run(tr, "cot", x0, config["solver"], cot_max_iter,
                                from_solution=cot_from_solution))


def _cold_stages(tr, config, period, cot_max_iter=None):
    """Squared-torque stage, then CoT stage, from the generated guess of `period`."""
    guess = guess_trajectory(tr.robot, tr.gait, tr.speed, tr.intervals, config["guess"], period)
    return _torque_then_cot(tr, config, guess, config["solver"]["max_iter"],
                            cot_max_iter or config["solver"]["max_iter"])


def _torque_restart(tr, config, x0):
    """The target speed solved afresh from the neighbour's point `x0`: the squared-torque
    stage, then the CoT stage from its end, as from a guess but without multipliers.

    Measured at TGG's upward chain end: 4.0 -> 4.1 m/s failed directly, in halves and in
    quarters (3,659 iterations) and with the filter line search; from 4.0 m/s the
    torque stage converged in 170 iterations and the CoT stage in 624, CoT 0.376
    against the chain's 0.416 at 4.0 m/s: another basin, which the chain had missed.
    """
    limit = config["solver"]["max_iter_warm"]
    result = _torque_then_cot(tr, config, tr.unpack(x0), limit, limit, cot_from_solution=True)
    result.stages = [(f"restart from the torque stage: {name}", *rest) for name, *rest in result.stages]
    return result


def _coarse_stage(tr, config, period):
    """The guess of `period` solved on `guess.coarse_grid` (torque then CoT stage).

    Its optimum is only a start: past max_iter_coarse it is refined as it stands.
    Measured: RG2 at 2 m/s on the default grid did not converge cold within 40 min,
    but did in 985 iterations (375 s) from its 3/2-grid solution (119 s).
    """
    from gallop.transcription import build_nlp

    coarse_cfg = dict(config, grid=config["guess"]["coarse_grid"],
                      objective=dict(config["objective"], power_abs=config["guess"]["coarse_power_abs"]))
    coarse = build_nlp(tr.robot, tr.funcs, tr.gait, tr.speed, coarse_cfg)
    result = _cold_stages(coarse, coarse_cfg, period, config["solver"]["max_iter_coarse"])
    result.x = warm_start_vector(tr, coarse.unpack(result.x))[0]  # resampled onto tr's grid
    return result


def _refine(tr, config, coarse_result):
    fine = _run(tr, "cot", coarse_result.x, config["solver"], config["solver"]["max_iter"],
                from_solution=True)
    fine.stages = [("refine", *fine.stages[0][1:])]
    return _combine(coarse_result, fine)


def _rank(result, ok):
    # verified before merely converged before failed; then the lowest CoT, and among
    # failures the point nearest feasibility (a failure's CoT says little: TGE's mesh
    # check stopped at 0.2183, its torque restart after it at 0.3287)
    return (not ok, not result.success, result.cot if result.success else result.violation)


def _rejected(result):
    """`result`, a convergence the caller's check rejected, marked as a failure: a
    file's `success` means converged *and* checked, so no chain continues from it."""
    result.success, result.status = False, f"{result.status} (rejected)"
    return result


def _noted(result, note):
    """`result` of a single run, its stage named with `note` (how the run differed)."""
    name, *rest = result.stages[0]
    result.stages = [(f"{name} ({note})", *rest)]
    return result


def _label(stages, start, note):
    return [(f"{name} ({start}{note})", *rest) for name, *rest in stages]


def _mirrored_twin(tr, config):
    """tr's twin gait (FR-first <-> FL-first) solved cold from its own guesses, mirrored
    onto tr's gait (gallop.mirror) and solved there from that point.

    The A1 is nearly symmetric, so the twins' optima should nearly coincide, yet their
    cold solves end in different local optima: at 2 m/s TG0 0.2110, TG0-FL 0.1958, and
    TG0-FL mirrored and re-solved as TG0 0.1931 in 338 iterations (docs/measurements.md).
    """
    from gallop.gaits import get_gait, twin_id
    from gallop.metrics import footfall_from_events
    from gallop.mirror import mirror_solution
    from gallop.robot import coordinate_names
    from gallop.transcription import build_nlp

    twin_tr = build_nlp(tr.robot, tr.funcs, get_gait(twin_id(tr.gait.id)), tr.speed, config)
    # the twin's starts are ranked without the caller's check, which is the gait's: it
    # judges the mirror's re-solve
    twin = solve_cold(twin_tr, dict(config, guess=dict(config["guess"], mirror_twin=False)))
    twin.stages = [(f"{twin_tr.gait.id} {name}", *rest) for name, *rest in twin.stages]
    sol = twin_tr.unpack(twin.x)
    sol.update(footfall=footfall_from_events(twin_tr.gait, sol["durations"]),
               names=coordinate_names(tr.robot.model), attrs={"gait": twin_tr.gait.id})
    x0 = np.clip(warm_start_vector(tr, mirror_solution(sol, f"{twin_tr.gait.id} cold"))[0],
                 tr.lbx, tr.ubx)
    if not twin.success:  # a failure too is returned as a point of tr's gait: mirrored
        twin.x, twin.cot, twin.violation = x0, _cot(tr, x0), float("inf")
        twin.lam_x, twin.lam_g = np.zeros(x0.size), np.zeros(tr.lbg.size)
        return twin
    result = _run(tr, "cot", x0, config["solver"], config["solver"]["max_iter"], from_solution=True)
    result.stages = [(f"mirrored {twin_tr.gait.id}", *result.stages[0][1:])]
    return _combine(twin, result)


def solve_cold(tr, config, accept=None):
    """Cold solve of a transcription from generated guesses, one per stride period,
    and, with `guess.mirror_twin`, from the twin gait's cold solve mirrored.

    Each guess is solved on tr's grid, or with a distinct `guess.coarse_grid` (grid
    continuation) first on that grid and then refined onto tr's grid; the best
    result is kept. Every guess is refined, though the refinement costs 0.7 to 7 times
    the coarse stage: TG0's three coarse points at 2 m/s stopped at max_iter_coarse
    with CoT 0.42, 0.71 and 0.63, and refined to 0.2134, 0.2823 and 0.2523, so the
    lowest coarse CoT is no guide. The result's iterations, time and stages cover
    every guess; its point is the best one.

    Parameters
    ----------
    accept : callable(SolveResult) -> bool, optional
        Independent check of a converged result (e.g. verify). The lowest CoT among
        accepted results wins; without one, the lowest converged, marked as a
        failure (`_rejected`), then the lowest.
    """
    coarse = config["guess"].get("coarse_grid")
    if coarse and coarse != config["grid"]:
        def staged(period):
            return _refine(tr, config, _coarse_stage(tr, config, period))
    else:
        def staged(period):
            return _cold_stages(tr, config, period)
    starts = [(f"period {p:g} s", lambda p=p: staged(p)) for p in config["guess"]["stride_periods"]]
    if config["guess"]["mirror_twin"]:
        starts.append(("twin", lambda: _mirrored_twin(tr, config)))
    best, iterations, seconds, stages = None, 0, 0.0, []
    for start, solve in starts:
        result = solve()
        ok = result.success and (accept is None or accept(result))
        log.info("start %s: %s, CoT %.4f, %s", start, result.status, result.cot,
                 "passes the check" if ok else "rejected")
        iterations += result.iterations
        seconds += result.solve_time_s
        stages += _label(result.stages, start, "" if ok else ", rejected")
        if best is None or _rank(result, ok) < best[0]:
            best = (_rank(result, ok), result, start)
    (rejected, _, _), result, start = best
    log.info("kept start %s (CoT %.4f)", start, result.cot)
    result.iterations, result.solve_time_s, result.stages = iterations, seconds, stages
    return _rejected(result) if rejected and result.success else result


def warm_start_vector(tr, seed):
    """Decision vector (and multipliers when the grid matches) from a stored solution."""
    solver = seed.get("solver")
    if solver is not None and solver["lam_x"].shape[0] == tr.layout.size and \
            solver["lam_g"].shape[0] == tr.lbg.shape[0]:
        if "x" in solver:  # a file of the layout before x was left out
            x = np.asarray(solver["x"], float)
        else:  # x is the trajectory packed, but for the entries stored beside it
            x = tr.pack(seed)
            x[solver["x_index"]] = solver["x_value"]
        return x, (np.asarray(solver["lam_x"], float), np.asarray(solver["lam_g"], float))
    # another grid: each domain resampled by the transcription's own interpolants at
    # the new nodes (the durations stay), so the collocation holds to interpolation error
    parts = {k: [] for k in ("q", "v", "a", "u", "f")}
    for d, n in enumerate(tr.node_counts()):
        idx = np.flatnonzero(seed["domain"] == d)
        t = seed["t"][idx]
        q, v, a, (u, f) = resample_domain(np.linspace(t[0], t[-1], n), t, seed["q"][idx],
                                          seed["v"][idx], seed["a"][idx], (seed["u"][idx], seed["f"][idx]))
        for k, arr in zip(parts, (q, v, a, u, f)):
            parts[k].append(arr)
    traj = {k: np.concatenate(v) for k, v in parts.items()}
    traj["f"] = traj["f"].reshape(-1, 4, 3)
    traj["durations"], traj["impulse"] = seed["durations"], seed["impulse"]
    return tr.pack(traj), None


def _at_speed(tr, speed, config):
    """tr's gait and grid transcribed at another speed (same layout and multipliers)."""
    from gallop.transcription import build_nlp

    return build_nlp(tr.robot, tr.funcs, tr.gait, speed, config)


def _step(tr, config, x0, lam, from_speed, halvings, limit):
    """Warm step from a point at `from_speed` to tr's speed; a failed step is retried
    as two half steps (recursively, `halvings` deep), each from the one before with
    its multipliers."""
    result = _run(tr, "cot", x0, config["solver"], limit, lam, from_solution=lam is None)
    result.stages = [(f"warm step {from_speed:.3f} -> {tr.speed:.3f} m/s", *result.stages[0][1:])]
    if result.success or halvings == 0 or abs(tr.speed - from_speed) < 1e-9:
        return result  # at the same speed (a seed from another grid) a half step repeats it
    return _combine(result, _halves(tr, config, x0, lam, from_speed, halvings, limit))


def _halves(tr, config, x0, lam, from_speed, halvings, limit):
    """The step from `from_speed` to tr's speed as two half steps (each halved again
    when it fails, `halvings` deep in all)."""
    mid = _at_speed(tr, 0.5 * (from_speed + tr.speed), config)
    log.info("retrying in two halves through %.3f m/s", mid.speed)
    half = _step(mid, config, x0, lam, from_speed, halvings - 1, limit)
    if not half.success:
        half.violation = float("inf")  # a point of the half speed's problem, not of tr's
        return half
    rest = _step(tr, config, half.x, (half.lam_x, half.lam_g), mid.speed, halvings - 1,
                 config["solver"]["max_iter_warm"])
    return _combine(half, rest)


def solve_warm(tr, config, seed, accept=None):
    """CoT-stage solve warm-started from `seed` (a dict of gallop.storage.read_solution).

    A failed step is retried once with the other line search (filter or cg-penalty,
    `solver.warm_retry_line_search`), then in halves (`solver.warm_halvings`), then, if
    `solver.warm_torque_restart`, from the squared-torque stage at the target speed,
    then, if `solver.warm_retry_restoration`, once from Ipopt's restoration phase.

    Parameters
    ----------
    accept : callable(SolveResult) -> bool, optional
        Independent check of a converged result (e.g. verify): a rejected one counts
        as a failure for the retries, and is returned, marked as a failure
        (`_rejected`), only if no retry does better.

    When every attempt fails, the point returned (and stored) is the attempt's that
    ended nearest feasibility (SolveResult.violation), not the last fallback's.
    """
    solver_cfg = config["solver"]
    x0, lam = warm_start_vector(tr, seed)
    from_speed = float(seed["attrs"]["speed"])
    moves = abs(tr.speed - from_speed) > 1e-9  # not a seed re-solved on another grid
    # a seed on another grid is resampled without multipliers: a weaker start on more
    # nodes, which gets its own limit (TGE refined onto 20/10 crept along a valley for
    # 3,000 iterations, at CoT -1.3%, and converged in 3,662)
    regrid = lam is None and list(seed["attrs"].get("intervals", [])) != list(tr.intervals)
    limit = solver_cfg["max_iter_warm" if lam is not None else
                       "max_iter_regrid" if regrid else "max_iter"]
    rejected, attempts = [], []

    def ok(result):  # converged and accepted; a rejected convergence is kept aside
        attempts.append(result)
        good = result.success and (accept is None or accept(result))
        if result.success and not good:
            rejected.append(result)
        return good

    result = _step(tr, config, x0, lam, from_speed, 0, limit)
    good = ok(result)
    if not good and moves and solver_cfg["warm_retry_line_search"]:
        # each line search converges steps the other stops at max_iter_warm on: RG2
        # 2.0 -> 2.1 m/s (box 1e4) the filter in 622 iterations after the penalty's
        # 1000, RG0 2.0 -> 2.1 (box 600) the penalty in 221 after the filter's 1000,
        # where halves and restarts took thousands (docs/measurements.md)
        other = OTHER_LINE_SEARCH[solver_cfg["line_search_warm"]]
        log.info("warm step failed (%s); retrying with the %s line search", result.status, other)
        switched = dict(config, solver=dict(solver_cfg, line_search_warm=other))
        retry = _step(tr, switched, x0, lam, from_speed, 0, limit)
        result = _combine(result, _noted(retry, f"{other} line search"))
        good = ok(result)
    if not good and moves and solver_cfg["warm_halvings"] > 0:
        # RGG 1.1 -> 1.0 and TGG 2.0 -> 1.9 m/s failed at 1000 iterations and again at
        # 1000 from the restoration start; through the half speed they converged in
        # 204 + 242 and 292 + 155 (docs/measurements.md, half steps)
        log.info("warm step failed (%s)", result.status)
        result = _combine(result, _halves(tr, config, x0, lam, from_speed,
                                          solver_cfg["warm_halvings"], limit))
        good = ok(result)
    if not good and solver_cfg["warm_torque_restart"]:
        log.info("warm step failed (%s); restarting from the squared-torque stage", result.status)
        result = _combine(result, _torque_restart(tr, config, x0))
        good = ok(result)
    if not good and solver_cfg["warm_retry_restoration"]:
        # Measured at 2.0 -> 2.1 m/s with the filter line search: RG0 stopped at 1000
        # iterations from the plain start and converged in 555 from a restoration start;
        # with the penalty line search none of three such retries converged
        log.info("warm start failed (%s); retrying from a restoration phase", result.status)
        retry = _run(tr, "cot", x0, solver_cfg, limit, lam, restoration_start=True,
                     from_solution=lam is None)
        result = _combine(result, _noted(retry, "restoration start"))
        good = ok(result)
    if not good:  # a rejected convergence beats none; else the point nearest feasibility
        best = min(rejected, key=lambda r: r.cot) if rejected else \
            min(attempts, key=lambda r: r.violation)
        if best is not result:
            log.info("keeping the attempt %s (constraint violation %.2g, CoT %.4f)",
                     best.stages[-1][0], best.violation, best.cot)
        best.iterations, best.solve_time_s, best.stages = (result.iterations, result.solve_time_s,
                                                           result.stages)
        result = _rejected(best) if rejected else best
    return result
