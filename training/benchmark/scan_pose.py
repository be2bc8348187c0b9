"""Posing a benchmark body as a scanner sees it: a little away from the model's rest A-pose, by
linear blend skinning over the bundle's rig (public/models/<sex>/rig.json, written by
training/export/rig.py, read here without importing export, a sibling layer).

Convention, the one of src/geometry/skinning.ts: a joint's rotation is an axis-angle vector in
radians in the rest pose's world axes, about the joint, acting after its parent's. Joint j gets
x -> R_j (x - J_j) + P_j, with R_j the product of the rotations from the root down to j and P_j
where j's parent's transform takes J_j (the root's: J_0 plus the pose's translation); a vertex
blends its joints' [R | t] by its weights. The rest joints J are the rig's regressor applied to
the body's own rest skin.

The pose (ScanPoseConfig): each shoulder turned so that its arm hangs 5-25 degrees higher or
lower than at rest, each elbow bent 0-15 degrees forward, each hip turned out 0-8 degrees (the
feet wider), and a few degrees at the spine and neck, all within what a person standing in a
scanner does. The translation stands the posed body back on z = 0.
"""
from __future__ import annotations

import base64
import dataclasses
import json
from pathlib import Path

import numpy as np

from training.geometry.skinning import pose_transforms

RIG_FORMAT = "tailorme-rig"


@dataclasses.dataclass(frozen=True)
class ScanPoseConfig:
    shoulder_degrees: tuple[float, float] = (5.0, 25.0)
    elbow_degrees: tuple[float, float] = (0.0, 15.0)
    hip_degrees: tuple[float, float] = (0.0, 8.0)
    # Per axis, uniform within +- this.
    spine_degrees: float = 3.0
    neck_degrees: float = 5.0


@dataclasses.dataclass(frozen=True)
class BundleRig:
    """What posing needs of rig.json, as numpy arrays."""

    names: tuple[str, ...]
    parents: np.ndarray  # (J,)
    vertex_joints: np.ndarray  # (V, K)
    vertex_weights: np.ndarray  # (V, K)
    regressor_offsets: np.ndarray
    regressor_vertices: np.ndarray
    regressor_weights: np.ndarray

    def joint(self, name: str) -> int:
        return self.names.index(name)

    def joints(self, skin: np.ndarray) -> np.ndarray:
        """(J, 3) rest joints of a skin (V, 3) by the regressor."""
        o = self.regressor_offsets
        return np.stack([self.regressor_weights[o[j]:o[j + 1]] @ skin[self.regressor_vertices[o[j]:o[j + 1]]]
                         for j in range(len(self.names))])

    def dominant_joints(self) -> np.ndarray:
        """(V,) each vertex's joint of largest weight."""
        return self.vertex_joints[np.arange(len(self.vertex_joints)), np.argmax(self.vertex_weights, 1)]


def read_bundle_rig(path: Path) -> BundleRig:
    payload = json.loads(Path(path).read_text())
    if payload.get("format") != RIG_FORMAT:
        raise ValueError(f"{path} is not a {RIG_FORMAT} file")

    def array(key: str, dtype: str, container: dict = payload) -> np.ndarray:
        return np.frombuffer(base64.b64decode(container[key]), dtype=dtype)

    k = int(payload["influences"])
    regressor = payload["regressor"]
    return BundleRig(tuple(joint["name"] for joint in payload["joints"]),
                     np.array([joint["parent"] for joint in payload["joints"]], dtype=np.int64),
                     array("vertex_joints_u8_base64", "u1").reshape(-1, k).astype(np.int64),
                     array("vertex_weights_f32_base64", "<f4").reshape(-1, k).astype(np.float64),
                     array("offsets_i32_base64", "<i4", regressor).astype(np.int64),
                     array("vertices_i32_base64", "<i4", regressor).astype(np.int64),
                     array("weights_f32_base64", "<f4", regressor).astype(np.float64))


def joint_transforms(parents: np.ndarray, rest_joints: np.ndarray, rotations: np.ndarray,
                     translation: np.ndarray) -> np.ndarray:
    """(J, 3, 4) per joint [R | t], rest x -> R x + t (training/geometry/skinning.py)."""
    return pose_transforms(rest_joints, parents, np.asarray(rotations, dtype=np.float64).reshape(-1, 3), translation)


