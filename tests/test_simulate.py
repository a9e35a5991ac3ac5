"""The MuJoCo model and the coordinate maps against pinocchio."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from gallop.config import load_config
from gallop.robot import build_robot
from gallop.simulate import mjcf, to_euler_state, to_mujoco_state


@pytest.fixture(scope="module")
def robot():
    return build_robot(load_config(None))


def _state(seed):
    rng = np.random.default_rng(seed)
    q = np.concatenate([[0.1, 0.02, 0.3], rng.uniform(-0.8, 0.8, 3), rng.uniform(-0.5, 0.5, 12)])
    return q, rng.uniform(-1, 1, 18)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_coordinate_round_trip(seed):
    q, v = _state(seed)
    q2, v2 = to_euler_state(*to_mujoco_state(q, v))
    assert np.allclose(q2, q, atol=1e-12) and np.allclose(v2, v, atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1])
def test_mujoco_model_equals_pinocchio(robot, seed):
    m = mujoco.MjModel.from_xml_string(mjcf(robot, 0.6))
    d = mujoco.MjData(m)
    q, v = _state(seed)
    d.qpos[:], d.qvel[:] = to_mujoco_state(q, v)
    mujoco.mj_forward(m, d)
    assert m.body_mass.sum() == pytest.approx(robot.mass, rel=1e-12)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    kinetic = 0.5 * d.qvel @ M @ d.qvel
    assert kinetic == pytest.approx(pin.computeKineticEnergy(robot.model, robot.data(), q, v), rel=1e-9)
    data = robot.data()
    pin.framesForwardKinematics(robot.model, data, q)
    for foot, fid in robot.foot_frame_ids.items():
        assert np.allclose(d.geom(f"{foot}_foot").xpos, data.oMf[fid].translation, atol=1e-12)
    assert np.allclose(m.actuator_ctrlrange[:, 1], robot.tau_limit)


def test_mujoco_model_carries_the_armature(config):
    from gallop.config import merge

    robot = build_robot(merge(config, {"model": {"armature": {"hip": 0.01, "thigh": 0.02,
                                                               "calf": 0.03}}}))
    m = mujoco.MjModel.from_xml_string(mjcf(robot, 0.6))
    d = mujoco.MjData(m)
    q, v = _state(0)
    d.qpos[:], d.qvel[:] = to_mujoco_state(q, v)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    # the joints' block does not depend on how the base is parametrised
    M_pin = pin.crba(robot.model, robot.data(), q)
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
    assert np.allclose(M[6:, 6:], M_pin[6:, 6:], atol=1e-12)
    assert np.allclose(m.dof_armature[6:], robot.model.armature[6:])


def test_reference_follows_the_transcriptions_interpolants():
    """Between nodes the reference is the motion the optimiser costed: a cubic q (and
    quadratic u, f) is reproduced exactly, which linear interpolation of the nodes is
    not; at an event it is the domain after it; each stride moves x by the distance."""
    from gallop.simulate import Reference

    c = np.linspace(0.5, 2.0, 18)
    t = np.r_[np.linspace(0.0, 0.1, 5), np.linspace(0.1, 0.3, 5)]  # two domains of 2 intervals
    sol = {"t": t, "domain": np.repeat([0, 1], 5),
           "q": np.outer(t**3, c), "v": np.outer(3 * t**2, c),
           "a": np.outer(6 * t, c), "u": np.outer(1 + t**2, np.ones(12)),
           "f": np.outer(2 - t**2, np.ones(12)).reshape(-1, 4, 3),
           "contact": np.repeat([[1, 0, 0, 0], [1, 1, 0, 0]], 5, axis=0)}
    sol["q"][:, 0] += t  # forward motion: distance = q_x(T) - q_x(0)
    ref = Reference(sol)
    for tau in (0.013, 0.05, 0.137, 0.29):
        r = ref.at(tau)
        np.testing.assert_allclose(r["q"][1:], tau**3 * c[1:], rtol=1e-12)
        np.testing.assert_allclose(r["v"], 3 * tau**2 * c, rtol=1e-12)
        np.testing.assert_allclose(r["a"], 6 * tau * c, rtol=1e-12)
        np.testing.assert_allclose(r["u"], 1 + tau**2, rtol=1e-12)
        np.testing.assert_allclose(r["f"], np.full((4, 3), 2 - tau**2), rtol=1e-12)
    # linear interpolation between the nodes at 0.0 and 0.025 misses the cubic at 0.013
    linear = np.interp(0.013, t[:2], sol["q"][:2, 1])
    assert abs(linear - 0.013**3 * c[1]) > 1e-7
    assert ref.at(0.1)["contact"].tolist() == [True, True, False, False]
    assert ref.at(0.0999)["contact"].tolist() == [True, False, False, False]
    distance = sol["q"][-1, 0] - sol["q"][0, 0]
    np.testing.assert_allclose(ref.at(0.3 + 0.05)["q"][0], ref.at(0.05)["q"][0] + distance)


def test_animation_of_a_stride(solved, tmp_path):
    """One stride rendered headless (MuJoCo's EGL): the robot moves between frames, and
    the GIF holds every frame."""
    from PIL import Image

    from gallop.animate import render_stride, write_gif
    from gallop.config import REPO_ROOT, load_config
    from gallop.robot import build_robot
    from gallop.storage import read_solution

    config = load_config(REPO_ROOT / "config" / "test.yaml")
    images = render_stride(build_robot(config), read_solution(solved), config, frames=6, size=(120, 160))
    assert images.shape == (6, 120, 160, 3)
    assert images[0].std() > 10  # not a blank frame
    assert np.abs(images[0].astype(int) - images[3].astype(int)).mean() > 1  # the legs moved
    write_gif(images, tmp_path / "s.gif", 1.0)
    with Image.open(tmp_path / "s.gif") as gif:
        assert gif.n_frames == 6
