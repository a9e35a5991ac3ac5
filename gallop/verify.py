"""Independent physical check of a stored solution, with pinocchio's numerics only.

Nothing of the NLP is reused: the model is rebuilt from the configuration stored in
the file's provenance, and every check is recomputed from the stored arrays with
pinocchio (rnea, crba, frame placements, Jacobians). The collocation rule checked is
the transcription's own (Hermite-Simpson, separated form, nodes knot-mid-knot...).

Public names: Check, verify_solution, format_checks, momentum_balance, solver_box_reach.
"""

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gallop.contact import pyramid_coefficient
from gallop.gaits import get_gait
from gallop.metrics import classify_footfall, classify_sequence, footfall_from_contacts
from gallop.quadrature import cost_of_transport, interpolated_cot
from gallop.robot import FEET, build_robot


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    value: float
    tol: float
    detail: str = ""


class _Kinematics:
    """Foot positions, velocities and Jacobians at every node (pinocchio)."""

    def __init__(self, robot, q, v):
        model, data = robot.model, robot.model.createData()
        n = len(q)
        self.p, self.vel = np.zeros((n, 4, 3)), np.zeros((n, 4, 3))
        self.J = np.zeros((n, 4, 3, 18))
        for i in range(n):
            pin.computeJointJacobians(model, data, q[i])
            pin.updateFramePlacements(model, data)
            for j, foot in enumerate(FEET):
                fid = robot.foot_frame_ids[foot]
                self.p[i, j] = data.oMf[fid].translation
                self.J[i, j] = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
                self.vel[i, j] = self.J[i, j] @ v[i]


def _check(name, value, tol, detail=""):
    return Check(name, bool(value <= tol), float(value), float(tol), detail)


def _dynamics(robot, sol, kin):
    data = robot.model.createData()
    worst, where = 0.0, 0
    for i in range(len(sol["t"])):
        tau = pin.rnea(robot.model, data, sol["q"][i], sol["v"][i], sol["a"][i])
        res = tau - np.concatenate([np.zeros(6), sol["u"][i]])
        res -= sum(kin.J[i, j].T @ sol["f"][i, j] for j in range(4))
        if np.abs(res).max() > worst:
            worst, where = np.abs(res).max(), i
    return worst, where


def _stance_feet(robot, sol, kin, tols):
    c = sol["contact"].astype(bool)
    r = robot.foot_radius
    height = np.abs(kin.p[..., 2] - r)[c].max()
    speed = np.linalg.norm(kin.vel, axis=2)[c].max()
    slip = 0.0
    n = len(c)
    for j in range(4):  # drift from where each stance began
        for i in range(n):
            starts = c[i, j] and not c[i - 1, j] if i > 0 else c[0, j] and not c[-1, j]
            if starts:
                k = i
                while k < n and c[k, j]:
                    slip = max(slip, np.abs(kin.p[k, j, :2] - kin.p[i, j, :2]).max())
                    k += 1
    swing_low = max(0.0, (r - kin.p[..., 2])[~c].max()) if (~c).any() else 0.0
    return [_check("stance foot height", height, tols["foot_height"]),
            _check("stance foot slip", slip, tols["foot_slip"]),
            _check("stance foot speed", speed, tols["foot_speed"]),
            _check("swing feet above ground", swing_low, tols["foot_height"])]


def _consistency(sol):
    worst = 0.0
    t, q, v, a, dom = sol["t"], sol["q"], sol["v"], sol["a"], sol["domain"]
    for d in np.unique(dom):
        idx = np.flatnonzero(dom == d)
        for k in range(0, len(idx) - 2, 2):
            i0, ic, i1 = idx[k], idx[k + 1], idx[k + 2]
            h = t[i1] - t[i0]
            defects = [q[ic] - (q[i0] + q[i1]) / 2 - h / 8 * (v[i0] - v[i1]),
                       v[ic] - (v[i0] + v[i1]) / 2 - h / 8 * (a[i0] - a[i1]),
                       q[i1] - q[i0] - h / 6 * (v[i0] + 4 * v[ic] + v[i1]),
                       v[i1] - v[i0] - h / 6 * (a[i0] + 4 * a[ic] + a[i1])]
            worst = max(worst, max(np.abs(x).max() for x in defects))
    return worst


