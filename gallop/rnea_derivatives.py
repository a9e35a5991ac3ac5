"""Analytic derivatives of the dynamics residual, as CasADi SX expressions.

The residual r(q, v, a, u, f) = rnea(q, v, a) - [0; u] - sum_i J_i^T f_i is what every
node constrains to zero. CasADi's AD of the recursion in gallop.dynamics costs about
11 times the residual (30,860 instructions against 2,850, nearly all in the columns of
q and v); pinocchio's `computeRNEADerivatives` (Carpentier and Mansard, RSS 2018)
costs a few RNEAs. This module writes the same kind of algorithm out symbolically.

All spatial quantities are in the world frame, about the world origin: motions
(linear, angular), forces (linear, moment). For body k: S_k its joint's motion
subspace, V_k, A_k its velocity and acceleration (A with the RNEA's gravity offset),
Y_k its inertia, h_k = Y_k V_k. A coordinate q_j moves the subtree of j rigidly, which
leaves pairings <S_i, F_i> unchanged; what it does not carry is the parent's motion:

    dV_j = V_p x S_j,  dA_j = A_p x S_j + V_p x dV_j            (p the parent of j)
    D_k w = w x* h_k + V_k x* (Y_k w) - Y_k (V_k x w)          (variation of V x* Y V)

and, with composite sums Yc_x, Dc_x over the subtree of x (x = i if j is i or an
ancestor of it, x = j if j is below i), and W_j = S_j x* F_j (taken only below i):

    d tau_i / d q_j = S_i . (W_j + Yc_x dA_j + Dc_x dV_j + sum_feet (w_j x f, p x (w_j x f)))
    d tau_i / d v_j = S_i . (Yc_x (2 V_p x S_j) + Dc_x S_j)
    d tau_i / d a_j = S_i . (Yc_x S_j) + armature_j [i = j]
    d tau_i / d f_k = -(S_i,lin + S_i,ang x p_k)   for foot k below i, at world point p_k

the feet's sum over those below x, w_j the angular part of S_j. Tests compare every
entry with CasADi's AD of gallop.dynamics.

Public names: residual_jacobian.
"""

import casadi as ca
import numpy as np

from gallop.dynamics import _AXES, _joint_local, _kinematic_tree
from gallop.robot import FEET

cross = ca.cross


def _motion_cross(m1, m2):
    (v1, w1), (v2, w2) = m1, m2
    return cross(w1, v2) + cross(v1, w2), cross(w1, w2)


def _force_cross(m, f):
    """m x* f, the motion m acting on the force f."""
    (v, w), (fl, n) = m, f
    return cross(w, fl), cross(w, n) + cross(v, fl)


def _dot(m, f):
    return ca.dot(m[0], f[0]) + ca.dot(m[1], f[1])


def _add(*forces):
    return sum(f[0] for f in forces), sum(f[1] for f in forces)


class _Inertia:
    """A world-frame rigid-body inertia about the origin: mass, first moment c = m com,
    rotational inertia about the origin. Composites are sums."""

    def __init__(self, mass, first, rot):
        self.mass, self.first, self.rot = mass, first, rot

    @classmethod
    def of_body(cls, inertia, R, p):
        m = inertia.mass
        com = p + ca.mtimes(R, ca.DM(inertia.lever))
        skew = ca.skew(com)
        rot = ca.mtimes([R, ca.DM(inertia.inertia), R.T]) - m * ca.mtimes(skew, skew)
        return cls(m, m * com, rot)

    def __add__(self, other):
        return _Inertia(self.mass + other.mass, self.first + other.first, self.rot + other.rot)

    def apply(self, m):
        """Momentum of the motion m = (linear velocity at the origin, angular)."""
        v, w = m
        return self.mass * v + cross(w, self.first), cross(self.first, v) + ca.mtimes(self.rot, w)


def _variation(inertia, V, w):
    """D w of one body: w x* (Y V) + V x* (Y w) - Y (V x w)."""
    h = inertia.apply(V)
    return _add(_force_cross(w, h), _force_cross(V, inertia.apply(w)),
                tuple(-x for x in inertia.apply(_motion_cross(V, w))))


