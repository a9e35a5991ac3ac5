"""Left-right reflection of a solution: an FR-first gallop becomes its FL-first twin.

Reflection in the sagittal plane: y, yaw and roll change sign, left and right legs
swap, hip abduction angles, rates, accelerations and torques change sign, and the
world forces' y components change sign. The study's A1 is not exactly symmetric
(trunk COM at y = 2.2 mm), so a mirrored file is marked as such (`warm_start`,
provenance `mirrored`) and its dynamics residual is judged by `verify` like any other.

Public names: mirror_solution.
"""

import copy

import numpy as np

from gallop.gaits import get_gait, mirror_foot, twin_id
from gallop.robot import FEET


def _coordinate_map(names):
    """Permutation and signs of the 18 coordinates under reflection."""
    perm, sign = np.arange(18), np.ones(18)
    sign[[1, 3, 5]] = -1.0  # y, yaw, roll
    for i, name in enumerate(names):
        if i < 6:
            continue
        foot, joint = name[:2], name[3:]
        perm[i] = names.index(f"{mirror_foot(foot)}_{joint}")
        if joint.startswith("hip"):
            sign[i] = -1.0
    return perm, sign


def mirror_solution(sol, source):
    """Mirrored copy of a solution dict (gallop.storage.read_solution)."""
    names = list(sol["names"])
    perm, sign = _coordinate_map(names)
    out = {k: copy.deepcopy(v) for k, v in sol.items() if k != "solver"}
    for key in ("q", "v", "a"):
        out[key] = sol[key][:, perm] * sign
    out["u"] = sol["u"][:, perm[6:] - 6] * sign[6:]
    feet_perm = [FEET.index(mirror_foot(f)) for f in FEET]
    fsign = np.array([1.0, -1.0, 1.0])
    out["f"] = sol["f"][:, feet_perm] * fsign
    out["impulse"] = sol["impulse"][:, feet_perm] * fsign
    out["contact"] = sol["contact"][:, feet_perm]
    footfall = sol["footfall"][feet_perm]
    out["footfall"] = (footfall - footfall[0, 0]) % 1.0  # restart the stride at FR touchdown
    twin = get_gait(twin_id(sol["attrs"]["gait"])).id  # get_gait: a known id
    attrs = dict(sol["attrs"])
    prov = dict(attrs.get("provenance") or {})
    prov["mirrored"] = True
    prov["mirrored_from"] = source
    attrs.update(gait=twin, warm_start=f"mirror of {source}", provenance=prov)
    out["attrs"] = attrs
    out["names"], out["joint_names"] = names, names[6:]
    return out
