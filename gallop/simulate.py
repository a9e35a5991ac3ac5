"""Validation of an optimised gait in MuJoCo under a QP tracking controller (SPEC 6).

The MuJoCo model is generated from the same pinocchio model the optimisation used
(bodies, joint placements, inertias, torque limits), with sphere feet of the foot
radius, the friction coefficient of the config and its contact time constant
(`simulation.contact_solref`: stiff, as near the optimisation's rigid contact as
MuJoCo's time step allows; at MuJoCo's default 0.02 s the stance feet sink and a
lifting foot drags). MuJoCo's base is a free joint (quaternion, body-frame angular
velocity); the controller converts its state to the study's Euler coordinates and
computes everything with pinocchio.

Controller, every control step: the reference (q, v, a, u, f and the stance set) at
the current time modulo the stride period, from the stored nodes by the
transcription's interpolants; then one QP (OSQP) over joint-space accelerations,
torques and the planned stance feet's forces,

    min  |qdd - qdd_des|_W^2 + w_c sum_stance |J_i qdd + dJ_i v|^2
         + w_f |f - f_ref|^2 / (m g)^2 + w_u |u - u_ref|^2 / tau_max^2
    s.t. M qdd + h = S^T u + J_c^T f,  f_z >= 0, friction pyramid, |u| <= tau_max,

with qdd_des = a_ref + Kp (q_ref - q) + Kd (v_ref - v) and W = diag(w_base (6 times),
1 (12 times)). Two feedbacks shape q_ref - q: the base's forward position error counts
only `x_feedback` of it (the speed is what matters, not where the clock says the robot
should be), and each swing foot's target moves by s k (v_xy - v_ref_xy), Raibert's
landing correction (k = `foot_placement`, s the swing's progress from 0 at liftoff to 1
at touchdown, so that the target does not jump), mapped into its leg's joints through
the foot Jacobian. The torques go to MuJoCo's motors. Falls: base below `fall_height`
or |roll|, |pitch| over `fall_angle_deg`.

Public names: mjcf, to_euler_state, to_mujoco_state, Reference, simulate.
"""

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy import sparse
from scipy.spatial.transform import Rotation

from gallop.contact import friction_pyramid, pyramid_coefficient
from gallop.quadrature import resample_domain
from gallop.robot import FEET


# -- model --------------------------------------------------------------------------
def _vec(x):
    return " ".join(f"{float(v):.10g}" for v in np.ravel(x))


def _inertial(inertia):
    c = inertia.inertia
    return (f'<inertial pos="{_vec(inertia.lever)}" mass="{inertia.mass:.10g}" '
            f'fullinertia="{_vec([c[0, 0], c[1, 1], c[2, 2], c[0, 1], c[0, 2], c[1, 2]])}"/>')


def _quat_wxyz(rotation):
    x, y, z, w = Rotation.from_matrix(rotation).as_quat()
    return [w, x, y, z]


def _links(j, children, feet):
    """Capsules from body j's origin to its children's and feet's (visual only: no
    contact, no mass, the inertias being given)."""
    ends = [np.asarray(c) for c in children] + [np.asarray(f) for f in feet]
    return [f'<geom type="capsule" size="0.015" fromto="0 0 0 {_vec(e)}" contype="0" conaffinity="0" '
            f'mass="0" rgba="0.3 0.3 0.35 1"/>' for e in ends if np.linalg.norm(e) > 1e-6]


