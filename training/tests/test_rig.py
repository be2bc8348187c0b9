"""The bundle's rig (training/export/rig.py): the reduction of anny's bones, the joint regressor
on held-out bodies, the skinning convention, and the committed rig.json read back."""
from __future__ import annotations

import base64
import json
from pathlib import Path

import numpy as np
import pytest

from training.data import body_model, population
from training.data.config import PopulationConfig
from training.export import rig

BUNDLE = Path(__file__).resolve().parents[2] / "public" / "models"
# A small regressor (16 skeletons, each in 3 soft tissues) measured on 8 bodies of another seed:
# mean error 0.64 mm, largest 2.57 mm (female; male 0.77 and 2.74 mm), 1.13 mm on average with
# 1 mm of noise on the skin. The export's (64 skeletons, 4 tissues) is in rig.json's checks.
SMALL = rig.RigConfig(fit_skeletons=16, tissue_rounds=3, held_out_bodies=8)
SMALL_MEAN_MM, SMALL_MAX_MM, SMALL_NOISY_MEAN_MM = 1.0, 4.0, 1.6


@pytest.fixture(scope="module")
def reduction():
    return rig.reduce_skinning(body_model.topology())


@pytest.fixture(scope="module")
def template():
    phenotypes, local_changes = population.template_parameters(PopulationConfig(sex="female"))
    return body_model.rest_bodies(phenotypes, local_changes)


def test_every_bone_goes_to_its_nearest_kept_ancestor(reduction):
    topology = body_model.topology()
    labels, parents = topology.bone_labels, topology.bone_parents
    kept = set(reduction.joint_bones.tolist())
    for bone, joint in enumerate(reduction.bone_joint):
        ancestor = bone
        while ancestor not in kept:
            ancestor = parents[ancestor]
        assert ancestor == reduction.joint_bones[joint], labels[bone]
    assert labels[reduction.joint_bones[reduction.bone_joint[labels.index("finger2-3.L")]]] == "wrist.L"
    assert labels[reduction.joint_bones[reduction.bone_joint[labels.index("clavicle.R")]]] == "spine01"
    assert reduction.parents[0] == -1 and all(0 <= p < j for j, p in enumerate(reduction.parents) if j)


def test_the_reduced_weights_sum_to_one_over_four_joints(reduction):
    topology = body_model.topology()
    np.testing.assert_allclose(reduction.dense.sum(1), topology.vertex_bone_weights.sum(1), atol=1e-12)
    assert reduction.vertex_weights.shape == (topology.vertex_count, 4)
    np.testing.assert_allclose(reduction.vertex_weights.sum(1), 1.0, atol=1e-12)
    assert (reduction.vertex_weights >= 0).all() and (np.diff(reduction.vertex_weights, axis=1) <= 0).all()
    # The four kept are the four largest: what is dropped is at most the fourth.
    dropped = reduction.dense.sum(1) - np.take_along_axis(reduction.dense, reduction.vertex_joints, 1).sum(1)
    assert dropped.max() < 0.05


def test_the_regressor_finds_the_joints_of_held_out_bodies(reduction, template):
    joints = template.bone_heads[0, reduction.joint_bones]
    regressor = rig.fit_regressor("female", reduction, template.skin_vertices[0], joints, SMALL)
    held_out = regressor.held_out_mm
    assert held_out["bodies"] == 8 and held_out["seed"] != SMALL.seed
    assert held_out["mean_mm"] < SMALL_MEAN_MM and held_out["max_mm"] < SMALL_MAX_MM, held_out
    assert held_out["with_skin_noise_mean_mm"] < SMALL_NOISY_MEAN_MM, held_out
    for vertices, weights in zip(regressor.vertices, regressor.weights):
        assert len(vertices) <= SMALL.regressor_vertices
        assert abs(weights.sum() - 1.0) < 1e-9  # so a moved body moves its joints alike
    skin = template.skin_vertices[0]
    np.testing.assert_allclose(regressor.joints(skin + [0.3, -0.1, 0.9]), regressor.joints(skin) + [0.3, -0.1, 0.9],
                               atol=1e-9)
    # The joint shift between bodies and their decodings: none for the same skin, the skin's
    # own move where it moves as a whole, more where one joint's vertices move alone.
    assert rig.decoded_joint_shift_mm(regressor, skin[None], skin[None])["max_mm"] == 0.0
    moved = rig.decoded_joint_shift_mm(regressor, skin[None], skin[None] + [0.0, 0.0, 0.002])
    assert moved["mean_mm"] == pytest.approx(2.0, abs=1e-6) and moved["max_mm"] == pytest.approx(2.0, abs=1e-6)
    knee = [name for name, _ in rig.JOINTS].index("knee.L")
    bent = skin.copy()
    bent[regressor.vertices[knee]] += [0.0, -0.01, 0.0]
    shift = rig.decoded_joint_shift_mm(regressor, skin[None], bent[None])
    assert shift["max_mm_per_joint"]["knee.L"] == pytest.approx(10.0, abs=1e-6)
    assert shift["max_mm_per_joint"]["wrist.R"] == 0.0


