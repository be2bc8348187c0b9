"""The procedural skeleton: builds for both sexes, complete, inside the skin, symmetric, closed."""
from __future__ import annotations

import functools

import numpy as np
import pytest

from training.anatomy import bone_shapes as bs
from training.anatomy.skeleton import Skeleton, build_skeleton
from training.data import body_model

SEXES = ("female", "male")
REQUIRED = (["skull", "mandible", "manubrium", "sternum_body", "xiphoid_process", "sacrum", "coccyx",
             "pubic_symphysis"]
            + [f"vertebra_{r}{i}" for r, n in (("C", 7), ("T", 12), ("L", 5)) for i in range(1, n + 1)]
            + [f"{b}_{s}" for s in "LR" for b in (
                "clavicle", "scapula", "humerus", "radius", "ulna", "carpals", "hip_bone", "femur", "patella",
                "tibia", "fibula", "talus", "calcaneus", "navicular", "cuboid", "cuneiforms", "costal_cartilage")]
            + [f"rib_{s}{k}" for s in "LR" for k in range(1, 13)]
            + [f"metacarpal_{s}{d}" for s in "LR" for d in range(1, 6)]
            + [f"metatarsal_{s}{d}" for s in "LR" for d in range(1, 6)]
            + [f"phalanx_hand_{s}{d}_{k}" for s in "LR" for d in range(1, 6) for k in range(1, 3 + (d > 1))]
            + [f"phalanx_foot_{s}{d}_{k}" for s in "LR" for d in range(1, 6) for k in range(1, 3 + (d > 1))])


@functools.lru_cache(maxsize=None)
def template(sex: str):
    topo = body_model.topology()
    p = np.array([[body_model.SEX_TO_GENDER[sex], 0.5, 0.5, 0.5, 0.5, 0.5]])
    rest = body_model.rest_bodies(p, np.zeros((1, len(topo.local_change_labels))))
    return rest.skin_vertices[0], topo.faces, rest.bone_heads[0], topo.bone_labels, topo.bone_parents


@functools.lru_cache(maxsize=None)
def skeleton(sex: str) -> tuple[Skeleton, None]:
    skin, faces, heads, labels, parents = template(sex)
    return build_skeleton(skin, faces, heads, labels, parents, sex), None


@pytest.mark.parametrize("sex", SEXES)
def test_builds_with_valid_arrays(sex):
    sk, _ = skeleton(sex)
    assert 20_000 <= len(sk.vertices) <= 80_000
    assert sk.vertices.dtype == np.float64 and sk.faces.dtype == np.int64
    assert sk.faces.min() >= 0 and sk.faces.max() < len(sk.vertices)
    assert np.all(np.isfinite(sk.vertices))
    assert len(sk.part_of_face) == len(sk.faces) and sk.part_of_face.max() < len(sk.part_names)
    assert len(sk.bone_of_vertex) == len(sk.vertices)
    assert sk.bone_of_vertex.min() >= 0 and sk.bone_of_vertex.max() < len(template(sex)[3])
    assert len(set(sk.part_names)) == len(sk.part_names)


@pytest.mark.parametrize("sex", SEXES)
def test_all_parts_present(sex):
    names = set(skeleton(sex)[0].part_names)
    missing = [n for n in REQUIRED if n not in names]
    assert not missing, missing
    assert np.array_equal(np.unique(skeleton(sex)[0].part_of_face), np.arange(len(names)))


@pytest.mark.parametrize("sex", SEXES)
def test_inside_skin_by_4mm(sex):
    sk, _ = skeleton(sex)
    skin, faces = template(sex)[:2]
    q = bs.SkinQuery(skin, faces)
    depth = q.signed_depth(sk.vertices, exact_within=0.006)
    assert depth.min() >= 0.004, depth.min()
    # independent check of inside-ness: generalized winding number on a subsample
    pts = sk.vertices[np.random.default_rng(0).choice(len(sk.vertices), 150, replace=False)]
    tri = skin[faces]
    for p in pts:
        a = tri - p
        n = np.linalg.norm(a, axis=2)
        det = np.einsum("ij,ij->i", a[:, 0], np.cross(a[:, 1], a[:, 2]))
        den = (n[:, 0] * n[:, 1] * n[:, 2] + np.einsum("ij,ij->i", a[:, 0], a[:, 1]) * n[:, 2]
               + np.einsum("ij,ij->i", a[:, 1], a[:, 2]) * n[:, 0] + np.einsum("ij,ij->i", a[:, 2], a[:, 0]) * n[:, 1])
        assert np.arctan2(det, den).sum() / (2 * np.pi) > 0.5


@pytest.mark.parametrize("sex", SEXES)
def test_mirror_symmetric(sex):
    from scipy.spatial import cKDTree
    v = skeleton(sex)[0].vertices
    d, _ = cKDTree(v).query(v * [-1, 1, 1])
    assert d.max() < 1e-6


@pytest.mark.parametrize("sex", SEXES)
def test_parts_closed_and_outward(sex):
    sk, _ = skeleton(sex)
    for k, name in enumerate(sk.part_names):
        f = sk.faces[sk.part_of_face == k]
        edges = np.sort(np.stack([f, np.roll(f, -1, 1)], -1).reshape(-1, 2), 1)
        _, counts = np.unique(edges, axis=0, return_counts=True)
        assert np.all(counts % 2 == 0), name  # closed: each edge shared by an even number of faces
        assert bs.signed_volume(sk.vertices, f) > 0, name


def test_sex_differences():
    fem, mal = skeleton("female")[0], skeleton("male")[0]

    def extent(sk, name):
        v = sk.vertices[np.unique(sk.faces[sk.part_of_face == sk.part_names.index(name)])]
        return np.ptp(v, 0)
    # relative to stature, the female pelvis (sacrum) is wider, the male ribcage larger
    hf, hm = np.ptp(template("female")[0][:, 2]), np.ptp(template("male")[0][:, 2])
    assert extent(fem, "sacrum")[0] / hf > extent(mal, "sacrum")[0] / hm
    assert extent(mal, "rib_L7")[0] > extent(fem, "rib_L7")[0]
