"""Choice among cold-solve guesses (gallop.solve.solve_cold): the lowest CoT that
converged and passed the independent check wins, and the effort of every guess is
counted; a failed warm step is retried in half steps of speed and, optionally, from a
restoration phase. The staged solves are replaced by recorded outcomes; the real
solves are exercised in test_solve.py."""

from types import SimpleNamespace

import numpy as np
import pytest

import gallop.solve as solve
from gallop.solve import SolveResult


def _result(success, status, cot, iterations, violation=1e-9):
    return SolveResult(success, status, iterations, 10.0 * iterations, np.array([cot]), np.zeros(1),
                       np.zeros(1), cot, [("cot", status, iterations, 10.0 * iterations, cot)],
                       violation)


def test_lowest_verified_cot_wins_and_effort_is_summed(monkeypatch):
    outcomes = {
        0.30: _result(True, "Solve_Succeeded", 0.25, 100),
        0.36: _result(True, "Solve_Succeeded", 0.20, 200),  # converged, fails the check
        0.42: _result(False, "Maximum_Iterations_Exceeded", 0.10, 300),
        0.48: _result(True, "Solve_Succeeded", 0.24, 50),
    }
    monkeypatch.setattr(solve, "_cold_stages", lambda tr, config, period: outcomes[period])
    config = {"guess": {"stride_periods": list(outcomes), "coarse_grid": None, "mirror_twin": False},
              "grid": {}}
    best = solve.solve_cold(None, config, accept=lambda r: r.cot != 0.20)
    assert best.cot == 0.24
    assert best.iterations == 650 and best.solve_time_s == 6500.0
    names = [s[0] for s in best.stages]
    assert names == ["cot (period 0.3 s)", "cot (period 0.36 s, rejected)",
                     "cot (period 0.42 s, rejected)", "cot (period 0.48 s)"]


def test_the_mirrored_twin_competes_with_the_guesses(monkeypatch):
    outcomes = {0.30: _result(True, "Solve_Succeeded", 0.21, 100),
                0.36: _result(True, "Solve_Succeeded", 0.23, 100)}
    twin = _result(True, "Solve_Succeeded", 0.19, 400)
    monkeypatch.setattr(solve, "_cold_stages", lambda tr, config, period: outcomes[period])
    monkeypatch.setattr(solve, "_mirrored_twin", lambda tr, config: twin)
    config = {"guess": {"stride_periods": list(outcomes), "coarse_grid": None, "mirror_twin": True},
              "grid": {}}
    best = solve.solve_cold(None, config, accept=lambda r: True)
    assert best.cot == 0.19 and best.iterations == 600
    assert [s[0] for s in best.stages][-1] == "cot (twin)"
    # rejected by the check, the twin's point loses to the guesses
    best = solve.solve_cold(None, config, accept=lambda r: r.cot != 0.19)
    assert best.cot == 0.21 and best.success


def test_without_an_accepted_guess_a_converged_one_is_preferred(monkeypatch):
    outcomes = {0.30: _result(False, "Maximum_Iterations_Exceeded", 0.1, 10),
                0.36: _result(True, "Solve_Succeeded", 0.3, 10),
                0.42: _result(True, "Solve_Succeeded", 0.2, 10)}
    monkeypatch.setattr(solve, "_cold_stages", lambda tr, config, period: outcomes[period])
    config = {"guess": {"stride_periods": list(outcomes), "coarse_grid": None, "mirror_twin": False},
              "grid": {}}
    best = solve.solve_cold(None, config, accept=lambda r: False)
    # the converged point is kept but recorded as a failure, so no chain starts from it
    assert best.cot == 0.2 and not best.success
    assert best.status == "Solve_Succeeded (rejected)"


def test_without_a_converged_guess_the_one_nearest_feasibility_is_kept(monkeypatch):
    # not the lowest CoT: an infeasible point's CoT can be anything
    outcomes = {0.30: _result(False, "Maximum_Iterations_Exceeded", 0.10, 10, violation=3.0),
                0.36: _result(False, "Maximum_Iterations_Exceeded", 0.30, 10, violation=2e-4),
                0.42: _result(False, "Restoration_Failed", 0.20, 10, violation=0.5)}
    monkeypatch.setattr(solve, "_cold_stages", lambda tr, config, period: outcomes[period])
    config = {"guess": {"stride_periods": list(outcomes), "coarse_grid": None, "mirror_twin": False},
              "grid": {}}
    best = solve.solve_cold(None, config, accept=lambda r: True)
    assert best.cot == 0.30 and not best.success and best.iterations == 30


