"""Initial guess of a stride from the gait definition alone.

The base moves straight at the target speed at a fixed height; each foot is under
its hip at mid-stance and swings on a raised cosine between stances; the legs follow
by inverse kinematics; rates and accelerations are central differences of that path;
stance feet share the weight evenly over the stride, and the torques are the inverse
dynamics with those forces.

Public names: contact_times, guess_trajectory, leg_ik.
"""

import numpy as np
import pinocchio as pin

from gallop.robot import FEET


def contact_times(gait, durations):
    """Touchdown and liftoff time (s) of every foot from the domain durations.

    Returns
    -------
    dict foot -> (t_touchdown, t_liftoff), times in [0, period)
    """
    ends = np.cumsum(durations)
    period = ends[-1]
    times = {f: [None, None] for f in FEET}
    for e, event in enumerate(gait.events):
        times[event.foot][0 if event.kind == "touchdown" else 1] = ends[e] % period
    return {f: tuple(t) for f, t in times.items()}


def _foot_path(t, t_td, t_lo, period, speed, offset, radius, lift):
    """World position (3,) of one foot at time t of the guess."""
    stance = (t_lo - t_td) % period
    tau = (t - t_td) % period
    mid_prev = t - tau + stance / 2
    if tau <= stance:
        x, z = speed * mid_prev, radius
    else:
        sigma = (tau - stance) / (period - stance)
        blend = 0.5 - 0.5 * np.cos(np.pi * sigma)
        x = speed * (mid_prev + blend * period)
        z = radius + lift * np.sin(np.pi * sigma)
    return np.array([x + offset[0], offset[1], z])


def leg_ik(robot, data, q, targets, iterations=30):
    """Leg joint angles putting each foot at `targets[foot]` (world, m), base fixed.

    Damped Gauss-Newton on each 3-joint leg with pinocchio's frame Jacobians.
    """
    q = q.copy()
    model = robot.model
    for _ in range(iterations):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        worst = 0.0
        for foot, target in targets.items():
            fid, idx = robot.foot_frame_ids[foot], list(robot.leg_index[foot])
            err = target - data.oMf[fid].translation
            worst = max(worst, np.abs(err).max())
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3, idx]
            q[idx] += np.linalg.solve(J.T @ J + 1e-6 * np.eye(3), J.T @ err)
        if worst < 1e-10:
            break
    return q


def _configuration(robot, data, gait, times, t, speed, guess_cfg, q_seed):
    period = sum(times["_durations"])
    q = q_seed.copy()
    q[0], q[2] = speed * t, guess_cfg["base_height"]
    targets = {}
    for foot in FEET:
        hip = robot.model.jointPlacements[robot.model.getJointId(f"{foot}_hip_joint")].translation
        thigh = robot.model.jointPlacements[robot.model.getJointId(f"{foot}_thigh_joint")].translation
        offset = (hip[0], hip[1] + thigh[1])
        t_td, t_lo = times[foot]
        targets[foot] = _foot_path(t, t_td, t_lo, period, speed, offset,
                                   robot.foot_radius, guess_cfg["swing_height"])
    return leg_ik(robot, data, q, targets)


def guess_durations(gait, period, single_fraction):
    """Domain durations (s): single stance gets `single_fraction` of the period each."""
    n_single = sum(gait.domain_kind(d) == "single" for d in range(gait.n_domains))
    rest = (1.0 - n_single * single_fraction) / (gait.n_domains - n_single)
    return np.array([period * (single_fraction if gait.domain_kind(d) == "single" else rest)
                     for d in range(gait.n_domains)])


def guess_trajectory(robot, gait, speed, intervals, guess_cfg, period):
    """Trajectory dict (t, q, v, a, u, f, durations, impulse) on the given grid.

    Parameters
    ----------
    intervals : list of int, Hermite-Simpson intervals per domain
    period : float, s, guessed stride period
    """
    durations = guess_durations(gait, period, guess_cfg["single_fraction"])
    times = dict(contact_times(gait, durations), _durations=durations)
    t_nodes, stance_flags = [], []
    start = 0.0
    for d, k in enumerate(intervals):
        t_nodes.append(start + np.linspace(0.0, durations[d], 2 * k + 1))
        stance_flags += [[f in gait.stances[d] for f in FEET]] * (2 * k + 1)
        start += durations[d]
    t_nodes = np.concatenate(t_nodes)
    contact = np.array(stance_flags)
    data = robot.model.createData()
    q_seed = np.zeros(18)
    for foot in FEET:
        q_seed[list(robot.leg_index[foot])] = [0.0, 0.8, -1.5]
    eps = 1e-4
    config = lambda t: _configuration(robot, data, gait, times, t, speed, guess_cfg, q_seed)  # noqa: E731
    q = np.array([config(t) for t in t_nodes])
    q_plus = np.array([config(t + eps) for t in t_nodes])
    q_minus = np.array([config(t - eps) for t in t_nodes])
    v = (q_plus - q_minus) / (2 * eps)
    a = np.clip((q_plus - 2 * q + q_minus) / eps**2, -200.0, 200.0)
    total_stance = sum((times[f][1] - times[f][0]) % period for f in FEET)
    fz = robot.mass * robot.gravity * period / total_stance
    f = np.zeros((len(t_nodes), 4, 3))
    f[..., 2] = fz * contact
    u = np.zeros((len(t_nodes), 12))
    for i in range(len(t_nodes)):
        tau = pin.rnea(robot.model, data, q[i], v[i], a[i])
        pin.computeJointJacobians(robot.model, data, q[i])
        pin.updateFramePlacements(robot.model, data)
        for j, foot in enumerate(FEET):
            J = pin.getFrameJacobian(robot.model, data, robot.foot_frame_ids[foot],
                                     pin.LOCAL_WORLD_ALIGNED)[:3]
            tau -= J.T @ f[i, j]
        u[i] = np.clip(tau[6:], -robot.tau_limit, robot.tau_limit)
    return dict(t=t_nodes, q=q, v=v, a=a, u=u, f=f, durations=durations,
                impulse=np.zeros((gait.n_domains, 4, 3)), contact=contact)