def blend(rig: BundleRig, transforms: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """Linear blend skinning of a skin or wrap (V, 3) in the rig's triangulation; the blended
    transform is divided by the weights' sum, as skinning.ts does."""
    weights = rig.vertex_weights / rig.vertex_weights.sum(1, keepdims=True)
    blended = np.einsum("vk,vkab->vab", weights, transforms[rig.vertex_joints])
    return np.einsum("vab,vb->va", blended[:, :, :3], rest) + blended[:, :, 3]


@dataclasses.dataclass(frozen=True)
class ScanPose:
    rotations: np.ndarray  # (J, 3) axis-angle, radians
    translation: np.ndarray  # (3,) meters
    degrees: dict  # what was drawn, for the record

    def record(self, rig: BundleRig) -> dict:
        return {"joint_names": list(rig.names), "rotations": [float(v) for v in self.rotations.ravel()],
                "translation": [float(v) for v in self.translation], "drawn_degrees": self.degrees}


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def draw_pose(rig: BundleRig, rest_joints: np.ndarray, rng: np.random.Generator,
              config: ScanPoseConfig = ScanPoseConfig()) -> tuple[np.ndarray, dict]:
    """(J, 3) rotations and what was drawn (degrees). Model frame: +x the body's left, -y its front, z up.

    Turning about +y moves a point below the joint towards -x: the left arm (at +x) rises and the
    left leg's foot moves out under a turn about -y, the right side's under +y."""
    rotations = np.zeros((len(rig.names), 3))
    drawn: dict[str, float] = {}
    front = np.array([0.0, -1.0, 0.0])
    for side, outward in (("L", -1.0), ("R", 1.0)):
        # Arms: higher (positive) or lower (negative), by 5-25 degrees.
        raise_deg = rng.uniform(*config.shoulder_degrees) * (1.0 if rng.random() < 0.5 else -1.0)
        rotations[rig.joint(f"shoulder.{side}")] = np.radians(raise_deg) * np.array([0.0, outward, 0.0])
        # Elbows: the forearm turned towards the front about the axis across it.
        elbow, wrist = rest_joints[rig.joint(f"elbow.{side}")], rest_joints[rig.joint(f"wrist.{side}")]
        bend = rng.uniform(*config.elbow_degrees)
        rotations[rig.joint(f"elbow.{side}")] = np.radians(bend) * _unit(np.cross(_unit(wrist - elbow), front))
        # Hips: the feet wider.
        spread = rng.uniform(*config.hip_degrees)
        rotations[rig.joint(f"hip.{side}")] = np.radians(spread) * np.array([0.0, outward, 0.0])
        drawn[f"arm_raise.{side}"] = float(raise_deg)
        drawn[f"elbow_bend.{side}"] = float(bend)
        drawn[f"hip_spread.{side}"] = float(spread)
    for name in ("spine_lower", "spine_middle", "spine_upper"):
        rotations[rig.joint(name)] = np.radians(rng.uniform(-config.spine_degrees, config.spine_degrees, 3))
    rotations[rig.joint("neck")] = np.radians(rng.uniform(-config.neck_degrees, config.neck_degrees, 3))
    return rotations, drawn


def pose_body(rig: BundleRig, rest_skin: np.ndarray, rng: np.random.Generator,
              config: ScanPoseConfig = ScanPoseConfig()) -> tuple[np.ndarray, ScanPose]:
    """The posed skin (V, 3), standing on z = 0, and its pose."""
    rest_joints = rig.joints(rest_skin)
    rotations, drawn = draw_pose(rig, rest_joints, rng, config)
    posed = blend(rig, joint_transforms(rig.parents, rest_joints, rotations, np.zeros(3)), rest_skin)
    translation = np.array([0.0, 0.0, -posed[:, 2].min()])
    return posed + translation, ScanPose(rotations, translation, drawn)


def apply_pose(rig: BundleRig, rest_skin: np.ndarray, rotations: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """A rest skin posed by a recorded pose (rotations 3J, translation 3)."""
    return blend(rig, joint_transforms(rig.parents, rig.joints(rest_skin), rotations, np.asarray(translation)), rest_skin)