def test_with_a_coarse_grid_every_guess_is_refined(monkeypatch):
    coarse = {0.30: _result(False, "Maximum_Iterations_Exceeded", 0.42, 600),
              0.36: _result(False, "Maximum_Iterations_Exceeded", 0.71, 600),
              0.42: _result(False, "Maximum_Iterations_Exceeded", 0.63, 600)}
    refined = {0.42: _result(True, "Solve_Succeeded", 0.29, 1000),
               0.71: _result(True, "Solve_Succeeded", 0.21, 1000),
               0.63: _result(True, "Solve_Succeeded", 0.24, 1000)}
    monkeypatch.setattr(solve, "_coarse_stage", lambda tr, config, period: coarse[period])
    monkeypatch.setattr(solve, "_refine", lambda tr, config, start: refined[start.cot])
    config = {"guess": {"stride_periods": list(coarse), "coarse_grid": {"intervals_single": 3},
                        "mirror_twin": False},
              "grid": {"intervals_single": 10}}
    best = solve.solve_cold(None, config, accept=lambda r: True)
    # the worst coarse point refines to the best CoT (TG0 at 2 m/s did so)
    assert best.cot == 0.21 and best.iterations == 3000


def _start_with_multipliers(monkeypatch):
    """A warm start that carries the neighbour's multipliers, as a stored solution does."""
    monkeypatch.setattr(solve, "warm_start_vector", lambda tr, seed: (np.zeros(1), (np.zeros(1),) * 2))


@pytest.mark.parametrize("first_ok, retry_enabled, calls", [
    (True, True, [False]),            # converged: no retry
    (False, True, [False, True]),     # failed: once more from the restoration phase
    (False, False, [False]),          # retry switched off in the config
])
def test_failed_warm_step_is_retried_from_restoration(monkeypatch, first_ok, retry_enabled, calls):
    seen = []

    def run(tr, stage, x0, solver_cfg, max_iter, lam=None, restoration_start=False,
            from_solution=False):
        assert not from_solution  # the neighbour's multipliers came with it: a warm start
        seen.append(restoration_start)
        ok = first_ok or restoration_start
        return _result(ok, "Solve_Succeeded" if ok else "Maximum_Iterations_Exceeded", 0.2, 100)

    monkeypatch.setattr(solve, "_run", run)
    _start_with_multipliers(monkeypatch)
    config = {"solver": {"max_iter_warm": 100, "max_iter": 300, "warm_halvings": 0, "warm_retry_line_search": False,
                         "warm_torque_restart": False, "warm_retry_restoration": retry_enabled}}
    result = solve.solve_warm(SimpleNamespace(speed=2.1), config, seed={"attrs": {"speed": 2.0}})
    assert seen == calls
    assert result.success == (first_ok or retry_enabled)
    assert result.iterations == 100 * len(calls)
    if len(calls) == 2:
        assert [s[0] for s in result.stages] == ["warm step 2.000 -> 2.100 m/s", "cot (restoration start)"]


def _line_search_run(converges_with, log):
    """A fake Ipopt run that converges only with the line searches in `converges_with`;
    its CoT says which line search it ran with (0.2 penalty, 0.3 filter)."""
    def run(tr, stage, x0, solver_cfg, max_iter, lam=None, restoration_start=False,
            from_solution=False):
        search = solver_cfg["line_search_warm"]
        log.append(search)
        ok = search in converges_with
        cot = 0.3 if search == "filter" else 0.2
        return _result(ok, "Solve_Succeeded" if ok else "Maximum_Iterations_Exceeded", cot, 100)
    return run


def _warm_config(retry, first):
    return {"solver": {"max_iter_warm": 100, "max_iter": 300, "warm_halvings": 0,
                       "warm_retry_line_search": retry, "warm_torque_restart": False,
                       "warm_retry_restoration": False, "line_search_warm": first}}