def momentum_balance(t, momentum, wrench, domain, weight, length):
    """Worst centroidal momentum imbalance of a domain, relative to its weight impulse.

    Over each domain the change of the centroidal momentum (linear N s, angular about
    the COM N m s) must equal the impulse of gravity and the contact forces, integrated
    by Simpson's rule on the Hermite-Simpson nodes (knot, mid, knot). Node-wise checks
    cannot see a trajectory that satisfies the dynamics at every node but not between
    them (a long domain on few intervals with the legs swinging: TGG at 5 m/s once
    "converged" with a 1.0 s flight on 5 intervals in which the COM did not fall).

    Parameters
    ----------
    t : (N,) s; momentum, wrench : (N, 6), linear then angular; domain : (N,)
    weight : m g (N); length : m, scales the angular rows to the linear ones

    Returns
    -------
    worst relative imbalance (-), and the domain where it occurs
    """
    worst, where = 0.0, 0
    scale = np.r_[np.ones(3), np.full(3, 1.0 / length)]
    for d in np.unique(domain):
        idx = np.flatnonzero(domain == d)
        i0, ic, i1 = idx[:-2:2], idx[1:-1:2], idx[2::2]
        impulse = ((t[i1] - t[i0])[:, None] / 6 * (wrench[i0] + 4 * wrench[ic] + wrench[i1])).sum(0)
        gap = np.abs(momentum[idx[-1]] - momentum[idx[0]] - impulse) * scale
        rel = gap.max() / (weight * max(t[idx[-1]] - t[idx[0]], 1e-9))
        if rel > worst:
            worst, where = rel, int(d)
    return worst, where


def _centroidal(robot, sol, kin):
    """Centroidal momentum and the external wrench about the COM at every node."""
    model, data = robot.model, robot.model.createData()
    n = len(sol["t"])
    momentum, wrench = np.zeros((n, 6)), np.zeros((n, 6))
    gravity = np.array([0.0, 0.0, -robot.mass * robot.gravity])
    for i in range(n):
        pin.computeCentroidalMomentum(model, data, sol["q"][i], sol["v"][i])
        momentum[i], com = data.hg.vector, data.com[0]
        f = sol["f"][i]
        wrench[i, :3] = f.sum(0) + gravity
        wrench[i, 3:] = np.cross(kin.p[i] - com, f).sum(0)
    return momentum, wrench


def _events(robot, sol, kin, mu):
    """Impact map at touchdowns, continuity at liftoffs; energy absorbed (J)."""
    data = robot.model.createData()
    dom, c = sol["domain"], sol["contact"].astype(bool)
    n = len(dom)
    ends = list(np.flatnonzero(dom[1:] != dom[:-1])) + [n - 1]
    worst_v, worst_q, worst_lam, lost, lift_force = 0.0, 0.0, 0.0, 0.0, 0.0
    for i in ends:
        j = (i + 1) % n
        q_gap = sol["q"][j] - sol["q"][i]
        worst_q = max(worst_q, np.abs(q_gap[1:] if j == 0 else q_gap).max())
        vm, vp = sol["v"][i], sol["v"][j]
        landed = c[j] & ~c[i]
        if landed.any():
            M = pin.crba(robot.model, data, sol["q"][i])
            M = np.triu(M) + np.triu(M, 1).T
            Jc = kin.J[i][c[j]].reshape(-1, 18)
            Minv_JT = np.linalg.solve(M, Jc.T)
            lam = np.linalg.solve(Jc @ Minv_JT, -Jc @ vm)
            v_expected = vm + Minv_JT @ lam
            worst_v = max(worst_v, np.abs(vp - v_expected).max())
            lam3 = lam.reshape(-1, 3)
            worst_lam = max(worst_lam, -lam3[:, 2].min(),
                            (np.abs(lam3[:, :2]).max(axis=1) - mu * lam3[:, 2]).max())
            lost += 0.5 * vm @ M @ vm - 0.5 * v_expected @ M @ v_expected
        else:
            worst_v = max(worst_v, np.abs(vp - vm).max())
            lifted = c[i] & ~c[j]
            lift_force = max(lift_force, np.abs(sol["f"][i][lifted]).max(initial=0.0))
    return worst_v, worst_q, worst_lam, lost, lift_force


def _forces_and_limits(robot, sol, mu):
    f, c = sol["f"], sol["contact"].astype(bool)
    fz = f[..., 2]
    tangential = np.maximum(np.abs(f[..., 0]), np.abs(f[..., 1])) - mu * fz
    force = max(0.0, (-fz)[c].max(), tangential[c].max(), np.abs(f[~c]).max(initial=0.0))
    tau = np.abs(sol["u"]) / robot.tau_limit - 1.0
    speed = np.abs(sol["v"]) / robot.v_limit - 1.0
    q = sol["q"]
    span = np.where(np.isfinite(robot.q_upper - robot.q_lower), robot.q_upper - robot.q_lower, 1.0)
    pos = np.maximum(robot.q_lower - q, q - robot.q_upper) / span
    pos = np.where(np.isfinite(pos), pos, -1.0)
    return force, max(0.0, tau.max(), speed.max(), pos.max())


