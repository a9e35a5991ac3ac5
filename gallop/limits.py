"""Which of the study's limits a stored solution reaches: why a continuation chain ends.

Each limit family gets a reach: 1 on the limit, 0 far from it (at most 1 for a
solution within its bounds). For a bound |x| <= b the reach is max |x| / b; for a
range [lo, hi] it is 1 - (distance to the nearer end) / (hi - lo); for a one-sided
bound x >= lo with a natural scale s (a clearance, a shortest duration) it is
1 - (min x - lo) / s. A limit *binds* when its reach is at least 1 - BIND_TOL: an
interior-point optimum (Ipopt's barrier ends near 1e-9) sits on an active bound to
far better than that, and an inactive bound is typically percents away.

The families are the robot's and the study's limits (PHYSICAL) and the solver's own
boxes (SOLVER_BOXES: `bounds.acceleration`, `bounds.base_speed`), which a solution
should not reach (verify rejects one at 0.99). A chain that ends at a point where a
physical limit binds ends at a feasibility boundary of the model; one where none
binds ends in a solver failure.

Public names: BIND_TOL, PHYSICAL, SOLVER_BOXES, limit_reach, binding.
"""

import numpy as np
import pinocchio as pin

from gallop.contact import pyramid_coefficient
from gallop.gaits import get_gait, touchdown_lags
from gallop.robot import FEET, LEG_JOINTS

BIND_TOL = 1e-3
PHYSICAL = tuple(f"{kind} {joint}" for kind in ("torque", "joint speed", "joint angle")
                 for joint in LEG_JOINTS) + (
    "base height", "base lateral", "base attitude", "shortest domain", "longest domain",
    "friction", "touchdown velocity", "swing clearance", "touchdown lag")
SOLVER_BOXES = ("acceleration box", "base rate box")


def _in_range(x, lo, hi):
    x = np.asarray(x, float)
    return float(1.0 - np.min(np.minimum(x - lo, hi - x)) / (hi - lo))


def _joint_columns(robot, joint):
    """Indices in q and v of the four legs' `joint` (hip, thigh or calf)."""
    k = LEG_JOINTS.index(joint)
    return [robot.leg_index[foot][k] for foot in FEET]


def _feet(robot, q, v):
    """Foot positions and velocities (N, 4, 3), world frame, by pinocchio."""
    model, data = robot.model, robot.model.createData()
    pos, vel = np.zeros((len(q), 4, 3)), np.zeros((len(q), 4, 3))
    frame_ids = [robot.foot_frame_ids[foot] for foot in FEET]
    for i in range(len(q)):
        pin.forwardKinematics(model, data, q[i], v[i])
        for j, fid in enumerate(frame_ids):
            pos[i, j] = pin.updateFramePlacement(model, data, fid).translation
            vel[i, j] = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
    return pos, vel


def _joints(robot, sol):
    out = {}
    for joint in LEG_JOINTS:
        cols = _joint_columns(robot, joint)
        out[f"torque {joint}"] = float(np.max(np.abs(sol["u"][:, [c - 6 for c in cols]])
                                              / robot.tau_limit[[c - 6 for c in cols]]))
        out[f"joint speed {joint}"] = float(np.max(np.abs(sol["v"][:, cols]) / robot.v_limit[cols]))
        out[f"joint angle {joint}"] = max(_in_range(sol["q"][:, c], robot.q_lower[c], robot.q_upper[c])
                                          for c in cols)
    return out


def _contact(robot, sol, bounds, pos, vel):
    """Friction, touchdown velocity and swing clearance."""
    contact, domain, f = sol["contact"].astype(bool), sol["domain"], sol["f"]
    mu = pyramid_coefficient(bounds["friction"])
    loaded = contact & (f[..., 2] > 0.01 * robot.mass * robot.gravity)  # not the liftoff's zero
    tangential = np.maximum(np.abs(f[..., 0]), np.abs(f[..., 1]))
    friction = float(np.max(tangential[loaded] / (mu * f[..., 2][loaded]), initial=0.0))
    landing, clearance = 0.0, 0.0
    vxy, vz = bounds["touchdown_velocity_xy"], bounds["touchdown_velocity_z"]
    r = robot.foot_radius
    for d in np.unique(domain):
        idx = np.flatnonzero(domain == d)
        nxt = idx[-1] + 1 if idx[-1] + 1 < len(domain) else 0
        for j in np.flatnonzero(contact[nxt] & ~contact[idx[-1]]):  # lands at this domain's end
            v_end = vel[idx[-1], j]
            landing = max(landing, _in_range(v_end[:2], *vxy), _in_range([v_end[2]], *vz))
        need = bounds["clearance_flight"] if not contact[idx[0]].any() else bounds["clearance_stance"]
        mid = idx[len(idx) // 2]
        for j in np.flatnonzero(~contact[mid]):
            clearance = max(clearance, 1.0 - (pos[mid, j, 2] - r - need) / need)
    return {"friction": friction, "touchdown velocity": landing, "swing clearance": clearance}


def limit_reach(sol, config, robot):
    """Reach (1 = on the limit) of every family of PHYSICAL and SOLVER_BOXES.

    Parameters
    ----------
    sol : dict of gallop.storage.read_solution
    config : the study configuration the solution was solved under
    robot : gallop.robot.Robot built from it
    """
    b = config["bounds"]
    q, v = sol["q"], sol["v"]
    out = _joints(robot, sol)
    out["base height"] = _in_range(q[:, 2], *b["base_z"])
    out["base lateral"] = float(np.max(np.abs(q[:, 1])) / b["base_y"])
    out["base attitude"] = float(np.degrees(np.max(np.abs(q[:, 3:6]))) / b["base_angle_deg"])
    lo, hi = b["domain_duration"]
    durations = np.asarray(sol["durations"], float)
    out["shortest domain"] = float(1.0 - (durations.min() - lo) / lo)
    out["longest domain"] = float(durations.max() / hi)
    fore, hind, period = touchdown_lags(get_gait(sol["attrs"]["gait"]), durations)
    out["touchdown lag"] = float(max(fore, hind) / ((0.5 - b["lag_margin"]) * period))
    out.update(_contact(robot, sol, b, *_feet(robot, q, v)))
    out["acceleration box"] = float(np.max(np.abs(sol["a"])) / b["acceleration"])
    out["base rate box"] = float(np.max(np.abs(v[:, :6])) / b["base_speed"])
    return out


def binding(reach):
    """The families of `reach` (limit_reach) that bind, nearest the limit first."""
    hits = [(name, value) for name, value in reach.items() if value >= 1.0 - BIND_TOL]
    return [name for name, _ in sorted(hits, key=lambda item: -item[1])]
