"""The analytic residual Jacobian (gallop.rnea_derivatives) against pinocchio's
computeRNEADerivatives and CasADi's AD of gallop.dynamics, and in the compiled library."""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from gallop.compiled import residual_jacobian_function
from gallop.rnea_derivatives import residual_jacobian


def _states(seed, count=4):
    """Random states at any base pose (position, yaw) with contact forces, as z (78)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        q = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-np.pi, np.pi), rng.uniform(-1, 1, 14)]
        out.append(np.r_[q, rng.uniform(-4, 4, 18), rng.uniform(-20, 20, 18),
                         rng.uniform(-20, 20, 12), rng.uniform(-50, 50, 12)])
    return out


def _analytic(robot):
    z = ca.SX.sym("z", 78)
    return ca.Function("analytic", [z], [residual_jacobian(robot, z[0:18], z[18:36], z[36:54], z[66:78])])


def _central_difference(fun, x, h=1e-6):
    return np.stack([(fun(x + h * e) - fun(x - h * e)) / (2 * h) for e in np.eye(x.size)], axis=1)


def test_matches_pinocchio(robot):
    """Without contact forces, the q, v and a columns are the central differences of
    pinocchio's rnea, and pinocchio's analytic derivatives in the legs' columns.

    Not in the base's: there computeRNEADerivatives, which takes the composite
    Euler-angle root as one joint, differs from the differences of its own rnea (by
    120 N m in d tau / d pitch), where ours agree with them to 1e-7.
    """
    jac, model, data = _analytic(robot), robot.model, robot.model.createData()
    for z in _states(1):
        z[66:78] = 0
        q, v, a = z[0:18], z[18:36], z[36:54]
        ours = np.array(jac(z))
        differences = [_central_difference(lambda x: np.array(pin.rnea(model, data, x, v, a)), q),
                       _central_difference(lambda x: np.array(pin.rnea(model, data, q, x, a)), v),
                       _central_difference(lambda x: np.array(pin.rnea(model, data, q, v, x)), a)]
        for k, fd in enumerate(differences):
            assert np.abs(ours[:, 18 * k:18 * k + 18] - fd).max() < 1e-5 * max(1.0, np.abs(fd).max())
        pin.computeRNEADerivatives(model, data, q, v, a)
        M = np.triu(data.M) + np.triu(data.M, 1).T
        assert np.abs(ours[:, 6:18] - data.dtau_dq[:, 6:]).max() < 1e-9
        assert np.abs(ours[:, 24:36] - data.dtau_dv[:, 6:]).max() < 1e-9
        assert np.abs(ours[:, 36:54] - M).max() < 1e-9
        assert np.abs(ours[:, 54:66] - np.r_[np.zeros((6, 12)), -np.eye(12)]).max() == 0


@pytest.mark.parametrize("armature", [None, {"hip": 0.01, "thigh": 0.02, "calf": 0.03}])
def test_equals_casadi_ad_with_contact_forces(config, armature):
    from gallop.config import merge
    from gallop.dynamics import build_dynamics
    from gallop.robot import build_robot

    robot = build_robot(merge(config, {"model": {"armature": armature}}) if armature else config)
    z = ca.SX.sym("z", 78)
    residual = build_dynamics(robot).residual(z[0:18], z[18:36], z[36:54], z[54:66], z[66:78])
    ad = ca.Function("ad", [z], [ca.jacobian(residual, z)])
    ours, projected = _analytic(robot), residual_jacobian_function(robot)
    assert projected.sparsity_out(0) == ad.sparsity_out(0)
    for z in _states(2):
        reference = np.array(ad(z))
        scale = max(1.0, np.abs(reference).max())
        assert np.abs(np.array(ours(z)) - reference).max() < 1e-12 * scale
        # the entries outside AD's sparsity, which the projection drops, are zeros
        assert np.abs(np.array(projected(z)) - np.array(ours(z))).max() < 1e-12 * scale


def test_a_wrong_inertia_is_caught(config):
    """The comparison can fail: a trunk 10% heavier in the analytic Jacobian only
    (0.47 kg in the mass matrix's base block, against a tolerance of 1e-12)."""
    from gallop.config import merge
    from gallop.dynamics import build_dynamics
    from gallop.robot import build_robot

    robot = build_robot(config)
    heavier = build_robot(merge(config, {"model": {"trunk": dict(
        config["model"]["trunk"], mass=1.1 * config["model"]["trunk"]["mass"])}}))
    z = ca.SX.sym("z", 78)
    residual = build_dynamics(robot).residual(z[0:18], z[18:36], z[36:54], z[54:66], z[66:78])
    ad = ca.Function("ad", [z], [ca.jacobian(residual, z)])
    state = _states(3, 1)[0]
    assert np.abs(np.array(_analytic(heavier)(state)) - np.array(ad(state))).max() > 0.4


def test_the_node_jacobian_takes_the_analytic_rows(robot, dynamics):
    """What the compiled library carries as the node function's Jacobian: AD's
    signature and sparsity, its residual rows those of residual_jacobian_function."""
    from gallop.compiled import NODE_OUT, _node_jacobian, _symbolic

    node = _symbolic(dynamics)[0]
    ad, ours = node.jacobian(), _node_jacobian(robot, node)
    assert ours.name() == ad.name() and ours.name_in() == ad.name_in()
    assert ours.sparsity_out(0) == ad.sparsity_out(0)
    rows = residual_jacobian_function(robot)
    for z in _states(4, 2):
        J, J_ad = np.array(ours(z, 0)), np.array(ad(z, 0))
        assert np.array_equal(J[NODE_OUT["residual"]], np.array(rows(z)))
        assert np.abs(J - J_ad).max() < 1e-12 * max(1.0, np.abs(J_ad).max())