def solver_box_reach(sol, bounds):
    """Largest fraction of the solver's own boxes a solution reaches (1 = on the box).

    `bounds.acceleration` (every coordinate) and `bounds.base_speed` (the base's rates)
    are boxes for the solver, not limits of the robot (SPEC 3 has none): a solution
    pressing on them is shaped by them, as 600 rad/s^2 once shaped the whole sweep.
    """
    acc = np.abs(sol["a"]).max() / bounds["acceleration"]
    base = np.abs(sol["v"][:, :6]).max() / bounds["base_speed"]
    return float(max(acc, base))


def verify_solution(sol, config):
    """Run every check on a solution dict (gallop.storage.read_solution).

    Parameters
    ----------
    config : dict, the study configuration (normally the one in the file's provenance)

    Returns
    -------
    list of Check, and a dict of derived numbers (impact energy, quadrature CoT)
    """
    robot = build_robot(config)
    tols = config["verify"]
    kin = _Kinematics(robot, sol["q"], sol["v"])
    residual, node = _dynamics(robot, sol, kin)
    checks = [_check("inverse dynamics residual (N, N m)", residual, tols["dynamics_residual"],
                     f"worst at node {node}")]
    checks += _stance_feet(robot, sol, kin, tols)
    checks.append(_check("collocation consistency", _consistency(sol), tols["consistency"]))
    imbalance, domain = momentum_balance(sol["t"], *_centroidal(robot, sol, kin), sol["domain"],
                                         robot.mass * robot.gravity, config["model"]["hip_x"])
    checks.append(_check("momentum balance over each domain (relative to m g T)", imbalance,
                         tols["momentum"], f"worst in domain {domain}"))
    mu = pyramid_coefficient(config["bounds"]["friction"])
    dv, dq, dlam, lost, lift = _events(robot, sol, kin, mu)
    checks += [_check("impact map and event continuity (m/s)", dv, tols["impact"]),
               _check("periodicity and position continuity", dq, tols["periodicity"]),
               _check("impulses compressive and within friction (N s)", max(0.0, dlam), tols["force"]),
               _check("liftoff force zero (N)", lift, tols["force"])]
    force, limits = _forces_and_limits(robot, sol, mu)
    checks += [_check("unilateral forces and friction pyramid (N)", force, tols["force"]),
               _check("torque, speed and joint limits (relative)", limits, tols["limits"]),
               _check("solver boxes not reached (accelerations, base rates; fraction)",
                      solver_box_reach(sol, config["bounds"]), tols["solver_box"])]
    t, q = sol["t"], sol["q"]
    distance, period = q[-1, 0] - q[0, 0], t[-1] - t[0]
    speed = float(sol["attrs"]["speed"])
    checks.append(_check("average speed (m/s)", abs(distance / period - speed),
                         config["bounds"]["speed_tolerance"] + 1e-6))
    rates = (t, sol["v"][:, 6:], sol["a"][:, 6:], sol["u"], sol["domain"], robot.mass,
             robot.gravity, distance)
    cot_q = cost_of_transport(*rates, config["objective"]["power_points"])
    cot_i = interpolated_cot(*rates)
    cot = float(sol["attrs"]["cot"])
    scale = max(abs(cot), 1e-12)
    checks.append(_check("CoT quadrature vs stored (relative)", abs(cot_q - cot) / scale,
                         tols["cot_agreement"], f"quadrature {cot_q:.5f}, stored {cot:.5f}"))
    # power between the nodes: the interpolated trajectory sampled densely
    checks.append(_check("CoT between nodes vs stored (relative)", abs(cot_i - cot) / scale,
                         tols["cot_interpolated"], f"64 samples per interval {cot_i:.5f}"))
    gait = get_gait(sol["attrs"]["gait"]).id
    by_sequence = classify_sequence(sol["contact"])
    by_lags = classify_footfall(footfall_from_contacts(t, sol["contact"]))
    checks.append(Check("gait class", by_sequence == gait and by_lags == gait,
                        0.0, 0.0, f"claimed {gait}, contact sequence {by_sequence}, lags {by_lags}"))
    return checks, dict(impact_energy_loss_J=lost, cot_quadrature=cot_q, cot_interpolated=cot_i)


def format_checks(checks):
    lines = []
    for c in checks:
        tag = "PASS" if c.ok else "FAIL"
        extra = f" ({c.detail})" if c.detail else ""
        lines.append(f"{tag} {c.name}: {c.value:.3g} <= {c.tol:.3g}{extra}" if c.tol
                     else f"{tag} {c.name}{extra}")
    return "\n".join(lines)