def mjcf(robot, friction, timestep=5e-4, solref=(0.002, 1.0), visual=False):
    """MJCF text of the robot on a flat floor: same bodies, inertias and armature as
    pinocchio.

    Joints appear in pinocchio's order, so MuJoCo's qpos[7:] equals q[6:]. With
    `visual`, massless contact-free links (a box for the trunk, capsules for the legs)
    and a light, for pictures.
    """
    model = robot.model
    feet_of = {}
    for foot, fid in robot.foot_frame_ids.items():
        feet_of.setdefault(model.frames[fid].parentJoint, []).append((foot, model.frames[fid].placement))
    children = {}
    for j in range(2, model.njoints):
        children.setdefault(model.parents[j], []).append(j)
    r = robot.foot_radius

    def body(j):
        placement = model.jointPlacements[j]
        axis = {"X": "1 0 0", "Y": "0 1 0", "Z": "0 0 1"}[model.joints[j].shortname()[-1]]
        lo, hi = model.lowerPositionLimit[model.idx_qs[j]], model.upperPositionLimit[model.idx_qs[j]]
        parts = [f'<body name="{model.names[j]}" pos="{_vec(placement.translation)}" '
                 f'quat="{_vec(_quat_wxyz(placement.rotation))}">', _inertial(model.inertias[j]),
                 f'<joint name="{model.names[j]}" axis="{axis}" range="{lo:.10g} {hi:.10g}" limited="true" '
                 f'armature="{model.armature[model.idx_vs[j]]:.10g}"/>']
        for foot, where in feet_of.get(j, []):
            parts.append(f'<geom name="{foot}_foot" type="sphere" size="{r}" pos="{_vec(where.translation)}" '
                         f'friction="{friction} 0.005 0.0001" contype="1" conaffinity="0"/>')
        if visual:
            parts += _links(j, [model.jointPlacements[c].translation for c in children.get(j, [])],
                            [where.translation for _, where in feet_of.get(j, [])])
        parts += [body(c) for c in children.get(j, [])]
        parts.append("</body>")
        return "\n".join(parts)

    motors = "\n".join(
        f'<motor name="{model.names[j]}" joint="{model.names[j]}" ctrllimited="true" '
        f'ctrlrange="{-robot.tau_limit[model.idx_vs[j] - 6]:.10g} {robot.tau_limit[model.idx_vs[j] - 6]:.10g}"/>'
        for j in range(2, model.njoints))
    shell = ['<geom type="box" size="0.1335 0.097 0.057" contype="0" conaffinity="0" mass="0" '
             'rgba="0.6 0.6 0.65 1"/>'] if visual else []  # the A1 trunk's outline
    light = '<light pos="0 -1 3" dir="0 0.3 -1" directional="true"/>' if visual else ""
    # a chequered floor, 0.25 m squares, so that the motion over it shows
    asset = ('<asset><texture name="grid" type="2d" builtin="checker" rgb1="0.75 0.75 0.75" '
             'rgb2="0.55 0.55 0.55" width="64" height="64"/><material name="grid" texture="grid" '
             'texrepeat="4 4" texuniform="true"/></asset>') if visual else ""
    floor_material = ' material="grid"' if visual else ""
    trunk = "\n".join([_inertial(model.inertias[1]), '<freejoint name="base"/>'] + shell
                      + [body(c) for c in children.get(1, [])])
    return f"""<mujoco model="gallop_a1">
<compiler angle="radian" autolimits="true"/>
<option timestep="{timestep}" gravity="0 0 {-robot.gravity:.10g}" integrator="implicitfast"/>
<default><geom solref="{_vec(solref)}"/></default>{asset}
<worldbody>{light}
<geom name="floor" type="plane" size="0 0 1" friction="{friction} 0.005 0.0001" contype="0" conaffinity="1"{floor_material}/>
<body name="trunk" pos="0 0 0.3">
{trunk}
</body>
</worldbody>
<actuator>
{motors}
</actuator>
</mujoco>"""


# -- coordinates --------------------------------------------------------------------
def _euler_rate_map(yaw, pitch):
    """E with omega_world = E [yaw_dot, pitch_dot, roll_dot] for R = Rz Ry Rx."""
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    return np.array([[0.0, -sy, cy * cp], [0.0, cy, sy * cp], [1.0, 0.0, -sp]])


def to_mujoco_state(q, v):
    """(qpos, qvel) of MuJoCo's free-joint model from Euler coordinates (q, v)."""
    yaw, pitch, roll = q[3:6]
    rot = Rotation.from_euler("ZYX", [yaw, pitch, roll])
    x, y, z, w = rot.as_quat()
    omega_world = _euler_rate_map(yaw, pitch) @ v[3:6]
    qpos = np.concatenate([q[:3], [w, x, y, z], q[6:]])
    qvel = np.concatenate([v[:3], rot.as_matrix().T @ omega_world, v[6:]])
    return qpos, qvel


