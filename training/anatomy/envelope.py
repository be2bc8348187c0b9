"""The innermost skin of one skeleton over a set of soft tissues.

Soft tissues differ in where they are thin (a lean body with strong pectorals is not inside an
average one), so no single body bounds them all. Per vertex, the skin is moved inward along
its normal by the most that any of the given bodies (the same skeleton wearing other soft
tissues) moves it relative to the skeleton's reference body, widened by a safety factor for
the tissues the sample misses. Bones and wrap lie under this skin, so the tissue of every
subject keeps its thickness.

The reach is measured along the skin's own normals but applied along normals diffused over a
few centimetres: the reach jumps from vertex to vertex (it is a maximum), and moved
centimetres along the raw normals the skin folds through itself (male upper arm, female
breasts), which every surface built under it then inherits.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from training.geometry import operators


def inward_reach(skin: np.ndarray, faces: np.ndarray, variants: np.ndarray, safety: float,
                 laplacian: sp.csr_matrix) -> np.ndarray:
    """Per vertex (V,), how far inward along the normal any variant (B, V, 3) of the skin
    goes, times `safety`, widened a little over the mesh and never below the measured value."""
    normals = operators.vertex_normals(skin, faces)
    inward = safety * np.maximum(0.0, -np.einsum("bvi,vi->bv", variants - skin, normals)).max(0)
    for _ in range(3):
        inward = np.maximum(inward, inward - 0.5 * (laplacian @ inward))
    return inward


def innermost_skin(skin: np.ndarray, faces: np.ndarray, variants: np.ndarray, safety: float,
                   normal_smoothing_m: float, laplacian: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """The innermost skin (V, 3) and the directions (V, 3) it was moved along (inward: minus)."""
    reach = inward_reach(skin, faces, variants, safety, laplacian)
    directions = operators.diffused_vertex_normals(skin, faces, normal_smoothing_m)
    return skin - reach[:, None] * directions, directions
