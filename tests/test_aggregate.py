"""Feasible ranges: each chain's last verified point and why it ended there."""

import numpy as np
import pandas as pd
import pytest

from gallop.aggregate import feasible_ranges
from gallop.limits import BIND_TOL, binding


def _table():
    speeds = [1.8, 1.9, 2.0, 2.1, 2.2, 2.3]
    return pd.DataFrame(dict(gait=["RGG"] * 6, speed=speeds,
                             success=[False, True, True, True, False, False],
                             solver_status=["Maximum_Iterations_Exceeded", "Solve_Succeeded",
                                            "Solve_Succeeded", "Solve_Succeeded",
                                            "Restoration_Failed", "Not_Attempted"],
                             cot=[0.5, 0.2, 0.21, 0.22, 0.4, 0.4]))


def _limits(torque_at_end, torque_at_seed=1.0):
    reach = dict(speed=[1.9, 2.0, 2.1], gait="RGG", **{"torque calf": [0.5, torque_at_seed, torque_at_end],
                                                        "friction": [1.0, 1.0, 1.0],
                                                        "acceleration box": [0.2, 0.2, 0.2]})
    return pd.DataFrame(reach)


def test_chain_end_with_a_binding_limit_is_physical():
    out = feasible_ranges(_table(), limits=_limits(1.0), sweep=(1.8, 2.3)).set_index("direction")
    up = out.loc["up"]
    assert (up.attempted, up.converged, up.last_speed) == (4, 2, 2.1)
    assert (up.first_failed_speed, up.first_failed_status) == (2.2, "Restoration_Failed")
    assert up.end == "physical limit" and set(up.binding.split("; ")) == {"torque calf", "friction"}
    down = out.loc["down"]
    assert down.last_speed == 1.9 and down.first_failed_status == "Maximum_Iterations_Exceeded"
    assert down.binding == "friction" and down.binding_not_at_seed == ""


def test_limit_that_binds_only_at_the_end_is_named():
    out = feasible_ranges(_table(), limits=_limits(1.0, torque_at_seed=0.9),
                          sweep=(1.8, 2.3)).set_index("direction")
    assert out.loc["up", "binding_not_at_seed"] == "torque calf"


def test_chain_end_where_nothing_binds_is_a_solver_failure():
    limits = _limits(0.98).assign(friction=[0.9, 0.9, 0.9])
    out = feasible_ranges(_table(), limits=limits, sweep=(1.8, 2.3)).set_index("direction")
    assert out.loc["up", "end"] == "solver failure" and out.loc["up", "binding"] == ""
    box = limits.assign(**{"acceleration box": [1.0, 1.0, 1.0]})
    assert feasible_ranges(_table(), limits=box, sweep=(1.8, 2.3)).set_index("direction").loc[
        "up", "end"] == "solver box"


def test_verify_failures_shorten_the_chain_and_the_sweep_end_is_named():
    checks = pd.DataFrame(dict(gait=["RGG"] * 3, speed=[1.9, 2.0, 2.1], passed=[True, True, False],
                               failed_checks=["", "", "gait class"]))
    out = feasible_ranges(_table(), checks, _limits(1.0), sweep=(1.8, 2.3)).set_index("direction")
    assert out.loc["up", "last_speed"] == 2.0 and out.loc["up", "first_failed_speed"] == 2.1
    assert out.loc["up", "verified"] == 1
    table = _table().assign(success=True)
    assert feasible_ranges(table, sweep=(1.8, 2.3)).set_index("direction").loc["up", "end"] == "end of sweep"
    assert feasible_ranges(table.iloc[:4], sweep=(1.8, 2.3)).set_index("direction").loc[
        "up", "end"] == "not yet solved"


def test_seed_failure():
    table = _table().assign(success=[True, True, False, True, False, False])
    out = feasible_ranges(table, sweep=(1.8, 2.3))
    assert set(out.end) == {"seed failed"}


def test_binding_threshold():
    reach = {"a": 1.0, "b": 1.0 - BIND_TOL / 2, "c": 1.0 - 2 * BIND_TOL, "d": np.float64(0.2)}
    assert binding(reach) == ["a", "b"]


def test_limit_reach_of_a_solution(config, robot):
    """Reach is 1 on a bound and below elsewhere, on a trajectory built to touch two."""
    from gallop.gaits import get_gait
    from gallop.guess import guess_trajectory
    from gallop.limits import limit_reach
    from gallop.metrics import footfall_from_events

    gait = get_gait("TG2")
    sol = guess_trajectory(robot, gait, 2.0, [10, 5, 10, 5, 10, 5, 10, 5], config["guess"], 0.36)
    n = len(sol["q"])
    sol.update(attrs={"gait": "TG2"}, domain=np.repeat(np.arange(8), [21, 11] * 4)[:n],
               footfall=footfall_from_events(gait, sol["durations"]))
    sol.setdefault("contact", np.array([[f in gait.stances[d] for f in ("FR", "FL", "RR", "RL")]
                                        for d in sol["domain"]]))
    sol["u"] = np.zeros((n, 12))
    sol["u"][3, 2] = -robot.tau_limit[2]  # FR calf at its limit
    reach = limit_reach(sol, config, robot)
    assert reach["torque calf"] == pytest.approx(1.0)
    assert reach["torque hip"] == 0.0 and reach["torque thigh"] == 0.0
    assert "torque calf" in binding(reach) and "torque hip" not in binding(reach)
    assert 0.0 < reach["base height"] < 1.0 and reach["acceleration box"] < 1.0


def test_a_converged_point_without_its_report_is_pending():
    checks = pd.DataFrame(dict(gait=["RGG"] * 2, speed=[1.9, 2.0], passed=[True, True],
                               failed_checks=["", ""]))
    out = feasible_ranges(_table(), checks, _limits(1.0), sweep=(1.8, 2.3)).set_index("direction")
    assert out.loc["up", "last_speed"] == 2.0 and out.loc["up", "end"] == "not yet verified"