def to_euler_state(qpos, qvel):
    """(q, v) in the study's Euler coordinates from MuJoCo's (qpos, qvel)."""
    w, x, y, z = qpos[3:7]
    rot = Rotation.from_quat([x, y, z, w])
    yaw, pitch, roll = rot.as_euler("ZYX")
    rates = np.linalg.solve(_euler_rate_map(yaw, pitch), rot.as_matrix() @ qvel[3:6])
    return (np.concatenate([qpos[:3], [yaw, pitch, roll], qpos[7:]]),
            np.concatenate([qvel[:3], rates, qvel[6:]]))


# -- reference ----------------------------------------------------------------------
@dataclass
class Reference:
    """The stored trajectory as a function of time, repeated stride after stride.

    Between nodes by the transcription's own interpolants (gallop.quadrature.
    resample_domain: q and v cubic Hermite, a, u and f quadratic through knot, midpoint
    and knot), so that the reference between nodes is the motion the optimiser costed.
    """

    sol: dict

    def __post_init__(self):
        t, domain = self.sol["t"], self.sol["domain"]
        self.period = float(t[-1])
        self.distance = float(self.sol["q"][-1, 0] - self.sol["q"][0, 0])
        # each domain's node indices, in the order of the stride (boundary nodes repeat)
        starts = np.flatnonzero(np.r_[True, domain[1:] != domain[:-1]])
        self.domains = [np.arange(a, b) for a, b in zip(starts, np.r_[starts[1:], len(t)])]
        self.ends = np.array([t[idx[-1]] for idx in self.domains])
        # each foot's liftoff time and swing duration (s): one swing per stride
        c = self.sol["contact"].astype(bool)
        self.liftoff, self.swing = np.zeros(4), np.ones(4)
        for j in range(4):
            lift, land = (np.flatnonzero(c[:, j] & ~np.roll(c[:, j], k)) for k in (-1, 1))
            if lift.size and land.size:
                self.liftoff[j] = t[(lift[0] + 1) % len(t)] % self.period
                self.swing[j] = (t[land[0]] - self.liftoff[j]) % self.period

    def at(self, time):
        """Reference q, v, a, u, f (4, 3) and stance flags (4,) at `time` (s)."""
        stride, tau = divmod(time, self.period)
        # right-continuous: at an event the domain after it
        d = min(int(np.searchsorted(self.ends, tau, side="right")), len(self.domains) - 1)
        idx, sol = self.domains[d], self.sol
        q, v, a, (u, f) = resample_domain([tau], sol["t"][idx], sol["q"][idx], sol["v"][idx],
                                          sol["a"][idx], others=(sol["u"][idx], sol["f"][idx]))
        q = q[0].copy()
        q[0] += stride * self.distance
        progress = np.clip(((tau - self.liftoff) % self.period) / self.swing, 0.0, 1.0)
        return {"q": q, "v": v[0], "a": a[0], "u": u[0], "f": f[0].reshape(4, 3),
                "contact": sol["contact"][idx[0]].astype(bool), "swing_progress": progress}


