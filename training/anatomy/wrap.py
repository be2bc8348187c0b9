"""The skeleton wrap: the skin's triangulation shrink-wrapped onto the bones (paper Fig. 3).

Built once per sex on the template reference body. Every skin vertex moves inward along its
(smoothed) normal by a tissue depth: its distance to the nearest bone minus a small margin, so
the wrap hugs the bones without entering them (the ball of that radius around the skin vertex
holds no bone). Where the nearest bone is far (the abdomen between ribcage and pelvis, the
flanks, the neck), the depth is not followed down to the spine: it is bridged by harmonic
interpolation from the surrounding depths, which spans the abdomen like a sheet between
ribcage and pelvis. Depth is then smoothed, limited so that the wrap stays a bone margin off
the bones and a minimum tissue under the skin, and the wrap is relaxed with a few Laplacian
steps of its positions.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from training.config import WrapConfig
from training.geometry import operators


def build_wrap(skin: np.ndarray, faces: np.ndarray, bone_points: np.ndarray,
               config: WrapConfig = WrapConfig()) -> np.ndarray:
    """Wrap vertices (V, 3) for a skin (V, 3) around bones given as a dense point sample
    (P, 3) of their surfaces (mesh vertices of the high-resolution skeleton)."""
    laplacian = operators.uniform_laplacian(faces, len(skin))
    normals = _smooth_normals(operators.vertex_normals(skin, faces), laplacian, 5)
    bone_distance, _ = cKDTree(bone_points).query(skin)
    reachable = bone_distance - config.bone_margin_m
    depth = reachable.copy()
    bridged = bone_distance > config.bridge_distance_m
    depth[bridged] = _harmonic_fill(laplacian, depth, bridged)
    for _ in range(config.smoothing_iterations):
        depth = depth - 0.5 * (laplacian @ depth)
        depth = np.minimum(depth, reachable)
    depth = np.maximum(depth, config.min_tissue_m)
    return skin - depth[:, None] * normals


def _smooth_normals(normals: np.ndarray, laplacian: sp.csr_matrix, steps: int) -> np.ndarray:
    for _ in range(steps):
        normals = normals - 0.5 * (laplacian @ normals)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals


def _harmonic_fill(laplacian: sp.csr_matrix, values: np.ndarray, unknown: np.ndarray) -> np.ndarray:
    """Values at `unknown` vertices solving L x = 0 with the known ones as boundary."""
    known = ~unknown
    lhs = laplacian[unknown][:, unknown].tocsc()
    rhs = -laplacian[unknown][:, known] @ values[known]
    return spla.spsolve(lhs, rhs)
