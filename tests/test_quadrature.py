"""The CoT's quadrature: the transcription's objective, verify's recomputation and the
dense interpolated check agree with each other and with exact integrals."""

import casadi as ca
import numpy as np
import pytest

from gallop.compiled import node_functions
from gallop.config import load_config, merge
from gallop.dynamics import build_dynamics
from gallop.gaits import get_gait
from gallop.quadrature import (cost_of_transport, interpolated_cot, interval_weights,
                               quadratic_basis, sample_fractions)
from gallop.robot import build_robot
from gallop.transcription import build_nlp


def _one_interval(rate_fn, acc_fn, torque_fn, h=0.1):
    """Nodes (knot, midpoint, knot) of one interval sampled from functions of t."""
    t = np.array([0.0, h / 2, h])
    return t, rate_fn(t), acc_fn(t), torque_fn(t), np.zeros(3, int)


def test_interpolation_reproduces_cubic_rates_and_quadratic_torques():
    # rates cubic in t and torques quadratic: the interpolants are exact, so the dense
    # CoT equals the exact integral of |u qdot| (here u qdot > 0 throughout)
    rate = lambda t: np.tile((1 + t + 2 * t**2 - 3 * t**3)[:, None], (1, 12))  # noqa: E731
    acc = lambda t: np.tile((1 + 4 * t - 9 * t**2)[:, None], (1, 12))  # noqa: E731
    torque = lambda t: np.tile((2 - t + 5 * t**2)[:, None], (1, 12))  # noqa: E731
    t, qd, qdd, u, dom = _one_interval(rate, acc, torque)
    s = np.linspace(0, 0.1, 200001)
    exact = 12 * np.trapezoid(rate(s)[:, 0] * torque(s)[:, 0], s)
    got = interpolated_cot(t, qd, qdd, u, dom, 1.0, 1.0, 1.0, samples=2000)
    assert got == pytest.approx(exact, rel=1e-6)


def test_sign_change_between_nodes_is_seen():
    # u qdot vanishes at all three nodes (rate zero at the knots, torque zero at the
    # midpoint) yet is large in between: Simpson's rule over the nodes gives 0, the
    # objective's rule with points between the nodes does not
    h = 0.1
    rate = lambda t: np.tile((t * (h - t))[:, None], (1, 12))  # noqa: E731
    acc = lambda t: np.tile((h - 2 * t)[:, None], (1, 12))  # noqa: E731
    torque = lambda t: np.tile((t - h / 2)[:, None] * 100, (1, 12))  # noqa: E731
    t, qd, qdd, u, dom = _one_interval(rate, acc, torque, h)
    assert np.all(np.abs(u * qd).sum(axis=1) == 0.0)
    dense = interpolated_cot(t, qd, qdd, u, dom, 1.0, 1.0, 1.0, samples=4000)
    rule = cost_of_transport(t, qd, qdd, u, dom, 1.0, 1.0, 1.0, power_points=4)
    assert dense > 0 and rule == pytest.approx(dense, rel=0.35)


def test_rule_weights_and_bad_point_count():
    assert interval_weights(4).sum() == pytest.approx(1.0)
    assert list(sample_fractions(4)) == [0.25, 0.75]
    assert np.allclose(np.array(quadratic_basis([0.0, 0.5, 1.0])), np.eye(3))
    with pytest.raises(ValueError, match="even"):
        sample_fractions(3)


@pytest.mark.parametrize("points", [2, 4, 6])
def test_objective_equals_recomputation_from_nodes(points):
    """The NLP's CoT (slacks at |u qdot|) equals quadrature.cost_of_transport of unpack(x)."""
    config = merge(load_config(None), {"grid": {"intervals_single": 3, "intervals_other": 2},
                                       "objective": {"power_points": points, "power_abs": "slack"}})
    robot = build_robot(config)

    funcs = node_functions(robot, build_dynamics(robot), compile=False)
    tr = build_nlp(robot, funcs, get_gait("TGE"), 2.0, config)
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, tr.layout.size)
    x[tr.layout.index("q0")[0, 0]], x[tr.layout.index("q7")[0, -1]] = 0.0, 0.7  # x: 0 to 0.7 m
    for d in range(8):
        x[tr.layout.index(f"T{d}")] = rng.uniform(0.03, 0.1)
    x = tr.reset_power_slacks(x)
    nlp_cot = float(ca.Function("c", [tr.x], [tr.objectives["cot_only"]])(x))
    traj = tr.unpack(x)
    distance = traj["q"][-1, 0] - traj["q"][0, 0]
    ours = cost_of_transport(traj["t"], traj["v"][:, 6:], traj["a"][:, 6:], traj["u"],
                             traj["domain"], robot.mass, robot.gravity, distance, points)
    assert ours == pytest.approx(nlp_cot, rel=1e-10)


def test_smooth_objective_bounds_the_exact_cot():
    """Smooth |p|: no slack variables, the reported CoT is the exact rule, and the
    objective exceeds it by at most sqrt(eps) per joint and sample."""
    eps = 1e-2
    config = merge(load_config(None), {"grid": {"intervals_single": 3, "intervals_other": 2},
                                       "objective": {"power_abs": "smooth", "power_smoothing": eps}})
    robot = build_robot(config)
    funcs = node_functions(robot, build_dynamics(robot), compile=False)
    tr = build_nlp(robot, funcs, get_gait("RG2"), 2.0, config)
    assert tr.layout.blocks["s0"][1][0] == 0 and tr.layout.blocks["w0"][1][0] == 0
    rng = np.random.default_rng(2)
    x = rng.uniform(-1, 1, tr.layout.size)
    x[tr.layout.index("q0")[0, 0]], x[tr.layout.index("q7")[0, -1]] = 0.0, 0.7
    for d in range(8):
        x[tr.layout.index(f"T{d}")] = rng.uniform(0.03, 0.1)
    cot = {k: float(ca.Function("c", [tr.x], [tr.objectives[k]])(x)) for k in ("cot_only", "cot_exact")}
    traj = tr.unpack(x)
    exact = cost_of_transport(traj["t"], traj["v"][:, 6:], traj["a"][:, 6:], traj["u"], traj["domain"],
                              robot.mass, robot.gravity, 0.7, config["objective"]["power_points"])
    assert cot["cot_exact"] == pytest.approx(exact, rel=1e-10)
    bound = 12 * np.sqrt(eps) * traj["durations"].sum() / (robot.mass * robot.gravity * 0.7)
    assert 0.0 < cot["cot_only"] - cot["cot_exact"] <= bound
