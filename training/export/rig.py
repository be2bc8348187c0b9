"""The rig of the bundle (rig.json): anny's bone hierarchy reduced to the joints a standing scan
bends at, four skinning weights per vertex, and a joint regressor from the skin.

Raw scans stand close to, never exactly in, the model's rest A-pose; to register one the fit
poses the model by linear blend skinning. The skin and the wrap share one triangulation, so the
wrap uses the skin's weights; each high-resolution bone vertex follows one joint rigidly (the
dominant joint of its nearest wrap vertex, the vertex it follows in the RBF warp).

Joint positions: anny places its bones from its own parameters, which a decoded body does not
have. Each joint is therefore regressed from the skin: a weighted sum of the skin vertices that
its own bones skin near it, with weights summing to 1 (so the joint moves with the body when it
is translated), fitted by ridge least squares on bodies of the training population's sampler
drawn with their own seed, and measured on bodies of another seed. Non-negative weights (a
convex combination of the skin) would bound a joint's move by the skin's own error around it,
but missed held-out joints by 3.7 mm on average and up to 31 mm: the nearest vertices that a
joint's bones skin lie mostly on one side of it. On decoded bodies the joints move about as far
as the decoded skin does (rig.json's checks: decoded_training_bodies).

Pose: per joint an axis-angle rotation (radians) in the rest pose's world axes about the joint;
a joint's rotation acts after its parent's (forward kinematics along the hierarchy), and a
translation moves the whole body. Posed x = sum_j w_j (R_j (x - J_j) + P_j), with R_j the product
of the rotations from the root down to j and P_j where j's parent's transform takes J_j.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial import cKDTree

from training.data import body_model, population
from training.data.config import PopulationConfig
from training.export.bundle_files import b64
from training.geometry.skinning import pose_transforms, rodrigues  # noqa: F401 - rodrigues: part of the rig's API

RIG_FORMAT = "tailorme-rig"
# (joint name, anny bone whose head the joint is). Parents come before children.
JOINTS = (
    ("pelvis", "root"), ("spine_lower", "spine04"), ("spine_middle", "spine02"), ("spine_upper", "spine01"),
    ("neck", "neck01"), ("head", "head"),
    ("shoulder.L", "upperarm01.L"), ("elbow.L", "lowerarm01.L"), ("wrist.L", "wrist.L"),
    ("shoulder.R", "upperarm01.R"), ("elbow.R", "lowerarm01.R"), ("wrist.R", "wrist.R"),
    ("hip.L", "upperleg01.L"), ("knee.L", "lowerleg01.L"), ("ankle.L", "foot.L"),
    ("hip.R", "upperleg01.R"), ("knee.R", "lowerleg01.R"), ("ankle.R", "foot.R"),
)


@dataclasses.dataclass(frozen=True)
class RigConfig:
    """seed: the regressor's own bodies (fit_skeletons skeletons, each worn with tissue_rounds
    soft tissues of the same draw); held_out_seed: the bodies it is measured on."""

    seed: int = 7301
    fit_skeletons: int = 64
    tissue_rounds: int = 4
    held_out_seed: int = 7302
    held_out_bodies: int = 32
    influences: int = 4
    # Per joint, at most this many skin vertices (those its bones skin, nearest the joint first).
    regressor_vertices: int = 512
    # The regressor is fitted for skins with this much independent noise per coordinate (a
    # decoded body is not an anny body): the expected error over such noise is the least-squares
    # error plus the ridge 3 B sigma^2 |w|^2 over B bodies. With a ridge chosen on clean skins and
    # 256 vertices a joint's weights reached a norm of 4.4, and 2 mm of noise moved the joints of
    # held-out bodies by 5.2 mm on average; with this one and 512 vertices, 1.3 and 2.2 mm.
    skin_noise_m: float = 0.0005
    # Held-out errors are also given with this much noise on the skin (seeded).
    held_out_noise_m: float = 0.001
    test_pose_vertices: int = 48


@dataclasses.dataclass(frozen=True)
class Reduction:
    bone_joint: np.ndarray  # (bones,) the kept joint each anny bone maps to
    parents: np.ndarray  # (J,) kept parent, -1 for the root
    joint_bones: np.ndarray  # (J,) anny bone index of each joint
    vertex_joints: np.ndarray  # (V, influences) joint ids, largest weight first
    vertex_weights: np.ndarray  # (V, influences) summing to 1
    dense: np.ndarray  # (V, J) all reduced weights (before keeping the largest)


def reduce_skinning(topology: body_model.Topology, influences: int = 4) -> Reduction:
    """Every anny bone to its nearest kept ancestor (itself if kept), its weights summed there;
    per vertex the `influences` largest, renormalized."""
    labels, parents = topology.bone_labels, topology.bone_parents
    joint_bones = np.array([labels.index(bone) for _, bone in JOINTS])
    kept = {int(b): j for j, b in enumerate(joint_bones)}
    bone_joint = np.empty(len(labels), dtype=np.int64)
    for bone in range(len(labels)):
        ancestor = bone
        while ancestor not in kept:
            ancestor = parents[ancestor]
            if ancestor < 0:
                raise ValueError(f"anny bone {labels[bone]} has no kept ancestor")
        bone_joint[bone] = kept[ancestor]
    joint_parents = np.array([-1 if parents[b] < 0 else bone_joint[parents[b]] for b in joint_bones])
    if any(p >= j for j, p in enumerate(joint_parents)):
        raise ValueError("kept joints must list parents before children")
    dense = np.zeros((topology.vertex_count, len(JOINTS)))
    np.add.at(dense, (np.arange(topology.vertex_count)[:, None], bone_joint[topology.vertex_bone_indices]),
              topology.vertex_bone_weights)
    order = np.argsort(-dense, axis=1, kind="stable")[:, :influences]
    weights = np.take_along_axis(dense, order, 1)
    weights = weights / weights.sum(1, keepdims=True)
    return Reduction(bone_joint, joint_parents, joint_bones, order, weights, dense)


def regressor_candidates(reduction: Reduction, template_skin: np.ndarray, template_joints: np.ndarray,
                         count: int) -> list[np.ndarray]:
    """Per joint, the skin vertices its own bones skin, the `count` nearest the joint."""
    out = []
    for j, joint in enumerate(template_joints):
        skinned = np.flatnonzero(reduction.dense[:, j] > 0)
        distance = np.linalg.norm(template_skin[skinned] - joint, axis=1)
        out.append(np.sort(skinned[np.argsort(distance, kind="stable")[:count]]))
    return out


def fit_joint_weights(skins: np.ndarray, joints: np.ndarray, vertices: np.ndarray, ridge: float) -> np.ndarray:
    """Weights w (n,) summing to 1 minimizing sum_b |sum_v w_v x_bv - J_b|^2 + ridge |w|^2: with
    the sum fixed at 1 the residual is sum_v w_v (x_bv - J_b), a quadratic form in w."""
    d = skins[:, vertices] - joints[:, None, :]  # (B, n, 3)
    normal = np.einsum("bnc,bmc->nm", d, d)
    normal[np.diag_indices_from(normal)] += ridge
    solved = np.linalg.solve(normal, np.ones(len(vertices)))
    return solved / solved.sum()


def regressor_errors(skins: np.ndarray, joints: np.ndarray, candidates: list[np.ndarray],
                     weights: list[np.ndarray]) -> np.ndarray:
    """(B, J) distance in meters between each regressed joint and the true one."""
    regressed = np.stack([np.einsum("n,bnc->bc", w, skins[:, v]) for v, w in zip(candidates, weights)], 1)
    return np.linalg.norm(regressed - joints, axis=2)


@dataclasses.dataclass(frozen=True)
class JointRegressor:
    vertices: list[np.ndarray]
    weights: list[np.ndarray]
    ridge: float
    held_out_mm: dict[str, object]

    def joints(self, skin: np.ndarray) -> np.ndarray:
        return np.stack([w @ skin[v] for v, w in zip(self.vertices, self.weights)])


def _bodies(sex: str, skeletons: int, seed: int, tissue_rounds: int, joint_bones: np.ndarray):
    """Skins (B, V, 3), joints (B, J, 3) and skeleton ids of the sampler's bodies: skeleton i
    with tissue (i + k) mod n for k < tissue_rounds."""
    drawn = population.sample_population(PopulationConfig(sex=sex, subjects=skeletons, seed=seed))
    ids = np.arange(skeletons)
    skeleton = np.concatenate([ids] * tissue_rounds)
    tissue = np.concatenate([(ids + k) % skeletons for k in range(tissue_rounds)])
    bodies = body_model.rest_bodies(*drawn.combine(skeleton, tissue))
    return bodies.skin_vertices, bodies.bone_heads[:, joint_bones], skeleton


def fit_regressor(sex: str, reduction: Reduction, template_skin: np.ndarray, template_joints: np.ndarray,
                  config: RigConfig) -> JointRegressor:
    skins, joints, skeleton = _bodies(sex, config.fit_skeletons, config.seed, config.tissue_rounds,
                                      reduction.joint_bones)
    candidates = regressor_candidates(reduction, template_skin, template_joints, config.regressor_vertices)
    ridge = 3 * len(skins) * config.skin_noise_m ** 2
    weights = [fit_joint_weights(skins, joints[:, j], v, ridge) for j, v in enumerate(candidates)]
    held_skins, held_joints, _ = _bodies(sex, config.held_out_bodies, config.held_out_seed, 1, reduction.joint_bones)
    errors = regressor_errors(held_skins, held_joints, candidates, weights) * 1e3
    noise = np.random.default_rng(config.held_out_seed).normal(0.0, config.held_out_noise_m, held_skins.shape)
    noisy = regressor_errors(held_skins + noise, held_joints, candidates, weights) * 1e3
    held_out = {"bodies": int(len(held_skins)), "seed": config.held_out_seed,
                "mean_mm": round(float(errors.mean()), 3), "p95_mm": round(float(np.percentile(errors, 95)), 3),
                "max_mm": round(float(errors.max()), 3),
                "max_mm_per_joint": {name: round(float(e), 3) for (name, _), e in zip(JOINTS, errors.max(0))},
                "with_skin_noise_m": config.held_out_noise_m,
                "with_skin_noise_mean_mm": round(float(noisy.mean()), 3),
                "with_skin_noise_max_mm": round(float(noisy.max()), 3),
                # How far a joint moves per meter of independent noise on every skin vertex it
                # reads, per coordinate (the weights' Euclidean norm).
                "noise_gain_per_joint": {name: round(float(np.linalg.norm(w)), 3)
                                         for (name, _), w in zip(JOINTS, weights)}}
    return JointRegressor(candidates, weights, ridge, held_out)


def blend_skin(points: np.ndarray, joints: np.ndarray, weights: np.ndarray, transforms: np.ndarray) -> np.ndarray:
    """Linear blend skinning of (N, 3) points with (N, K) joint ids and weights."""
    blended = np.einsum("nk,nkab->nab", weights, transforms[joints])
    return np.einsum("nab,nb->na", blended[:, :, :3], points) + blended[:, :, 3]


@dataclasses.dataclass(frozen=True)
class Rig:
    reduction: Reduction
    regressor: JointRegressor
    bone_joints: np.ndarray  # (P,) joint of each high-resolution bone vertex
    template_joints: np.ndarray  # (J, 3) anny's joints of the template


def build_rig(sex: str, template_skin: np.ndarray, template_wrap: np.ndarray, template_bones: np.ndarray,
              config: RigConfig = RigConfig()) -> Rig:
    """template_*: the bundle's template layers (anny's frame, where its rig is)."""
    topology = body_model.topology()
    reduction = reduce_skinning(topology, config.influences)
    phenotypes, local_changes = population.template_parameters(PopulationConfig(sex=sex))
    template_joints = body_model.rest_bodies(phenotypes, local_changes).bone_heads[0, reduction.joint_bones]
    regressor = fit_regressor(sex, reduction, template_skin, template_joints, config)
    _, nearest = cKDTree(template_wrap).query(template_bones)
    bone_joints = reduction.vertex_joints[nearest, 0]
    return Rig(reduction, regressor, bone_joints, template_joints)


TEST_ROTATIONS_DEG = {  # a scan's standing pose: arms lower and higher, elbows bent, feet apart
    "spine_lower": (2.0, 0.0, 3.0), "spine_upper": (-3.0, 2.0, 0.0), "neck": (5.0, 0.0, -4.0),
    "shoulder.L": (0.0, 18.0, 0.0), "elbow.L": (-12.0, 0.0, 4.0), "wrist.L": (0.0, 6.0, 10.0),
    "shoulder.R": (4.0, 9.0, 0.0), "elbow.R": (-8.0, 0.0, -3.0),
    "hip.L": (0.0, -6.0, 0.0), "knee.L": (5.0, 0.0, 0.0), "hip.R": (3.0, 5.0, 2.0), "ankle.R": (-4.0, 0.0, 0.0),
}
TEST_TRANSLATION_M = (0.012, -0.02, 0.031)


def test_pose_json(rig: Rig, template_skin: np.ndarray, template_wrap: np.ndarray, template_bones: np.ndarray,
                   count: int) -> dict:
    """A pose and what it does to a few vertices of each layer, computed from the float32 values
    the browser reads: the template skin at the vertices the regressor reads (and the test
    vertices), the joints regressed from it, and the posed skin, wrap and bone vertices."""
    f32 = lambda a: np.asarray(a, np.float32).astype(np.float64)
    reduction = rig.reduction
    weights32 = f32(reduction.vertex_weights)
    skin32, wrap32, bones32 = f32(template_skin), f32(template_wrap), f32(template_bones)
    reg_weights = [f32(w) for w in rig.regressor.weights]
    joints = np.stack([w @ skin32[v] for v, w in zip(rig.regressor.vertices, reg_weights)])
    rotations = np.zeros((len(JOINTS), 3))
    names = [name for name, _ in JOINTS]
    for name, degrees in TEST_ROTATIONS_DEG.items():
        rotations[names.index(name)] = np.radians(degrees)
    transforms = pose_transforms(joints, reduction.parents, rotations, np.asarray(TEST_TRANSLATION_M))
    vertex_ids = np.linspace(0, len(template_skin) - 1, count).astype(np.int64)
    bone_ids = np.linspace(0, len(template_bones) - 1, count).astype(np.int64)
    skin_ids = np.union1d(np.concatenate(rig.regressor.vertices), vertex_ids)
    skin_pose = blend_skin(skin32[vertex_ids], reduction.vertex_joints[vertex_ids], weights32[vertex_ids], transforms)
    wrap_pose = blend_skin(wrap32[vertex_ids], reduction.vertex_joints[vertex_ids], weights32[vertex_ids], transforms)
    bone_t = transforms[rig.bone_joints[bone_ids]]
    bone_pose = np.einsum("nab,nb->na", bone_t[:, :, :3], bones32[bone_ids]) + bone_t[:, :, 3]
    return {"about": "rotations (J, 3) axis-angle in radians and translation in meters; the template skin at "
                     "skin_vertices (the vertices the regressor reads and the test vertices, the rest of the skin "
                     "is not needed); joints regressed from it; vertex_ids of the skin and of the wrap (rbf.json's "
                     "template_wrap) and bone_vertex_ids of skeleton.json posed by it",
            "rotations": rotations.tolist(), "translation": list(TEST_TRANSLATION_M),
            "skin_vertices_i32_base64": b64(skin_ids, "<i4"), "skin_vertex_count": int(len(skin_ids)),
            "skin_f32_base64": b64(skin32[skin_ids], "<f4"),
            "joints_f64_base64": b64(joints, "<f8"),
            "vertex_ids": vertex_ids.tolist(), "bone_vertex_ids": bone_ids.tolist(),
            "posed_skin_f64_base64": b64(skin_pose, "<f8"), "posed_wrap_f64_base64": b64(wrap_pose, "<f8"),
            "posed_bones_f64_base64": b64(bone_pose, "<f8")}


def decoded_joint_shift_mm(regressor: JointRegressor, skins: np.ndarray, decoded: np.ndarray) -> dict:
    """How far the joints regressed from decoded skins (B, V, 3) lie from those regressed from the
    bodies they decode (B, V, 3): the part of the joints' error that the model adds."""
    shift = np.stack([np.linalg.norm(regressor.joints(d) - regressor.joints(s), axis=1)
                      for s, d in zip(skins, decoded)]) * 1e3
    return {"bodies": int(len(skins)), "mean_mm": round(float(shift.mean()), 3),
            "p95_mm": round(float(np.percentile(shift, 95)), 3), "max_mm": round(float(shift.max()), 3),
            "max_mm_per_joint": {name: round(float(e), 3) for (name, _), e in zip(JOINTS, shift.max(0))}}