@pytest.mark.parametrize("first, converges_with, retry, runs, converged", [
    ("cg-penalty", ["cg-penalty"], True, ["cg-penalty"], True),            # converged: no retry
    ("cg-penalty", ["filter"], True, ["cg-penalty", "filter"], True),      # failed: the other's retry
    ("filter", ["cg-penalty"], True, ["filter", "cg-penalty"], True),
    ("cg-penalty", ["filter"], False, ["cg-penalty"], False),              # retry switched off
    ("filter", [], True, ["filter", "cg-penalty"], False),                 # both fail
])
def test_failed_warm_step_is_retried_with_the_other_line_search(
        monkeypatch, first, converges_with, retry, runs, converged):
    log = []
    monkeypatch.setattr(solve, "_run", _line_search_run(converges_with, log))
    _start_with_multipliers(monkeypatch)
    result = solve.solve_warm(SimpleNamespace(speed=2.1), _warm_config(retry, first),
                              seed={"attrs": {"speed": 2.0}})
    assert log == runs
    assert result.success == converged
    assert result.iterations == 100 * len(runs)
    if len(runs) == 2:
        assert result.stages[-1][0] == f"warm step 2.000 -> 2.100 m/s ({runs[1]} line search)"


def test_a_warm_step_the_check_rejects_is_retried(monkeypatch):
    # both runs converge; the check (verify in gallop.study) rejects the penalty run's
    # point (CoT 0.2 here), so the filter's is tried and kept
    log = []
    monkeypatch.setattr(solve, "_run", _line_search_run(["cg-penalty", "filter"], log))
    _start_with_multipliers(monkeypatch)
    result = solve.solve_warm(SimpleNamespace(speed=2.1), _warm_config(True, "cg-penalty"),
                              seed={"attrs": {"speed": 2.0}}, accept=lambda r: r.cot > 0.25)
    assert log == ["cg-penalty", "filter"] and result.success and result.cot == 0.3


def test_a_rejected_convergence_is_returned_when_nothing_better_comes(monkeypatch):
    # every retry converges to a point the check rejects, or fails: the lowest rejected
    # convergence is the result, recorded as a failure (its file also fails verify),
    # with every run counted
    log = []
    monkeypatch.setattr(solve, "_run", _line_search_run(["cg-penalty"], log))
    _start_with_multipliers(monkeypatch)
    result = solve.solve_warm(SimpleNamespace(speed=2.1), _warm_config(True, "cg-penalty"),
                              seed={"attrs": {"speed": 2.0}}, accept=lambda r: False)
    assert log == ["cg-penalty", "filter"]
    assert not result.success and result.status == "Solve_Succeeded (rejected)"
    assert result.cot == 0.2 and result.iterations == 200 and len(result.stages) == 2


def _speed_limited_run(reach, log):
    """A fake Ipopt run that converges only when the start is within `reach` m/s of
    the target (the start's speed is carried in x0[0])."""
    def run(tr, stage, x0, solver_cfg, max_iter, lam=None, restoration_start=False,
            from_solution=False):
        log.append((round(float(x0[0]), 3), tr.speed, lam is not None))
        ok = abs(tr.speed - x0[0]) <= reach + 1e-9
        result = _result(ok, "Solve_Succeeded" if ok else "Maximum_Iterations_Exceeded", 0.2, 100)
        result.x = np.array([tr.speed if ok else x0[0]])
        return result
    return run


@pytest.mark.parametrize("reach, halvings, converged, path", [
    # the direct step converges: nothing more
    (0.1, 1, True, [(2.0, 2.1)]),
    # it fails; 2.0 -> 2.05 -> 2.1 converges
    (0.05, 1, True, [(2.0, 2.1), (2.0, 2.05), (2.05, 2.1)]),
    # the half step fails too: given up after it, one level deep
    (0.03, 1, False, [(2.0, 2.1), (2.0, 2.05)]),
    # two levels: each failed half is halved again
    (0.03, 2, True, [(2.0, 2.1), (2.0, 2.05), (2.0, 2.025), (2.025, 2.05), (2.05, 2.1),
                     (2.05, 2.075), (2.075, 2.1)]),
    # halving switched off
    (0.05, 0, False, [(2.0, 2.1)]),
])
def test_failed_warm_step_is_retried_in_half_steps(monkeypatch, reach, halvings, converged, path):
    log = []
    monkeypatch.setattr(solve, "_run", _speed_limited_run(reach, log))
    monkeypatch.setattr(solve, "_at_speed", lambda tr, speed, config: SimpleNamespace(speed=speed))
    monkeypatch.setattr(solve, "warm_start_vector",
                        lambda tr, seed: (np.array([seed["attrs"]["speed"]]), (np.zeros(1),) * 2))
    config = {"solver": {"max_iter_warm": 100, "max_iter": 300, "warm_halvings": halvings, "warm_retry_line_search": False,
                         "warm_torque_restart": False, "warm_retry_restoration": False}}
    result = solve.solve_warm(SimpleNamespace(speed=2.1), config, seed={"attrs": {"speed": 2.0}})
    assert [(start, round(target, 3)) for start, target, _ in log] == path
    assert all(with_lam for *_, with_lam in log)  # each half starts from the last with its multipliers
    assert result.success == converged
    assert result.iterations == 100 * len(path)  # every run's effort is counted
    assert len(result.stages) == len(path)
    if converged:
        assert result.x[0] == 2.1 and result.stages[-1][0].endswith("-> 2.100 m/s")


