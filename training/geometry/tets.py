"""The soft-tissue tet mesh: prisms between wrap and skin faces, three tets each (Section 3.2).

Vertices of the tet mesh are stacked as [skin (V), wrap (V)]: skin vertex i is i, wrap vertex
i is V + i. Each prism (wrap a b c, skin a' b' c') is split by the sorted-index rule: with
v0 < v1 < v2, the tets are (v0 v1 v2 v0'), (v1 v2 v0' v1'), (v2 v0' v1' v2'). Every quad side
then gets the diagonal from the top of its lower index to the bottom of its higher index, a
rule that depends on the edge alone, so neighbouring prisms agree and the mesh is conforming.
"""
from __future__ import annotations

import numpy as np


def prism_tets(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """(3F, 4) tets of the prisms over `faces`; wrap vertex i is i + vertex_count, skin is i.

    Tets are ordered face by face (tet 3f + k belongs to face f) and each is oriented so that
    its signed volume is positive when the skin lies outside the wrap along the face normal.
    """
    v0, v1, v2 = np.sort(faces, axis=1).T
    # Sorting may flip the winding; remember where, to keep volumes positive.
    flipped = _is_odd_permutation(faces)
    bottom = lambda v: v + vertex_count  # wrap (inner) layer
    top = lambda v: v  # skin (outer) layer
    tets = np.stack([
        np.stack([bottom(v0), bottom(v1), bottom(v2), top(v0)], 1),
        np.stack([bottom(v1), bottom(v2), top(v0), top(v1)], 1),
        np.stack([bottom(v2), top(v0), top(v1), top(v2)], 1),
    ], 1)  # (F, 3, 4)
    # Outward triangle (v0 v1 v2) with apex above it has negative orientation in our volume
    # convention below; swap two vertices where needed so all rest volumes are positive.
    swap = ~flipped
    tets[swap] = tets[swap][:, :, [1, 0, 2, 3]]
    return tets.reshape(-1, 4)


def _is_odd_permutation(faces: np.ndarray) -> np.ndarray:
    order = np.argsort(faces, axis=1)
    # Parity of a permutation of three: even iff it is a rotation of (0 1 2).
    rotations = np.array([[0, 1, 2], [1, 2, 0], [2, 0, 1]])
    even = (order[:, None, :] == rotations[None]).all(-1).any(-1)
    return ~even


def tet_signed_volumes(points: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Signed volumes (T,) of tets over points (P, 3): det(x1-x4, x2-x4, x3-x4) / 6."""
    x = points[tets]
    edges = x[:, :3] - x[:, 3:4]
    return np.linalg.det(edges) / 6.0


def stack_layers(skin: np.ndarray, wrap: np.ndarray) -> np.ndarray:
    """Tet-mesh vertex array [skin; wrap] for one body, (2V, 3)."""
    return np.concatenate([skin, wrap], axis=-2)
