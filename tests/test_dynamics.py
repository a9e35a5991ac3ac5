"""The CasADi dynamics equal pinocchio's numbers on random states."""

import numpy as np
import pinocchio as pin
import pytest

from gallop.robot import FEET


@pytest.fixture(scope="module")
def states():
    rng = np.random.default_rng(7)
    return [(rng.uniform(-1, 1, 18), rng.uniform(-4, 4, 18), rng.uniform(-20, 20, 18),
             rng.uniform(-20, 20, 12), rng.uniform(-50, 50, 12)) for _ in range(5)]


def test_rnea_matches_pinocchio(robot, dynamics, states):
    data = robot.model.createData()
    for q, v, a, _, _ in states:
        tau = np.array(dynamics.inverse_dynamics(q, v, a)).ravel()
        assert np.abs(tau - pin.rnea(robot.model, data, q, v, a)).max() < 1e-9
        M_pin = pin.crba(robot.model, data, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T  # crba fills the upper triangle
        assert np.abs(np.array(dynamics.mass_matrix(q)) - M_pin).max() < 1e-9


def test_foot_kinematics_match_pinocchio(robot, dynamics, states):
    model, data = robot.model, robot.model.createData()
    for q, v, a, _, _ in states:
        pin.forwardKinematics(model, data, q, v, a)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        P = np.array(dynamics.foot_position(q))
        V = np.array(dynamics.foot_velocity(q, v))
        A = np.array(dynamics.foot_acceleration(q, v, a))
        J = np.array(dynamics.foot_jacobian(q))
        for i, foot in enumerate(FEET):
            fid = robot.foot_frame_ids[foot]
            lwa = pin.LOCAL_WORLD_ALIGNED
            assert np.abs(P[:, i] - data.oMf[fid].translation).max() < 1e-9
            assert np.abs(J[3 * i:3 * i + 3] - pin.getFrameJacobian(model, data, fid, lwa)[:3]).max() < 1e-9
            assert np.abs(V[:, i] - pin.getFrameVelocity(model, data, fid, lwa).linear).max() < 1e-9
            acc = pin.getFrameClassicalAcceleration(model, data, fid, lwa).linear
            assert np.abs(A[:, i] - acc).max() < 1e-9


def test_residual_includes_contact_forces(robot, dynamics, states):
    data = robot.model.createData()
    for q, v, a, u, f in states:
        pin.computeJointJacobians(robot.model, data, q)
        pin.updateFramePlacements(robot.model, data)
        expected = pin.rnea(robot.model, data, q, v, a) - np.concatenate([np.zeros(6), u])
        for i, foot in enumerate(FEET):
            J = pin.getFrameJacobian(robot.model, data, robot.foot_frame_ids[foot], pin.LOCAL_WORLD_ALIGNED)
            expected -= J[:3].T @ f[3 * i:3 * i + 3]
        got = np.array(dynamics.residual(q, v, a, u, f)).ravel()
        assert np.abs(got - expected).max() < 1e-9


def test_node_function_equals_pinocchio(robot, dynamics, states):
    """The NLP's node function (gallop.compiled: residual, foot acceleration, position,
    velocity stacked as NODE_OUT says) gives pinocchio's numbers, at any base pose."""
    from gallop.compiled import NODE_OUT, node_functions

    node = node_functions(robot, dynamics, compile=False).node
    model, data, lwa = robot.model, robot.model.createData(), pin.LOCAL_WORLD_ALIGNED
    rng = np.random.default_rng(11)
    for q, v, a, u, f in states:
        q = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-np.pi, np.pi), q[4:]]
        out = np.array(node(np.concatenate([q, v, a, u, f]))).ravel()
        pin.forwardKinematics(model, data, q, v, a)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        expected = pin.rnea(model, data, q, v, a) - np.concatenate([np.zeros(6), u])
        for i, foot in enumerate(FEET):
            fid, k = robot.foot_frame_ids[foot], slice(3 * i, 3 * i + 3)
            expected -= pin.getFrameJacobian(model, data, fid, lwa)[:3].T @ f[k]
            vel = pin.getFrameVelocity(model, data, fid, lwa).linear
            acc = pin.getFrameClassicalAcceleration(model, data, fid, lwa).linear
            assert np.abs(out[NODE_OUT["foot_pos"]][k] - data.oMf[fid].translation).max() < 1e-9
            assert np.abs(out[NODE_OUT["foot_vel"]][k] - vel).max() < 1e-9
            assert np.abs(out[NODE_OUT["foot_acc"]][k] - acc).max() < 1e-9
        assert np.abs(out[NODE_OUT["residual"]] - expected).max() < 1e-9


@pytest.fixture(scope="module")
def geared(config):
    """The robot with a distinct armature per joint kind (kg m^2), and its dynamics."""
    from gallop.config import merge
    from gallop.dynamics import build_dynamics
    from gallop.robot import build_robot

    robot = build_robot(merge(config, {"model": {"armature": {"hip": 0.01, "thigh": 0.02,
                                                               "calf": 0.03}}}))
    return robot, build_dynamics(robot)


def test_armature_enters_rnea_mass_matrix_and_residual_as_in_pinocchio(geared, dynamics, states):
    rigid, (robot, dynamics) = dynamics, geared
    model, data = robot.model, robot.model.createData()
    calf = robot.leg_index["RL"][2]
    assert model.armature[calf] == 0.03 and not model.armature[:6].any()
    for q, v, a, u, f in states:
        tau = pin.rnea(model, data, q, v, a)
        assert np.abs(np.array(dynamics.inverse_dynamics(q, v, a)).ravel() - tau).max() < 1e-9
        M_pin = pin.crba(model, data, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        assert np.abs(np.array(dynamics.mass_matrix(q)) - M_pin).max() < 1e-9
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        expected = tau - np.concatenate([np.zeros(6), u])
        for i, foot in enumerate(FEET):
            J = pin.getFrameJacobian(model, data, robot.foot_frame_ids[foot], pin.LOCAL_WORLD_ALIGNED)
            expected -= J[:3].T @ f[3 * i:3 * i + 3]
        assert np.abs(np.array(dynamics.residual(q, v, a, u, f)).ravel() - expected).max() < 1e-9
        # the rigid model's torques differ by exactly armature * qdd
        diff = dynamics.inverse_dynamics(q, v, a) - rigid.inverse_dynamics(q, v, a)
        assert np.abs(np.array(diff).ravel() - model.armature * a).max() < 1e-9


def test_compiled_library_is_keyed_by_the_armature(config, robot, geared):
    # a library compiled for the rigid model must never be loaded for a geared one,
    # and a rebuilt model must find its own
    from gallop.compiled import _model_key
    from gallop.robot import build_robot

    assert _model_key(robot) != _model_key(geared[0])
    assert _model_key(robot) == _model_key(build_robot(config))
