"""The study's Unitree A1 as a pinocchio model.

The URDF of example-robot-data is parsed with an Euler-angle base: a composite root
joint PX, PY, PZ, RZ, RY, RX, so q = [x, y, z, yaw, pitch, roll, 12 joints] and
v = dq/dt (18 entries each), base orientation R = Rz(yaw) Ry(pitch) Rx(roll).
The study's parameters (trunk inertia, hip and thigh placements, limits, the joints'
reflected rotor inertia or armature) come from the `model` and `bounds` sections of the
config and replace the URDF's.

Public names: FEET, LEG_JOINTS, Robot, build_robot, urdf_path, coordinate_names.
"""

from dataclasses import dataclass
from importlib import metadata

import numpy as np
import pinocchio as pin

from gallop.errors import ConfigError

FEET = ("FR", "FL", "RR", "RL")
LEG_JOINTS = ("hip", "thigh", "calf")
BASE_NAMES = ("base_x", "base_y", "base_z", "base_yaw", "base_pitch", "base_roll")
# The composite root joint, outermost first: (kind, axis) with kind P(rismatic) or R(evolute).
BASE_JOINTS = (("P", "X"), ("P", "Y"), ("P", "Z"), ("R", "Z"), ("R", "Y"), ("R", "X"))


@dataclass(frozen=True)
class Robot:
    """A built model and what the study needs to know about it.

    Attributes
    ----------
    model : pinocchio.Model
        nq = nv = 18.
    foot_frame_ids : dict
        Foot name -> frame id of its `*_foot` frame.
    leg_index : dict
        Foot name -> the 3 indices (in q and v) of its hip, thigh and calf joints.
    mass : float, kg
    gravity : float, m/s^2
    foot_radius : float, m
    q_lower, q_upper : (18,) arrays
        Position bounds (rad, m) of the study, base included.
    v_limit : (18,) array
        Speed bounds (m/s, rad/s).
    tau_limit : (12,) array, N m
        Torque limits in the order of q[6:].
    """

    model: pin.Model
    foot_frame_ids: dict
    leg_index: dict
    mass: float
    gravity: float
    foot_radius: float
    q_lower: np.ndarray
    q_upper: np.ndarray
    v_limit: np.ndarray
    tau_limit: np.ndarray

    @property
    def joint_names(self):
        return list(self.model.names[2:])

    def data(self):
        return self.model.createData()


def urdf_path(model_cfg):
    """Locate the URDF file inside its installed Python distribution."""
    try:
        files = metadata.files(model_cfg["urdf_package"]) or []
    except metadata.PackageNotFoundError as exc:
        raise ConfigError(f"model/urdf_package '{model_cfg['urdf_package']}' is not installed") from exc
    for f in files:
        if str(f).endswith(model_cfg["urdf_path"]):
            return str(f.locate())
    raise ConfigError(f"model/urdf_path '{model_cfg['urdf_path']}' not found in {model_cfg['urdf_package']}")


def _euler_base():
    root = pin.JointModelComposite()
    for kind, axis in BASE_JOINTS:
        root.addJoint(getattr(pin, f"JointModel{kind}{axis}")())
    return root


def _trunk_inertia(model_cfg):
    """The study's trunk plus the URDF's IMU link (fixed at the trunk origin, axes aligned)."""
    trunk = model_cfg["trunk"]
    ixx, ixy, ixz, iyy, iyz, izz = trunk["inertia"]
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    body = pin.Inertia(trunk["mass"], np.array(trunk["com"], float), inertia)
    imu = pin.Inertia(model_cfg["imu_mass"], np.zeros(3), model_cfg["imu_inertia"] * np.eye(3))
    return body + imu


def _set_placements(model, model_cfg):
    for foot in FEET:
        sx = 1.0 if foot[0] == "F" else -1.0
        sy = -1.0 if foot[1] == "R" else 1.0
        hip = model.getJointId(f"{foot}_hip_joint")
        thigh = model.getJointId(f"{foot}_thigh_joint")
        model.jointPlacements[hip].translation = np.array(
            [sx * model_cfg["hip_x"], sy * model_cfg["hip_y"], 0.0])
        model.jointPlacements[thigh].translation = np.array(
            [0.0, sy * model_cfg["thigh_offset_y"], 0.0])


def coordinate_names(model):
    """Names of the 18 coordinates: base_x .. base_roll, then the URDF joint names."""
    return list(BASE_NAMES) + list(model.names[2:])


def _limits(model, leg_index, model_cfg, bounds):
    deg = np.pi / 180.0
    q_lo = np.full(18, -np.inf)
    q_hi = np.full(18, np.inf)
    q_lo[1], q_hi[1] = -bounds["base_y"], bounds["base_y"]
    q_lo[2], q_hi[2] = bounds["base_z"]
    q_lo[3:6], q_hi[3:6] = -bounds["base_angle_deg"] * deg, bounds["base_angle_deg"] * deg
    v_lim = np.full(18, bounds["base_speed"])
    tau = np.zeros(12)
    for foot, idx in leg_index.items():
        for name, i in zip(LEG_JOINTS, idx):
            q_lo[i], q_hi[i] = np.array(bounds[f"{name}_deg"]) * deg
            v_lim[i] = model_cfg["speed_limit"][name]
            tau[i - 6] = model_cfg["torque_limit"][name]
    return q_lo, q_hi, v_lim, tau


def _armature(leg_index, model_cfg):
    """(18,) reflected rotor inertias (kg m^2): zero on the base; files written before
    `model.armature` existed carry no such key and mean a rigid model."""
    armature = np.zeros(18)
    per_joint = model_cfg.get("armature", dict.fromkeys(LEG_JOINTS, 0.0))
    for idx in leg_index.values():
        for name, i in zip(LEG_JOINTS, idx):
            armature[i] = per_joint[name]
    return armature


def build_robot(config):
    """Build the study's A1 from the URDF and `config['model']`, `config['bounds']`.

    Returns
    -------
    Robot
    """
    model_cfg, bounds = config["model"], config["bounds"]
    model = pin.buildModelFromUrdf(urdf_path(model_cfg), _euler_base())
    model.inertias[1] = _trunk_inertia(model_cfg)
    _set_placements(model, model_cfg)
    model.gravity.linear = np.array([0.0, 0.0, -model_cfg["gravity"]])
    leg_index, frame_ids = {}, {}
    for foot in FEET:
        leg_index[foot] = tuple(model.idx_qs[model.getJointId(f"{foot}_{j}_joint")] for j in LEG_JOINTS)
        frame = model_cfg["foot_frames"][foot]
        if not model.existFrame(frame):
            raise ConfigError(f"model/foot_frames/{foot}: frame '{frame}' not in the URDF")
        frame_ids[foot] = model.getFrameId(frame)
    q_lo, q_hi, v_lim, tau = _limits(model, leg_index, model_cfg, bounds)
    model.lowerPositionLimit, model.upperPositionLimit = np.maximum(q_lo, -1e3), np.minimum(q_hi, 1e3)
    model.velocityLimit = v_lim.copy()
    model.effortLimit = np.concatenate([np.zeros(6), tau])
    model.armature = _armature(leg_index, model_cfg)
    return Robot(model=model, foot_frame_ids=frame_ids, leg_index=leg_index,
                 mass=float(pin.computeTotalMass(model)), gravity=model_cfg["gravity"],
                 foot_radius=model_cfg["foot_radius"], q_lower=q_lo, q_upper=q_hi,
                 v_limit=v_lim, tau_limit=tau)
