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

from collections.abc import Iterable

import numpy as np
import scipy.sparse as sp

from training.geometry import operators


def inward_reach(skin: np.ndarray, faces: np.ndarray, variant_batches: Iterable[np.ndarray], safety: float,
                 laplacian: sp.csr_matrix) -> np.ndarray:
    """Per vertex (V,), how far inward along the normal any variant of the skin goes, times
    `safety`, widened a little over the mesh and never below the measured value. The variants
    come in batches (b, V, 3), so that a few hundred bodies never sit in memory at once."""
    normals = operators.vertex_normals(skin, faces)
    deepest = np.zeros(len(skin))
    for variants in variant_batches:
        deepest = np.maximum(deepest, -np.einsum("bvi,vi->bv", variants - skin, normals).min(0))
    return operators.ring_filter(safety * deepest, laplacian, 3, "max")


def innermost_skin(skin: np.ndarray, faces: np.ndarray, variant_batches: Iterable[np.ndarray], safety: float,
                   normal_smoothing_m: float, laplacian: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """The innermost skin (V, 3) and the directions (V, 3) it was moved along (inward: minus)."""
    reach = inward_reach(skin, faces, variant_batches, safety, laplacian)
    directions = operators.diffused_vertex_normals(skin, faces, normal_smoothing_m)
    return skin - reach[:, None] * directions, directions