def test_forward_kinematics_follows_the_hierarchy(reduction, template):
    joints = template.bone_heads[0, reduction.joint_bones]
    rest = rig.pose_transforms(joints, reduction.parents, np.zeros((len(joints), 3)), np.zeros(3))
    np.testing.assert_allclose(rest[:, :, :3], np.tile(np.eye(3), (len(joints), 1, 1)), atol=1e-15)
    np.testing.assert_allclose(rest[:, :, 3], 0.0, atol=1e-15)
    names = [name for name, _ in rig.JOINTS]
    rotations = np.zeros((len(joints), 3))
    rotations[names.index("shoulder.L"), 1] = np.radians(20)
    posed = rig.pose_transforms(joints, reduction.parents, rotations, np.zeros(3))
    elbow, wrist = names.index("elbow.L"), names.index("wrist.L")
    # The elbow turns about the shoulder by the shoulder's rotation; the wrist goes with it.
    shoulder = joints[names.index("shoulder.L")]
    turned = rig.rodrigues(rotations[names.index("shoulder.L")][None])[0]
    for j in (elbow, wrist):
        np.testing.assert_allclose(posed[j, :, :3] @ joints[j] + posed[j, :, 3],
                                   turned @ (joints[j] - shoulder) + shoulder, atol=1e-12)
    np.testing.assert_allclose(posed[names.index("shoulder.R")], rest[names.index("shoulder.R")], atol=1e-15)


def _array(container: dict, key: str, dtype: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(container[key]), dtype=dtype).astype(np.float64)


@pytest.mark.parametrize("sex", ["female", "male"])
def test_the_bundle_rig_reads_back_and_its_test_pose_is_reproduced(sex):
    path = BUNDLE / sex / "rig.json"
    if not path.exists():
        pytest.skip(f"{path} not exported")
    payload = json.loads(path.read_text())
    model_json = json.loads((BUNDLE / sex / "model.json").read_text())
    manifest = json.loads((BUNDLE / "manifest.json").read_text())
    assert model_json["files"]["rig"] == "rig.json" and f"{sex}/rig.json" in manifest["files"]
    read = rig.read_rig_json(payload)
    topology = body_model.topology()
    assert read.names == [name for name, _ in rig.JOINTS]
    assert read.vertex_joints.shape == (topology.vertex_count, 4)
    np.testing.assert_allclose(read.vertex_weights.sum(1), 1.0, atol=1e-6)
    np.testing.assert_array_equal(read.vertex_joints, rig.reduce_skinning(topology).vertex_joints)
    o = read.regressor_offsets
    np.testing.assert_allclose([read.regressor_weights[o[j]:o[j + 1]].sum() for j in range(len(o) - 1)], 1.0, atol=1e-5)
    skeleton = json.loads((BUNDLE / sex / "skeleton.json").read_text())
    assert len(read.bone_joints) == skeleton["vertex_count"]
    assert payload["checks"]["held_out"]["mean_mm"] < 1.0, payload["checks"]
    assert payload["checks"]["decoded_training_bodies"]["bodies"] == 32

    pose = payload["test_pose"]
    ids = np.frombuffer(base64.b64decode(pose["skin_vertices_i32_base64"]), "<i4")
    skin = np.zeros((topology.vertex_count, 3))
    skin[ids] = _array(pose, "skin_f32_base64", "<f4").reshape(-1, 3)
    joints = read.joints(skin)
    np.testing.assert_allclose(joints, _array(pose, "joints_f64_base64", "<f8").reshape(-1, 3), atol=1e-12)
    transforms = rig.pose_transforms(joints, read.parents, np.asarray(pose["rotations"]), np.asarray(pose["translation"]))
    v = np.asarray(pose["vertex_ids"])
    wrap = _array(json.loads((BUNDLE / sex / "rbf.json").read_text()), "template_wrap_f32_base64", "<f4").reshape(-1, 3)
    for rest, key in ((skin, "posed_skin_f64_base64"), (wrap, "posed_wrap_f64_base64")):
        np.testing.assert_allclose(rig.blend_skin(rest[v], read.vertex_joints[v], read.vertex_weights[v], transforms),
                                   _array(pose, key, "<f8").reshape(-1, 3), atol=1e-12)
    bones = _array(skeleton, "vertices_f32_base64", "<f4").reshape(-1, 3)[pose["bone_vertex_ids"]]
    t = transforms[read.bone_joints[pose["bone_vertex_ids"]]]
    np.testing.assert_allclose(np.einsum("nab,nb->na", t[:, :, :3], bones) + t[:, :, 3],
                               _array(pose, "posed_bones_f64_base64", "<f8").reshape(-1, 3), atol=1e-12)
