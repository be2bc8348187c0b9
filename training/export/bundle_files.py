"""The JSON files of the bundle besides the ONNX graphs (the asset contract in docs/notes/record.md).

Arrays travel as little-endian base64 (``*_f32_base64``, ``*_f64_base64``, ``*_i32_base64``,
``*_u8_base64``) so that one ``fetch`` + ``atob`` gives a typed array without parsing numbers.
"""
from __future__ import annotations

import base64

import numpy as np
from scipy.spatial import cKDTree

from training.export.rbf import RbfSystem


def b64(array: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def mirror_pairs(template_skin: np.ndarray, tolerance_m: float = 2e-3) -> np.ndarray:
    """(P, 2) vertex pairs (i < j) that are each other's x-mirror on the symmetric template."""
    _, partner = cKDTree(template_skin).query(template_skin * np.array([-1.0, 1.0, 1.0]))
    distance = np.linalg.norm(template_skin[partner] * np.array([-1.0, 1.0, 1.0]) - template_skin, axis=1)
    ids = np.arange(len(template_skin))
    keep = (partner[partner] == ids) & (ids < partner) & (distance < tolerance_m)
    return np.stack([ids[keep], partner[keep]], 1)


def topology_json(faces: np.ndarray, e_mask: np.ndarray, template_skin: np.ndarray) -> dict:
    pairs = mirror_pairs(template_skin)
    return {"vertex_count": int(len(e_mask)), "face_count": int(len(faces)),
            "faces_i32_base64": b64(faces, "<i4"), "e_mask_u8_base64": b64(e_mask, "u1"),
            "decoded_wrap_vertices_i32_base64": b64(np.flatnonzero(~e_mask), "<i4"),
            "decoded_wrap_vertex_count": int((~e_mask).sum()),
            "mirror_pair_count": int(len(pairs)), "mirror_pairs_i32_base64": b64(pairs, "<i4")}


def skeleton_json(vertices: np.ndarray, faces: np.ndarray) -> dict:
    """The template's high-res bones; faces as uint16 when the ids fit (half the download)."""
    faces_key, dtype = ("faces_u16_base64", "<u2") if len(vertices) <= 65536 else ("faces_i32_base64", "<i4")
    return {"units": "meters", "pose": "template", "vertex_count": int(len(vertices)),
            "face_count": int(len(faces)), "vertices_f32_base64": b64(vertices, "<f4"),
            faces_key: b64(faces, dtype)}


def rbf_json(system: RbfSystem, template_wrap: np.ndarray, test_wrap: np.ndarray, bones: np.ndarray,
             test_count: int = 100) -> dict:
    """The warp's factors, plus the whole template wrap it was built on: the browser carries
    the wrap's own vertices through the warp too, and moves each bone by what the warp misses
    at the wrap vertices nearest to it (src/geometry/boneEmbedding.ts)."""
    ids = np.linspace(0, len(bones) - 1, test_count).astype(np.int64)
    f32 = lambda a: np.asarray(a, np.float32).astype(np.float64)  # what the browser reads
    expected = system.warp(f32(bones[ids]), f32(test_wrap))
    return {"kernel": "r^3 with linear polynomial [1, x, y, z]", "units": "meters",
            "center_count": int(len(system.center_ids)), "system_size": int(len(system.lu)),
            "centers_i32_base64": b64(system.center_ids, "<i4"),
            "template_centers_f32_base64": b64(system.centers, "<f4"),
            "wrap_vertex_count": int(len(template_wrap)), "template_wrap_f32_base64": b64(template_wrap, "<f4"),
            "lu_f64_base64": b64(system.lu, "<f8"), "pivots_i32_base64": b64(system.pivots, "<i4"),
            "note": "LU as scipy.linalg.lu_factor (row-major, unit lower L below the diagonal); "
                    "pivots 0-based, row i swapped with row pivots[i] for i = 0..n-1; float64 "
                    "because the r^3 system's condition number is ~1e6",
            "test": {"wrap_f32_base64": b64(test_wrap, "<f4"), "bone_indices": ids.tolist(),
                     "expected_f32_base64": b64(expected, "<f4")}}


def code_correlation_json(codes: np.ndarray) -> dict:
    """The training codes' correlation matrix (D, D), as its lower triangle row by row.

    Why: the latents are far from independent (within the soft-tissue group, correlations
    reach 0.99, e.g. the waist and abdomen inputs), so a random body drawn latent by latent at
    1 sigma lies about nine times farther out, in the codes' Mahalanobis norm, than a training
    body, where the two decoders disagree and the skeleton wrap pierces the skin by centimetres.
    Drawn from N(mean, (k sigma) R (k sigma)) instead, every latent still spreads by k sigma.
    """
    correlation = np.corrcoef(np.asarray(codes, dtype=np.float64), rowvar=False)
    rows, cols = np.tril_indices(len(correlation))
    return {"about": "correlation of the training codes (the latents' mean and sigma are in 'latents'); "
                     "lower triangle row by row: entry (i, j), j <= i, at i (i + 1) / 2 + j",
            "size": int(len(correlation)), "lower_f32_base64": b64(correlation[rows, cols], "<f4")}
