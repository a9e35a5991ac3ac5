"""The built model carries the study's parameters."""

import numpy as np
import pinocchio as pin
import pytest

from gallop.robot import FEET


def test_total_mass(robot):
    assert robot.mass == pytest.approx(12.454, abs=1e-9)


def test_trunk_inertia(robot, config):
    trunk = robot.model.inertias[1]
    assert trunk.mass == pytest.approx(4.713 + 0.001)
    com = np.array(config["model"]["trunk"]["com"]) * 4.713 / 4.714
    np.testing.assert_allclose(trunk.lever, com, atol=1e-12)


def test_joint_placements(robot):
    m = robot.model
    for foot in FEET:
        sx = 1 if foot[0] == "F" else -1
        sy = -1 if foot[1] == "R" else 1
        hip = m.jointPlacements[m.getJointId(f"{foot}_hip_joint")].translation
        thigh = m.jointPlacements[m.getJointId(f"{foot}_thigh_joint")].translation
        np.testing.assert_allclose(hip, [sx * 0.183, sy * 0.047, 0.0])
        np.testing.assert_allclose(thigh, [0.0, sy * 0.08505, 0.0])


def test_limits(robot):
    m = robot.model
    deg = np.pi / 180
    for foot in FEET:
        for joint, tau, speed, (lo, hi) in (("hip", 20, 52.4, (-20, 20)),
                                            ("thigh", 55, 28.6, (-60, 120)),
                                            ("calf", 55, 28.6, (-120, -52.5))):
            i = m.idx_vs[m.getJointId(f"{foot}_{joint}_joint")]
            assert m.effortLimit[i] == tau and m.velocityLimit[i] == speed
            assert robot.q_lower[i] == pytest.approx(lo * deg)
            assert robot.q_upper[i] == pytest.approx(hi * deg)


def test_foot_point_below_calf(robot):
    m = robot.model
    for foot in FEET:
        frame = m.frames[robot.foot_frame_ids[foot]]
        assert m.names[frame.parentJoint] == f"{foot}_calf_joint"
        np.testing.assert_allclose(frame.placement.translation, [0, 0, -0.2])


def test_euler_base(robot):
    """q[3:6] = yaw, pitch, roll: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    m, d = robot.model, robot.model.createData()
    q = np.zeros(18)
    q[3:6] = [0.3, -0.2, 0.1]
    pin.forwardKinematics(m, d, q)
    R = d.oMi[1].rotation
    expected = pin.utils.rotate("z", 0.3) @ pin.utils.rotate("y", -0.2) @ pin.utils.rotate("x", 0.1)
    np.testing.assert_allclose(R, expected, atol=1e-12)