@pytest.mark.parametrize("restart_ok, enabled", [(True, True), (False, True), (True, False)])
def test_failed_half_steps_restart_from_the_torque_stage(monkeypatch, restart_ok, enabled):
    # after the step and its halves failed: the squared-torque stage at the target speed
    # from the neighbour's point (no multipliers), then the CoT stage from its end
    log = []

    def run(tr, stage, x0, solver_cfg, max_iter, lam=None, restoration_start=False,
            from_solution=False):
        log.append((stage, tr.speed, lam is not None, from_solution, float(x0[0])))
        ok = stage == "torque" or (lam is None and restart_ok)
        result = _result(ok, "Solve_Succeeded" if ok else "Maximum_Iterations_Exceeded", 0.2, 100)
        result.x = np.array([7.0 if stage == "torque" else x0[0]])
        result.stages = [(stage, *result.stages[0][1:])]
        return result

    monkeypatch.setattr(solve, "_run", run)
    monkeypatch.setattr(solve, "_at_speed", lambda tr, speed, config: SimpleNamespace(speed=speed))
    monkeypatch.setattr(solve, "warm_start_vector",
                        lambda tr, seed: (np.array([seed["attrs"]["speed"]]), (np.zeros(1),) * 2))
    tr = SimpleNamespace(speed=2.1, slack_abs=False, unpack=lambda x: x, pack=lambda traj: traj)
    config = {"solver": {"max_iter_warm": 100, "max_iter": 300, "warm_halvings": 1, "warm_retry_line_search": False,
                         "warm_torque_restart": enabled, "warm_retry_restoration": False}}
    result = solve.solve_warm(tr, config, seed={"attrs": {"speed": 2.0}})
    steps = [("cot", 2.1, True, False, 2.0), ("cot", 2.05, True, False, 2.0)]
    restart = [("torque", 2.1, False, False, 2.0), ("cot", 2.1, False, True, 7.0)]
    assert log == steps + (restart if enabled else [])
    assert result.success == (enabled and restart_ok)
    assert result.iterations == 100 * len(log)
    if enabled:
        assert [s[0] for s in result.stages[-2:]] == ["restart from the torque stage: torque",
                                                      "restart from the torque stage: cot"]


def test_a_seed_at_the_same_speed_is_not_halved(monkeypatch):
    # the mesh check re-solves a seed at its own speed on another grid: halving that
    # step would repeat the same failed solve
    log = []
    monkeypatch.setattr(solve, "_run", _speed_limited_run(-1.0, log))  # never converges
    monkeypatch.setattr(solve, "warm_start_vector", lambda tr, seed: (np.array([2.0]), None))
    config = {"solver": {"max_iter_warm": 100, "max_iter": 300, "max_iter_regrid": 800,
                         "warm_halvings": 1, "warm_retry_line_search": False,
                         "warm_torque_restart": False, "warm_retry_restoration": False}}
    result = solve.solve_warm(SimpleNamespace(speed=2.0, intervals=[10, 5]), config,
                              seed={"attrs": {"speed": 2.0, "intervals": [5, 2]}})
    assert len(log) == 1 and not result.success


@pytest.mark.parametrize("seed_intervals, lam, limit", [
    ([5, 2], None, 800),                # another grid (the mesh check): its own limit
    ([10, 5], None, 300),               # this grid, no multipliers (a mirrored file): the cold limit
    ([10, 5], (np.zeros(1),) * 2, 100),  # a neighbour with its multipliers: a warm step
])
def test_a_seed_from_another_grid_gets_its_own_limit(monkeypatch, seed_intervals, lam, limit):
    seen = []

    def run(tr, stage, x0, solver_cfg, max_iter, lam=None, restoration_start=False,
            from_solution=False):
        seen.append((max_iter, from_solution))
        return _result(True, "Solve_Succeeded", 0.2, 10)

    monkeypatch.setattr(solve, "_run", run)
    monkeypatch.setattr(solve, "warm_start_vector", lambda tr, seed: (np.array([2.0]), lam))
    config = {"solver": {"max_iter_warm": 100, "max_iter": 300, "max_iter_regrid": 800,
                         "warm_halvings": 0, "warm_retry_line_search": False,
                         "warm_torque_restart": False, "warm_retry_restoration": False}}
    solve.solve_warm(SimpleNamespace(speed=2.0, intervals=[10, 5]), config,
                     seed={"attrs": {"speed": 2.0, "intervals": seed_intervals}})
    assert seen == [(limit, lam is None)]


