"""Carrying template geometry to a subject's skeleton: per-bone affine maps blended by skinning.

A subject's skeleton layer must depend on its skeletal parameters only, so the template wrap and
bones are carried onto the subject's *reference body* (its skeleton with the fixed reference
soft tissue, `Population.reference_tissue`). Per rig bone b an affine map A_b is fitted by
weighted least squares from the template reference skin to the subject reference skin, with
the skinning weights as weights; a few points around the joint, moved by the bone's rigid rest
frame change, regularize bones with little skin (fingers, toes). Points are then moved by
linear blend skinning with the affine maps: x' = Σ_b w_b A_b [x; 1].
"""
from __future__ import annotations

import numpy as np

# Weight of the rigid joint pseudo-points relative to one fully weighted skin vertex.
RIGID_PRIOR_WEIGHT = 4.0
PRIOR_OFFSETS = 0.02 * np.array([[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0],
                                 [0, 0, 1], [0, 0, -1]], dtype=np.float64)


def fit_bone_affines(template_skin: np.ndarray, subject_skin: np.ndarray,
                     dense_weights: np.ndarray, template_heads: np.ndarray,
                     template_poses: np.ndarray, subject_poses: np.ndarray) -> np.ndarray:
    """Affine maps (bones, 3, 4) taking the template reference body to the subject's.

    template_skin, subject_skin: (V, 3); dense_weights: (V, bones);
    template_heads: (bones, 3); *_poses: (bones, 4, 4) rest frames of the rig.
    """
    rigid = subject_poses @ np.linalg.inv(template_poses)  # (bones, 4, 4)
    prior_points = template_heads[:, None, :] + PRIOR_OFFSETS[None]  # (bones, 7, 3)
    prior_targets = np.einsum("bij,bkj->bki", rigid[:, :3, :3], prior_points) + rigid[:, None, :3, 3]
    homogeneous = np.concatenate([template_skin, np.ones((len(template_skin), 1))], 1)
    # Normal equations per bone: (Xᵀ W X) Aᵀ = Xᵀ W Y, skin rows plus prior rows.
    xtwx = np.einsum("vb,vi,vj->bij", dense_weights, homogeneous, homogeneous)
    xtwy = np.einsum("vb,vi,vj->bij", dense_weights, homogeneous, subject_skin)
    prior_h = np.concatenate([prior_points, np.ones(prior_points.shape[:2] + (1,))], 2)
    xtwx += RIGID_PRIOR_WEIGHT * np.einsum("bki,bkj->bij", prior_h, prior_h)
    xtwy += RIGID_PRIOR_WEIGHT * np.einsum("bki,bkj->bij", prior_h, prior_targets)
    return np.swapaxes(np.linalg.solve(xtwx, xtwy), 1, 2)  # (bones, 3, 4)


def blend_affines(points: np.ndarray, weights: np.ndarray, affines: np.ndarray) -> np.ndarray:
    """Linear blend skinning with affine bone maps: points (P, 3), weights (P, bones)."""
    homogeneous = np.concatenate([points, np.ones((len(points), 1))], 1)
    blended = np.einsum("pb,bij->pij", weights, affines)  # (P, 3, 4)
    return np.einsum("pij,pj->pi", blended, homogeneous)