def rig_json(rig: Rig, template_skin: np.ndarray, template_wrap: np.ndarray, template_bones: np.ndarray,
             config: RigConfig = RigConfig(), decoded_shift: dict | None = None) -> dict:
    """decoded_shift: decoded_joint_shift_mm over some training bodies and their decodings."""
    reduction, regressor = rig.reduction, rig.regressor
    labels = body_model.topology().bone_labels
    offsets = np.concatenate([[0], np.cumsum([len(v) for v in regressor.vertices])])
    return {
        "format": RIG_FORMAT, "units": "meters",
        "about": "anny's bones reduced to the joints a standing scan bends at: each anny bone's skinning weight "
                 "goes to its nearest kept ancestor, per vertex the 4 largest, renormalized (skin and wrap, which share "
                 "the triangulation). A joint's rest position is the regressor's weighted sum of skin vertices (its own "
                 "bones' vertices nearest it; weights sum to 1), ridge least squares on the training population's "
                 "sampler with its own seed. Pose: per joint an axis-angle rotation in radians in the rest pose's world "
                 "axes about the joint, acting after its parent's; posed x = sum_j w_j (R_j (x - J_j) + P_j). Bone "
                 "vertices of skeleton.json follow one joint rigidly: the dominant joint of their nearest wrap vertex "
                 "(training/export/rig.py)",
        "joint_count": len(JOINTS),
        "joints": [{"name": name, "bone": bone, "parent": int(parent)}
                   for (name, bone), parent in zip(JOINTS, reduction.parents)],
        "bone_joint": {label: int(j) for label, j in zip(labels, reduction.bone_joint)},
        "vertex_count": int(len(reduction.vertex_joints)), "influences": int(reduction.vertex_joints.shape[1]),
        "vertex_joints_u8_base64": b64(reduction.vertex_joints, "u1"),
        "vertex_weights_f32_base64": b64(reduction.vertex_weights, "<f4"),
        "regressor": {"about": "joint j = sum over k in offsets[j]..offsets[j+1]-1 of weights[k] * skin[vertices[k]]",
                      "entry_count": int(offsets[-1]), "offsets_i32_base64": b64(offsets, "<i4"),
                      "vertices_i32_base64": b64(np.concatenate(regressor.vertices), "<i4"),
                      "weights_f32_base64": b64(np.concatenate(regressor.weights), "<f4")},
        "bone_vertex_count": int(len(rig.bone_joints)), "bone_joints_u8_base64": b64(rig.bone_joints, "u1"),
        "config": dataclasses.asdict(config),
        "checks": {"fit_bodies": config.fit_skeletons * config.tissue_rounds, "ridge": regressor.ridge,
                   "held_out": regressor.held_out_mm,
                   **({"decoded_training_bodies": decoded_shift} if decoded_shift is not None else {})},
        "test_pose": test_pose_json(rig, template_skin, template_wrap, template_bones, config.test_pose_vertices),
    }


