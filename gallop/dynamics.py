"""Symbolic (CasADi) dynamics and kinematics over a pinocchio model.

The PyPI `pin` wheel has no `pinocchio.casadi`, so the recursive Newton-Euler
algorithm is written here in CasADi SX over the pinocchio model's data (joint
placements, axes, inertias). Tests check every function against pinocchio.

Conventions (pinocchio's): spatial motion (linear, angular), forces (linear, moment),
each body's quantities in its joint frame; a placement M = (R, p) maps child
coordinates to parent ones.

Public names: Dynamics, build_dynamics.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from gallop.robot import BASE_JOINTS, FEET

_AXES = {"X": np.array([1.0, 0, 0]), "Y": np.array([0, 1.0, 0]), "Z": np.array([0, 0, 1.0])}


def _rotation(axis, angle):
    c, s = ca.cos(angle), ca.sin(angle)
    if axis == "X":
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == "Y":
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _kinematic_tree(model):
    """Flatten the model into 1-dof bodies: (parent, R0, p0, kind, axis, inertia or None).

    The composite root becomes 6 bodies; only the last one carries the trunk inertia.
    Index -1 is the world.
    """
    bodies = []
    for kind, axis in BASE_JOINTS:
        bodies.append([len(bodies) - 1, np.eye(3), np.zeros(3), kind, axis, None])
    bodies[-1][5] = model.inertias[1]
    joint_to_body = {1: len(bodies) - 1}
    for j in range(2, model.njoints):
        short = model.joints[j].shortname()
        if not short.startswith("JointModelR") or short[-1] not in "XYZ":
            raise NotImplementedError(f"joint type {short} of {model.names[j]}")
        placement = model.jointPlacements[j]
        bodies.append([joint_to_body[model.parents[j]], placement.rotation, placement.translation,
                       "R", short[-1], model.inertias[j]])
        joint_to_body[j] = len(bodies) - 1
    return bodies, joint_to_body


def _joint_local(R0, p0, kind, axis, qi):
    """Placement (R, p) of a body in its parent for joint coordinate qi."""
    if kind == "R":
        return ca.mtimes(R0, _rotation(axis, qi)), ca.DM(p0)
    return ca.DM(R0), ca.DM(p0) + qi * _AXES[axis]


def _forward_pass(bodies, gravity, q, v, a):
    """Per body: local and world placements, spatial velocity and acceleration (body frame).

    The accelerations include the gravity offset of the RNEA (base accelerating upward
    at g), as in pinocchio's rnea.
    """
    n = len(bodies)
    local, world, vel, acc = [None] * n, [None] * n, [None] * n, [None] * n
    for i, (parent, R0, p0, kind, axis, _) in enumerate(bodies):
        e = _AXES[axis]
        S_lin, S_ang = (np.zeros(3), e) if kind == "R" else (e, np.zeros(3))
        R, p = local[i] = _joint_local(R0, p0, kind, axis, q[i])
        if parent < 0:
            world[i] = (R, p)
            v_par = w_par = al_par = ca.DM.zeros(3)
            a_par = ca.DM(-np.asarray(gravity))
        else:
            Rw, pw = world[parent]
            world[i] = (ca.mtimes(Rw, R), pw + ca.mtimes(Rw, p))
            (v_par, w_par), (a_par, al_par) = vel[parent], acc[parent]
        # motion into the child frame (actInv of the placement), plus the joint's own
        Rt = R.T
        vi, wi = ca.mtimes(Rt, v_par - ca.cross(p, w_par)), ca.mtimes(Rt, w_par)
        ai, ali = ca.mtimes(Rt, a_par - ca.cross(p, al_par)), ca.mtimes(Rt, al_par)
        vj, wj = S_lin * v[i], S_ang * v[i]
        # a_i = X a_parent + S qdd + v_i x (S qd)
        ai = ai + S_lin * a[i] + ca.cross(wi, vj) + ca.cross(vi, wj)
        ali = ali + S_ang * a[i] + ca.cross(wi, wj)
        vel[i], acc[i] = (vi + vj, wi + wj), (ai, ali)
    return local, world, vel, acc


def _backward_pass(bodies, local, vel, acc, external):
    """Joint torques from body forces; `external` maps body -> (force, moment) in its frame."""
    n = len(bodies)
    force = []
    for i in range(n):
        inertia = bodies[i][5]
        f = (ca.DM.zeros(3), ca.DM.zeros(3)) if inertia is None else \
            _inertia_force(inertia, *vel[i], *acc[i])
        if i in external:
            f = (f[0] - external[i][0], f[1] - external[i][1])
        force.append(f)
    tau = [None] * n
    for i in reversed(range(n)):
        f, m = force[i]
        kind, axis, parent = bodies[i][3], bodies[i][4], bodies[i][0]
        tau[i] = ca.dot(_AXES[axis], m if kind == "R" else f)
        if parent >= 0:
            R, p = local[i]
            fp = ca.mtimes(R, f)
            force[parent] = (force[parent][0] + fp, force[parent][1] + ca.mtimes(R, m) + ca.cross(p, fp))
    return ca.vertcat(*tau)


def _point_kinematics(world, vel, acc, gravity, body, offset):
    """World position, velocity and (classical) acceleration of a point fixed in a body."""
    R, p = world[body]
    (vb, wb), (ab, alb) = vel[body], acc[body]
    r = ca.DM(offset)
    v_point = vb + ca.cross(wb, r)
    # remove the RNEA's gravity offset (X (-g, 0) has linear part R^T (-g))
    a_true = ab + ca.mtimes(R.T, ca.DM(np.asarray(gravity)))
    a_point = a_true + ca.cross(alb, r) + ca.cross(wb, v_point)
    return p + ca.mtimes(R, r), ca.mtimes(R, v_point), ca.mtimes(R, a_point)


def _inertia_force(inertia, v, w, a, al):
    """I a + v x* (I v) for a pinocchio Inertia (mass, lever c, inertia about the COM)."""
    m, c, Ic = inertia.mass, ca.DM(inertia.lever), ca.DM(inertia.inertia)

    def apply(lin, ang):
        f = m * (lin - ca.cross(c, ang))
        return f, ca.mtimes(Ic, ang) + ca.cross(c, f)

    fa, na = apply(a, al)
    fv, nv = apply(v, w)
    return fa + ca.cross(w, fv), na + ca.cross(w, nv) + ca.cross(v, fv)


@dataclass(frozen=True)
class Dynamics:
    """Named CasADi functions of the model (SX, inputs q, v, a: (18,); f: (12,)).

    inverse_dynamics(q, v, a) -> tau (18): pinocchio.rnea.
    residual(q, v, a, u, f) -> (18): rnea - [0; u] - sum_i J_i^T f_i, f stacked FR FL RR RL
        in the world frame.
    foot_position(q) -> (3, 4), foot_velocity(q, v) -> (3, 4),
    foot_acceleration(q, v, a) -> (3, 4), foot_jacobian(q) -> (12, 18) (LOCAL_WORLD_ALIGNED,
        linear rows, feet stacked), mass_matrix(q) -> (18, 18).
    """

    inverse_dynamics: ca.Function
    residual: ca.Function
    foot_position: ca.Function
    foot_velocity: ca.Function
    foot_acceleration: ca.Function
    foot_jacobian: ca.Function
    mass_matrix: ca.Function


def build_dynamics(robot):
    """Build the CasADi functions of `robot` (a gallop.robot.Robot)."""
    model = robot.model
    bodies, joint_to_body = _kinematic_tree(model)
    q, v, a = ca.SX.sym("q", 18), ca.SX.sym("v", 18), ca.SX.sym("a", 18)
    u, f = ca.SX.sym("u", 12), ca.SX.sym("f", 12)
    gravity = np.array(model.gravity.linear)
    local, world, vel, acc = _forward_pass(bodies, gravity, q, v, a)
    # the rotors' inertia torque, armature * qdd, as in pinocchio's rnea and crba
    rotor = ca.DM(np.asarray(model.armature)) * a
    tau = _backward_pass(bodies, local, vel, acc, {}) + rotor
    pos, vels, accs, external = [], [], [], {}
    for k, foot in enumerate(FEET):
        frame = model.frames[robot.foot_frame_ids[foot]]
        body = joint_to_body[frame.parentJoint]
        offset = np.array(frame.placement.translation)
        p, vp, ap = _point_kinematics(world, vel, acc, gravity, body, offset)
        pos.append(p), vels.append(vp), accs.append(ap)
        # a world force at the foot point, expressed in the body frame with its moment
        fb = ca.mtimes(world[body][0].T, f[3 * k:3 * k + 3])
        mb = ca.cross(ca.DM(offset), fb)
        prev = external.get(body, (0, 0))
        external[body] = (prev[0] + fb, prev[1] + mb)
    residual = _backward_pass(bodies, local, vel, acc, external) + rotor - ca.vertcat(ca.SX.zeros(6), u)
    p_stack = ca.vertcat(*pos)
    J = ca.jacobian(p_stack, q)  # v = dq/dt, so this is the LWA linear Jacobian
    mass = ca.jacobian(tau, a)
    return Dynamics(
        inverse_dynamics=ca.Function("inverse_dynamics", [q, v, a], [tau]),
        residual=ca.Function("dynamics_residual", [q, v, a, u, f], [residual]),
        foot_position=ca.Function("foot_position", [q], [ca.horzcat(*pos)]),
        foot_velocity=ca.Function("foot_velocity", [q, v], [ca.horzcat(*vels)]),
        foot_acceleration=ca.Function("foot_acceleration", [q, v, a], [ca.horzcat(*accs)]),
        foot_jacobian=ca.Function("foot_jacobian", [q], [J]),
        mass_matrix=ca.Function("mass_matrix", [q], [mass]),
    )
