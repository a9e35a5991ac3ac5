"""Choice among cold-solve guesses (gallop.solve.solve_cold): the lowest CoT that
converged and passed the independent check wins, and the effort of every guess is
counted; a failed warm step is retried once from a restoration phase. The staged
solves are replaced by recorded outcomes; the real solves are exercised in
test_solve.py."""

import numpy as np
import pytest

import gallop.solve as solve
from gallop.solve import SolveResult


def _result(success, status, cot, iterations):
    return SolveResult(success, status, iterations, 10.0 * iterations, np.array([cot]), np.zeros(1),
                       np.zeros(1), cot, [("cot", status, iterations, 10.0 * iterations, cot)])


def test_lowest_verified_cot_wins_and_effort_is_summed(monkeypatch):
    outcomes = {
        0.30: _result(True, "Solve_Succeeded", 0.25, 100),
        0.36: _result(True, "Solve_Succeeded", 0.20, 200),  # converged, fails the check
        0.42: _result(False, "Maximum_Iterations_Exceeded", 0.10, 300),
        0.48: _result(True, "Solve_Succeeded", 0.24, 50),
    }
    monkeypatch.setattr(solve, "_cold_stages", lambda tr, config, period: outcomes[period])
    config = {"guess": {"stride_periods": list(outcomes), "coarse_grid": None}, "grid": {}}
    best = solve.solve_cold(None, config, accept=lambda r: r.cot != 0.20)
    assert best.cot == 0.24
    assert best.iterations == 650 and best.solve_time_s == 6500.0
    names = [s[0] for s in best.stages]
    assert names == ["cot (period 0.3 s)", "cot (period 0.36 s, rejected)",
                     "cot (period 0.42 s, rejected)", "cot (period 0.48 s)"]


def test_without_an_accepted_guess_a_converged_one_is_preferred(monkeypatch):
    outcomes = {0.30: _result(False, "Maximum_Iterations_Exceeded", 0.1, 10),
                0.36: _result(True, "Solve_Succeeded", 0.3, 10),
                0.42: _result(True, "Solve_Succeeded", 0.2, 10)}
    monkeypatch.setattr(solve, "_cold_stages", lambda tr, config, period: outcomes[period])
    config = {"guess": {"stride_periods": list(outcomes), "coarse_grid": None}, "grid": {}}
    best = solve.solve_cold(None, config, accept=lambda r: False)
    assert best.cot == 0.2 and best.success


def test_with_a_coarse_grid_every_guess_is_refined(monkeypatch):
    coarse = {0.30: _result(False, "Maximum_Iterations_Exceeded", 0.42, 600),
              0.36: _result(False, "Maximum_Iterations_Exceeded", 0.71, 600),
              0.42: _result(False, "Maximum_Iterations_Exceeded", 0.63, 600)}
    refined = {0.42: _result(True, "Solve_Succeeded", 0.29, 1000),
               0.71: _result(True, "Solve_Succeeded", 0.21, 1000),
               0.63: _result(True, "Solve_Succeeded", 0.24, 1000)}
    monkeypatch.setattr(solve, "_coarse_stage", lambda tr, config, period: coarse[period])
    monkeypatch.setattr(solve, "_refine", lambda tr, config, start: refined[start.cot])
    config = {"guess": {"stride_periods": list(coarse), "coarse_grid": {"intervals_single": 3}},
              "grid": {"intervals_single": 10}}
    best = solve.solve_cold(None, config, accept=lambda r: True)
    # the worst coarse point refines to the best CoT (TG0 at 2 m/s did so)
    assert best.cot == 0.21 and best.iterations == 3000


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
    monkeypatch.setattr(solve, "warm_start_vector", lambda tr, seed: (np.zeros(1), (np.zeros(1),) * 2))
    config = {"solver": {"max_iter_warm": 100, "max_iter": 300, "warm_retry_restoration": retry_enabled}}
    result = solve.solve_warm(None, config, seed={})
    assert seen == calls
    assert result.success == (first_ok or retry_enabled)
    assert result.iterations == 100 * len(calls)
    if len(calls) == 2:
        assert [s[0] for s in result.stages] == ["cot", "cot (restoration start)"]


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