@pytest.mark.parametrize("line_search", ["filter", "cg-penalty"])
def test_restoration_start_runs_in_ipopt_with_either_line_search(line_search):
    # Ipopt's restoration phase exists only in its filter line search: with the
    # penalty line search a restoration start ends in an exception, not a solve
    import casadi as ca

    from gallop.config import load_config

    solver_cfg = dict(load_config(None)["solver"], line_search_cold=line_search)
    opts = solve.ipopt_options(solver_cfg, warm=False, max_iter=50, restoration_start=True)
    x = ca.SX.sym("x", 2)
    nlp = ca.nlpsol("circle", "ipopt", {"x": x, "f": (x[0] - 1) ** 2 + x[1] ** 2,
                                        "g": x[0] ** 2 + x[1] ** 2 - 1}, opts)
    sol = nlp(x0=[3.0, 3.0], lbg=0.0, ubg=0.0)
    assert nlp.stats()["return_status"] == "Solve_Succeeded"
    assert np.allclose(np.array(sol["x"]).ravel(), [1.0, 0.0], atol=1e-6)


def test_warm_and_cold_solves_take_their_own_line_search():
    from gallop.config import load_config

    solver_cfg = dict(load_config(None)["solver"], line_search_cold="filter", line_search_warm="cg-penalty")
    assert solve.ipopt_options(solver_cfg, False, 10)["ipopt.line_search_method"] == "filter"
    assert solve.ipopt_options(solver_cfg, True, 10)["ipopt.line_search_method"] == "cg-penalty"


def test_start_from_a_solution_stays_at_its_active_bounds():
    # a refinement starts at a converged point of another grid, many variables at
    # their bounds: Ipopt's default moves them 1e-2 inside, which the barrier then has
    # to undo; from a solution they move by solver.refine_bound_push only. Ipopt's
    # iterate after 0 iterations is its start point after that push.
    import casadi as ca

    from gallop.config import load_config

    solver_cfg = load_config(None)["solver"]
    target = np.linspace(-1.0, 2.0, 40)  # the optimum has 26 of 40 on a bound of [0, 1]
    optimum = np.clip(target, 0.0, 1.0)
    x = ca.SX.sym("x", target.size)
    moved = {}
    for from_solution in (False, True):
        opts = solve.ipopt_options(solver_cfg, False, 0, from_solution=from_solution)
        nlp = ca.nlpsol("box", "ipopt", {"x": x, "f": ca.sumsqr(x - target)}, opts)
        start = np.array(nlp(x0=optimum, lbx=0.0, ubx=1.0)["x"]).ravel()
        moved[from_solution] = np.abs(start - optimum).max()
    assert moved[False] > 1e-3
    assert moved[True] <= 2 * solver_cfg["refine_bound_push"]


def test_a_failed_warm_ladder_keeps_the_attempt_nearest_feasibility(monkeypatch):
    # the step, the other line search and the restoration start all fail; the second
    # ended nearest feasibility, so its point is returned, with every attempt's effort
    ends = {("filter", False): (0.25, 0.3), ("cg-penalty", False): (0.22, 1e-4),
            ("filter", True): (0.40, 0.02)}

    def run(tr, stage, x0, solver_cfg, max_iter, lam=None, restoration_start=False,
            from_solution=False):
        search = "filter" if restoration_start else solver_cfg["line_search_warm"]
        cot, violation = ends[(search, restoration_start)]
        return _result(False, "Maximum_Iterations_Exceeded", cot, 100, violation)

    monkeypatch.setattr(solve, "_run", run)
    _start_with_multipliers(monkeypatch)
    config = _warm_config(True, "filter")
    config["solver"]["warm_retry_restoration"] = True
    result = solve.solve_warm(SimpleNamespace(speed=2.1), config, seed={"attrs": {"speed": 2.0}})
    assert not result.success and result.cot == 0.22 and result.violation == 1e-4
    assert result.iterations == 300 and len(result.stages) == 3
    assert result.stages[-1][0] == "cot (restoration start)"
