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


def _study_urdf_model(config):
    """pinocchio's own model of the URDF text with the study's trunk and placements
    written into it: pinocchio merges the fixed imu_link into the trunk itself."""
    import re

    from gallop.robot import _euler_base, urdf_path

    m = config["model"]
    text = open(urdf_path(m)).read()
    ixx, ixy, ixz, iyy, iyz, izz = m["trunk"]["inertia"]
    trunk = (f'<link name="trunk"><inertial><origin rpy="0 0 0" xyz="{" ".join(map(str, m["trunk"]["com"]))}"/>'
             f'<mass value="{m["trunk"]["mass"]}"/><inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" '
             f'iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial></link>')
    text, n = re.subn(r'<link name="trunk">.*?</link>', trunk, text, count=1, flags=re.S)
    assert n == 1
    model = pin.buildModelFromXML(text, _euler_base())
    for foot in FEET:
        sx = 1.0 if foot[0] == "F" else -1.0
        sy = -1.0 if foot[1] == "R" else 1.0
        model.jointPlacements[model.getJointId(f"{foot}_hip_joint")].translation = np.array(
            [sx * m["hip_x"], sy * m["hip_y"], 0.0])
        model.jointPlacements[model.getJointId(f"{foot}_thigh_joint")].translation = np.array(
            [0.0, sy * m["thigh_offset_y"], 0.0])
    model.gravity.linear = np.array([0.0, 0.0, -m["gravity"]])
    return model


def test_model_is_the_urdfs_with_the_study_overrides(robot, config):
    """Every body's inertia, the IMU link's rotational inertia included, and inverse
    dynamics on random states agree with pinocchio's parse of the edited URDF."""
    ref = _study_urdf_model(config)
    for i in range(1, ref.njoints):
        np.testing.assert_allclose(robot.model.inertias[i].matrix(), ref.inertias[i].matrix(),
                                   atol=1e-12, err_msg=ref.names[i])
    rng = np.random.default_rng(3)
    d, dref = robot.model.createData(), ref.createData()
    for _ in range(5):
        q, v, a = rng.uniform(-1, 1, (3, 18))
        np.testing.assert_allclose(pin.rnea(robot.model, d, q, v, a), pin.rnea(ref, dref, q, v, a),
                                   atol=1e-10)


def test_imu_inertia_is_not_dropped(robot, config):
    """A model without the IMU's 1e-4 kg m^2 differs from the URDF's by that much."""
    trunk = config["model"]["trunk"]
    ixx, ixy, ixz, iyy, iyz, izz = trunk["inertia"]
    body = pin.Inertia(trunk["mass"], np.array(trunk["com"]),
                       np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))
    rotational = (robot.model.inertias[1] - body).inertia
    np.testing.assert_allclose(rotational, 1e-4 * np.eye(3), atol=1e-12)
