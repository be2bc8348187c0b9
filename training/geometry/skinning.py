"""Forward kinematics of a joint hierarchy (src/geometry/skinning.ts's convention): each joint's
rotation an axis-angle vector in the rest pose's world axes, about the joint, acting after its
parent's; joint j takes a rest point x to R_j (x - J_j) + P_j. Shared by the rig's export (its
test pose) and the raw-scan benchmark's posing."""
from __future__ import annotations

import numpy as np


def rodrigues(axis_angle: np.ndarray) -> np.ndarray:
    """(J, 3) axis-angle vectors (radians) to (J, 3, 3) rotation matrices."""
    angle = np.linalg.norm(axis_angle, axis=1)
    out = np.tile(np.eye(3), (len(axis_angle), 1, 1))
    for j in np.flatnonzero(angle > 0):
        k = axis_angle[j] / angle[j]
        cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        out[j] = np.eye(3) + np.sin(angle[j]) * cross + (1 - np.cos(angle[j])) * cross @ cross
    return out


def pose_transforms(rest_joints: np.ndarray, parents: np.ndarray, rotations: np.ndarray,
                    translation: np.ndarray) -> np.ndarray:
    """(J, 3, 4) per joint [R | t] taking a rest point x to R x + t (the module's convention)."""
    local = rodrigues(rotations)
    out = np.zeros((len(parents), 3, 4))
    for j, parent in enumerate(parents):
        if parent < 0:
            world, posed_joint = local[j], rest_joints[j] + translation
        else:
            world = out[parent, :, :3] @ local[j]
            posed_joint = out[parent, :, :3] @ rest_joints[j] + out[parent, :, 3]
        out[j, :, :3] = world
        out[j, :, 3] = posed_joint - world @ rest_joints[j]
    return out
