"""The friction pyramid and the impact map of gallop.contact, against the cone and
against pinocchio's impulse dynamics."""

import casadi as ca
import numpy as np
import pinocchio as pin
from scipy.optimize import nnls

from gallop.contact import friction_pyramid, impact_map, pyramid_coefficient, pyramid_edges
from gallop.robot import FEET

FRICTION = 0.6


def test_pyramid_lies_inside_the_cone_and_touches_it_on_its_edges():
    mu_p = pyramid_coefficient(FRICTION)
    f = np.random.default_rng(3).uniform([-1, -1, 0], [1, 1, 2], (20000, 3))
    inside = np.max(friction_pyramid(f[:, 0], f[:, 1], f[:, 2], mu_p), axis=0) <= 0
    assert 1000 < inside.sum() < len(f)  # the sample straddles the faces
    assert np.all(np.hypot(f[inside, 0], f[inside, 1]) <= FRICTION * f[inside, 2] + 1e-12)
    edges = pyramid_edges(mu_p)
    np.testing.assert_allclose(np.hypot(edges[0], edges[1]), FRICTION * edges[2])
    # an edge lies on two faces and strictly inside the other two
    faces = np.array(friction_pyramid(*edges, mu_p))
    assert np.all(np.sum(np.isclose(faces, 0.0), axis=0) == 2) and np.all(faces <= 1e-15)


def test_pyramid_edges_span_exactly_the_pyramid():
    """The impulse form (non-negative edge weights) and the face form agree."""
    mu_p = pyramid_coefficient(FRICTION)
    edges = pyramid_edges(mu_p)
    rng = np.random.default_rng(4)
    for weights in rng.uniform(0, 1, (200, 4)):
        f = edges @ weights
        assert np.max(friction_pyramid(*f, mu_p)) <= 1e-12
    # and every force inside is such a combination (what the impulse variables rely on)
    for f in rng.uniform([-0.4, -0.4, 0.0], [0.4, 0.4, 1.0], (500, 3)):
        if np.max(friction_pyramid(*f, mu_p)) <= 0:
            assert nnls(edges, f)[1] < 1e-12
    outside = np.array([0.5, 0.0, 0.5])  # |f_x| = f_z > mu_p f_z
    assert nnls(edges, outside)[1] > 1e-3
    assert np.max(friction_pyramid(*outside, mu_p)) > 0
    # the face rows of a symbolic force are the same expressions
    fs = ca.SX.sym("f", 3)
    rows = ca.Function("rows", [fs], [ca.vertcat(*friction_pyramid(fs[0], fs[1], fs[2], mu_p))])
    np.testing.assert_allclose(np.array(rows([0.1, -0.2, 1.0])).ravel(),
                               friction_pyramid(0.1, -0.2, 1.0, mu_p))


def _pinocchio_touchdown(robot, q, v_minus, feet):
    """v+ and the feet's impulse (N s) of a plastic touchdown, from pinocchio's KKT."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J = np.vstack([pin.getFrameJacobian(model, data, robot.foot_frame_ids[f], lwa)[:3]
                   for f in FEET])
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    rows = np.concatenate([np.arange(3 * FEET.index(f), 3 * FEET.index(f) + 3) for f in feet])
    Jc = J[rows]
    kkt = np.block([[M, -Jc.T], [Jc, np.zeros((len(rows), len(rows)))]])
    sol = np.linalg.solve(kkt, np.concatenate([M @ v_minus, np.zeros(len(rows))]))
    impulse = np.zeros(12)
    impulse[rows] = sol[18:]
    return M, J, sol[:18], impulse, rows


def test_impact_map_holds_for_pinocchio_touchdowns_and_fails_otherwise(robot, dynamics):
    rng = np.random.default_rng(5)
    for feet in (["FR"], ["FL", "RR"], FEET):
        q, v_minus = rng.uniform(-0.5, 0.5, 18), rng.uniform(-2, 2, 18)
        M, J, v_plus, impulse, rows = _pinocchio_touchdown(robot, q, v_minus, feet)
        momentum, foot_velocity = impact_map(M, J, v_minus, v_plus, impulse)
        assert np.abs(momentum).max() < 1e-9 and np.abs(foot_velocity[rows]).max() < 1e-9
        # the NLP's symbolic form (compiled.impact's inputs) gives the same residuals
        symbolic = impact_map(dynamics.mass_matrix(q), dynamics.foot_jacobian(q), v_minus,
                              v_plus, impulse)
        np.testing.assert_allclose(np.array(symbolic[0]).ravel(), momentum, atol=1e-9)
        # a touchdown that loses less speed, or an impulse on a foot in the air, violates it
        wrong_v, wrong_impulse = v_plus + 0.1 * (v_minus - v_plus), impulse.copy()
        wrong_impulse[3 * FEET.index("RL") + 2] += 1.0 if "RL" not in feet else 0.0
        assert np.abs(impact_map(M, J, v_minus, wrong_v, impulse)[1][rows]).max() > 1e-3
        if "RL" not in feet:
            assert np.abs(impact_map(M, J, v_minus, v_plus, wrong_impulse)[0]).max() > 1e-3