@dataclasses.dataclass(frozen=True)
class RigFile:
    """rig.json read back: what the browser reads, as numpy arrays."""

    names: list[str]
    parents: np.ndarray
    vertex_joints: np.ndarray
    vertex_weights: np.ndarray
    regressor_offsets: np.ndarray
    regressor_vertices: np.ndarray
    regressor_weights: np.ndarray
    bone_joints: np.ndarray

    def joints(self, skin: np.ndarray) -> np.ndarray:
        o = self.regressor_offsets
        return np.stack([self.regressor_weights[o[j]:o[j + 1]] @ skin[self.regressor_vertices[o[j]:o[j + 1]]]
                         for j in range(len(self.names))])


def read_rig_json(payload: dict) -> RigFile:
    import base64

    def array(key: str, dtype: str, container: dict = payload) -> np.ndarray:
        return np.frombuffer(base64.b64decode(container[key]), dtype=dtype)

    if payload.get("format") != RIG_FORMAT:
        raise ValueError(f"not a {RIG_FORMAT} file")
    k = payload["influences"]
    regressor = payload["regressor"]
    return RigFile([joint["name"] for joint in payload["joints"]],
                   np.array([joint["parent"] for joint in payload["joints"]]),
                   array("vertex_joints_u8_base64", "u1").reshape(-1, k).astype(np.int64),
                   array("vertex_weights_f32_base64", "<f4").reshape(-1, k).astype(np.float64),
                   array("offsets_i32_base64", "<i4", regressor).astype(np.int64),
                   array("vertices_i32_base64", "<i4", regressor).astype(np.int64),
                   array("weights_f32_base64", "<f4", regressor).astype(np.float64),
                   array("bone_joints_u8_base64", "u1").astype(np.int64))