# -- controller ---------------------------------------------------------------------
class TrackingQP:
    """The QP tracking controller of the module docstring."""

    def __init__(self, robot, sim_cfg, friction):
        import osqp  # noqa: F401  (fail early if missing)

        self.robot, self.model = robot, robot.model
        self.data = robot.model.createData()
        self.cfg = sim_cfg
        self.pyramid = np.array(friction_pyramid(*np.eye(3), pyramid_coefficient(friction)))  # (4, 3)
        self.S = np.hstack([np.zeros((12, 6)), np.eye(12)])

    def _landing_correction(self, q, v, ref):
        """(18,) joint offsets that move each swing foot by s k (v_xy - v_ref_xy), m."""
        out = np.zeros(18)
        dv = np.r_[v[:2] - ref["v"][:2], 0.0]
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for j, foot in enumerate(FEET):
            if ref["contact"][j] or not self.cfg["foot_placement"]:
                continue
            J = pin.computeFrameJacobian(self.model, self.data, q, self.robot.foot_frame_ids[foot], lwa)[:3]
            leg = list(self.robot.leg_index[foot])
            shift = ref["swing_progress"][j] * self.cfg["foot_placement"] * dv
            out[leg] = np.linalg.lstsq(J[:, leg], shift, rcond=None)[0]
        return out

    def __call__(self, q, v, ref):
        import osqp

        model, data, robot, c = self.model, self.data, self.robot, self.cfg
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(model, data, q, v)
        pin.forwardKinematics(model, data, q, v, np.zeros(18))
        pin.updateFramePlacements(model, data)
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        stance = [f for f, on in zip(FEET, ref["contact"]) if on]
        J = [pin.computeFrameJacobian(model, data, q, robot.foot_frame_ids[f], lwa)[:3] for f in stance]
        dJv = [pin.getFrameClassicalAcceleration(model, data, robot.foot_frame_ids[f], lwa).linear
               for f in stance]
        nc = 3 * len(stance)
        n = 18 + 12 + nc
        err = ref["q"] - q
        err[0] *= c["x_feedback"]
        err += self._landing_correction(q, v, ref)
        qdd_des = ref["a"] + c["kp"] * err + c["kd"] * (ref["v"] - v)
        mg = robot.mass * robot.gravity
        tau_max = robot.tau_limit
        # cost 1/2 x'Px + p'x
        P = np.zeros((n, n))
        p = np.zeros(n)
        # the base's six accelerations weigh w_base against each joint's: the forces of
        # the short stances are all there is to correct the trunk before the next flight
        w_q = np.concatenate([np.full(6, c["w_base"]), np.ones(12)])
        P[:18, :18] += np.diag(w_q)
        p[:18] -= w_q * qdd_des
        for k, (Jk, ak) in enumerate(zip(J, dJv)):
            P[:18, :18] += c["w_contact"] * Jk.T @ Jk
            p[:18] += c["w_contact"] * Jk.T @ ak
        w_u = c["w_torque"] / tau_max**2
        P[18:30, 18:30] += np.diag(w_u)
        p[18:30] -= w_u * ref["u"]
        f_ref = np.concatenate([ref["f"][FEET.index(f)] for f in stance]) if stance else np.zeros(0)
        P[30:, 30:] += c["w_force"] / mg**2 * np.eye(nc)
        p[30:] -= c["w_force"] / mg**2 * f_ref
        # dynamics equality, friction and torque limits
        A_dyn = np.hstack([M, -self.S.T] + ([-np.vstack(J).T] if stance else []))
        rows, lo, hi = [A_dyn], [-h], [-h]
        for k in range(len(stance)):
            pyr = np.zeros((5, n))
            i = 30 + 3 * k
            pyr[:4, i:i + 3] = self.pyramid
            pyr[4, i + 2] = -1
            rows.append(pyr)
            lo.append(np.full(5, -np.inf))
            hi.append(np.zeros(5))
        box = np.zeros((12, n))
        box[:, 18:30] = np.eye(12)
        rows.append(box)
        lo.append(-tau_max)
        hi.append(tau_max)
        solver = osqp.OSQP()
        solver.setup(sparse.csc_matrix(np.triu(P)), p, sparse.csc_matrix(np.vstack(rows)),
                     np.concatenate(lo), np.concatenate(hi), verbose=False, eps_abs=1e-6,
                     eps_rel=1e-6, polishing=True, max_iter=4000)
        res = solver.solve()
        if res.x is None or not np.all(np.isfinite(res.x)):
            return np.clip(ref["u"], -tau_max, tau_max), False
        return np.clip(res.x[18:30], -tau_max, tau_max), True