def residual_jacobian(robot, q, v, a, f):
    """d residual / d [q, v, a, u, f]: an (18, 78) SX expression in q, v, a, f (18, 18,
    18, 12; f stacked FR FL RR RL in the world frame), equal to CasADi's AD of
    gallop.dynamics' residual."""
    model = robot.model
    bodies, joint_to_body = _kinematic_tree(model)
    n = len(bodies)
    gravity = np.asarray(model.gravity.linear)
    zero = ca.DM.zeros(3)

    # forward pass: placements, motion subspaces, velocities, accelerations (world)
    R, p, S, V, A, dV, dA, dAv = ([None] * n for _ in range(8))
    for i, (parent, R0, p0, kind, axis, _) in enumerate(bodies):
        Rl, pl = _joint_local(R0, p0, kind, axis, q[i])
        if parent < 0:
            R[i], p[i] = Rl, pl
            Vp, Ap = (zero, zero), (ca.DM(-gravity), zero)
        else:
            R[i], p[i] = ca.mtimes(R[parent], Rl), p[parent] + ca.mtimes(R[parent], pl)
            Vp, Ap = V[parent], A[parent]
        e = ca.mtimes(R[i], _AXES[axis])
        S[i] = (cross(p[i], e), e) if kind == "R" else (e, zero)
        Sq = (S[i][0] * v[i], S[i][1] * v[i])
        V[i] = (Vp[0] + Sq[0], Vp[1] + Sq[1])
        c = _motion_cross(V[i], Sq)
        A[i] = (Ap[0] + S[i][0] * a[i] + c[0], Ap[1] + S[i][1] * a[i] + c[1])
        dV[i] = _motion_cross(Vp, S[i])
        dA[i] = _add(_motion_cross(Ap, S[i]), _motion_cross(Vp, dV[i]))
        dAv[i] = (2 * dV[i][0], 2 * dV[i][1])

    # feet: world points and forces, by body
    feet_of = {i: [] for i in range(n)}
    for k, foot in enumerate(FEET):
        frame = model.frames[robot.foot_frame_ids[foot]]
        body = joint_to_body[frame.parentJoint]
        point = p[body] + ca.mtimes(R[body], ca.DM(np.array(frame.placement.translation)))
        feet_of[body].append((k, point, f[3 * k:3 * k + 3]))

    # backward pass: composite inertias, variations, forces and feet of each subtree
    children = {i: [c for c in range(n) if bodies[c][0] == i] for i in range(n)}
    inertia = [None if b[5] is None else _Inertia.of_body(b[5], R[i], p[i]) for i, b in enumerate(bodies)]
    below = {}  # i -> bodies in the subtree of i
    for i in reversed(range(n)):
        below[i] = [i] + [k for c in children[i] for k in below[c]]
    composite, force, feet = [None] * n, [None] * n, [None] * n
    for i in reversed(range(n)):
        own = inertia[i]
        parts = [composite[c] for c in children[i] if composite[c] is not None]
        parts = ([own] if own is not None else []) + parts
        composite[i] = sum(parts[1:], parts[0]) if parts else None
        body_force = (zero, zero)
        if own is not None:
            h = own.apply(V[i])
            body_force = _add(own.apply(A[i]), _force_cross(V[i], h))
        for _, point, fk in feet_of[i]:
            body_force = _add(body_force, (-fk, -cross(point, fk)))
        force[i] = _add(body_force, *[force[c] for c in children[i]])
        feet[i] = feet_of[i] + [ft for c in children[i] for ft in feet[c]]

    # Dc_x as 6 x 6 matrices (motion -> force), summed up the tree from each body's
    # columns D_k e_c, applied once per column and transposed once per row (summing the
    # bodies' variations per entry took 37,993 instructions, more than AD's 30,860)
    unit = [(ca.DM(np.eye(6)[c, :3]), ca.DM(np.eye(6)[c, 3:])) for c in range(6)]
    dmat = [None] * n
    for i in reversed(range(n)):
        own = None if inertia[i] is None else ca.horzcat(*[
            ca.vertcat(*_variation(inertia[i], V[i], e)) for e in unit])
        parts = [m for m in [own] + [dmat[c] for c in children[i]] if m is not None]
        dmat[i] = sum(parts[1:], parts[0]) if parts else None

    def dc(x, w):  # Dc_x w
        if dmat[x] is None:
            return zero, zero
        out = ca.mtimes(dmat[x], ca.vertcat(*w))
        return out[:3], out[3:]

    def yc(x, m):
        return composite[x].apply(m) if composite[x] is not None else (zero, zero)

    # per row i: Yc_i S_i, Dc_i^T S_i, and the feet below i: sum of f x (S_i's velocity
    # of the foot point), which the angular part of a column's S_j dots into
    ys = [yc(i, S[i]) for i in range(n)]
    ds = [None if dmat[i] is None else ca.mtimes(dmat[i].T, ca.vertcat(*S[i])) for i in range(n)]
    foot_speed = [{k: S[i][0] + cross(S[i][1], point) for k, point, _ in feet[i]} for i in range(n)]
    feet_moment = [sum((cross(fk, foot_speed[i][k]) for k, _, fk in feet[i]), zero) for i in range(n)]

    dq, dv, da = ca.SX.zeros(n, n), ca.SX.zeros(n, n), ca.SX.zeros(n, n)
    for j in range(n):
        # rows at or above j take the composites of j's subtree (and S_j x* F_j, which
        # vanishes against S_j itself)
        feet_j = [(cross(S[j][1], fk), cross(point, cross(S[j][1], fk))) for _, point, fk in feet[j]]
        Wq = _add(yc(j, dA[j]), dc(j, dV[j]), _force_cross(S[j], force[j]), *feet_j)
        Wv = _add(yc(j, dAv[j]), dc(j, S[j]))
        i = j
        while i >= 0:
            dq[i, j], dv[i, j], da[i, j] = _dot(S[i], Wq), _dot(S[i], Wv), _dot(S[i], ys[j])
            i = bodies[i][0]
        # rows below j: their own composites, through the vectors of the row
        for i in below[j][1:]:
            dvj = ca.vertcat(*dV[j])
            d_term = 0 if ds[i] is None else ca.dot(ds[i], dvj)
            d_speed = 0 if ds[i] is None else ca.dot(ds[i], ca.vertcat(*S[j]))
            dq[i, j] = _dot(dA[j], ys[i]) + d_term + ca.dot(S[j][1], feet_moment[i])
            dv[i, j] = 2 * _dot(dV[j], ys[i]) + d_speed
            da[i, j] = _dot(S[j], ys[i])
    da = da + ca.diag(ca.DM(np.asarray(model.armature)))
    du = ca.vertcat(ca.DM.zeros(6, 12), -ca.DM.eye(12))
    df = ca.SX.zeros(n, 12)
    for i in range(n):
        for k, speed in foot_speed[i].items():
            df[i, 3 * k:3 * k + 3] = -speed.T
    return ca.horzcat(dq, dv, da, du, df)