# -- simulation ---------------------------------------------------------------------
def simulate(robot, sol, config):
    """Run the gait of solution `sol` in MuJoCo from its first node.

    Parameters
    ----------
    config : dict, the study configuration; its `simulation` section sets strides,
        time steps, gains, weights and the fall criteria.

    Returns
    -------
    dict with strides_survived, fell, speed_m_s, cot_per_stride, cot_optimised,
    torso ranges (deg, simulated and optimised), joint tracking RMS (rad), the peak
    torque of each joint kind as a fraction of its limit, QP failures.
    """
    import mujoco

    from gallop.metrics import torso_ranges

    sim_cfg = config["simulation"]
    m = mujoco.MjModel.from_xml_string(mjcf(robot, config["bounds"]["friction"], sim_cfg["timestep"],
                                             sim_cfg["contact_solref"]))
    d = mujoco.MjData(m)
    ref = Reference(sol)
    qpos, qvel = to_mujoco_state(sol["q"][0], sol["v"][0])
    d.qpos[:], d.qvel[:] = qpos, qvel
    mujoco.mj_forward(m, d)
    controller = TrackingQP(robot, sim_cfg, config["bounds"]["friction"])
    steps_per_control = max(1, round(sim_cfg["control_period"] / sim_cfg["timestep"]))
    n_strides = sim_cfg["strides"]
    t_end = n_strides * ref.period
    deg = np.pi / 180
    per_stride = [dict(work=0.0, x0=float(d.qpos[0]), q=[], err=[]) for _ in range(n_strides)]
    foot_geoms = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{f}_foot") for f in FEET]
    contact_mismatch = np.zeros(2)  # control steps with a swing foot touching, a stance foot not
    fell, qp_failures, time, peak = False, 0, 0.0, np.zeros(12)
    while time < t_end - 1e-12:
        q, v = to_euler_state(d.qpos.copy(), d.qvel.copy())
        k = min(int(time // ref.period), n_strides - 1)
        if q[2] < sim_cfg["fall_height"] or max(abs(q[4]), abs(q[5])) > sim_cfg["fall_angle_deg"] * deg:
            fell = True
            break
        r = ref.at(time)
        touching = np.zeros(4, bool)
        for c in d.contact[:d.ncon]:
            for g in (c.geom1, c.geom2):
                if g in foot_geoms:
                    touching[foot_geoms.index(g)] = True
        contact_mismatch += [np.any(touching & ~r["contact"]), np.any(~touching & r["contact"])]
        u, ok = controller(q, v, r)
        qp_failures += not ok
        peak = np.maximum(peak, np.abs(u) / robot.tau_limit)
        d.ctrl[:] = u
        for _ in range(steps_per_control):
            mujoco.mj_step(m, d)
            per_stride[k]["work"] += float(np.abs(u * d.qvel[6:]).sum()) * m.opt.timestep
        time = float(d.time)
        per_stride[k]["q"].append(q)
        per_stride[k]["err"].append(r["q"][6:] - q[6:])
        if int(time // ref.period) > k and k + 1 < n_strides:
            per_stride[k + 1]["x0"] = float(d.qpos[0])
    survived = 0
    cot, speed = [], []
    mg = robot.mass * robot.gravity
    x_end = float(d.qpos[0])
    for k, stride in enumerate(per_stride):
        if time < (k + 1) * ref.period - 1e-9 or (fell and k == int(time // ref.period)):
            break
        dist = (per_stride[k + 1]["x0"] if k + 1 < n_strides else x_end) - stride["x0"]
        survived += 1
        cot.append(stride["work"] / (mg * dist) if dist > 0 else float("inf"))
        speed.append(dist / ref.period)
    qs = np.array([q for s in per_stride for q in s["q"]]) if any(s["q"] for s in per_stride) else sol["q"][:1]
    errs = np.array([e for s in per_stride for e in s["err"]]) if qs.shape[0] > 1 else np.zeros((1, 12))
    return dict(
        strides_survived=survived, strides_run=n_strides, fell=fell, qp_failures=int(qp_failures),
        speed_m_s=float(np.mean(speed)) if speed else float("nan"),
        target_speed_m_s=float(sol["attrs"]["speed"]),
        cot_per_stride=[float(x) for x in cot], cot_optimised=float(sol["attrs"]["cot"]),
        torso_range_deg={k: float(v) for k, v in torso_ranges(qs).items()},
        torso_range_optimised_deg={k: float(v) for k, v in torso_ranges(sol["q"]).items()},
        joint_tracking_rms_rad=float(np.sqrt(np.mean(errs**2))),
        peak_torque_of_limit={kind: float(peak[[robot.leg_index[f][k] - 6 for f in FEET]].max())
                              for k, kind in enumerate(("hip", "thigh", "calf"))},
        swing_foot_touching_fraction=float(contact_mismatch[0] / max(1, len(errs))),
        stance_foot_off_fraction=float(contact_mismatch[1] / max(1, len(errs))))
