"""A body's soft tissue over its skeleton wrap: the skin kept a minimum tissue away from the
wrap, and tissue made thicker than anny makes it.

anny's thinnest bodies (BMI 12-14: regional fat at anny's -1 on a lean skeleton) bring the skin
closer to the bones than any tissue the wrap was built under: there the skin passes inside
the wrap, up to 8 mm at N = 40, and the prisms between them turn over. Pushing the wrap in
further folds it (docs/notes/data.md). A skin cannot lie under the muscle and bone the wrap
stands for, so the skin is lifted instead, along its smoothed normals, as a sheet and only
where it is closer than the floor: every other body stays anny's.

anny's heaviest female tissue reaches BMI 40 on the template, the male 48; patients of
bariatric surgery reach 55. A tissue scale above 1 stretches the soft tissue along its
fibers, skin = wrap + scale x (skin - wrap): more tissue where there was tissue, none where
the skin lies on the bone (shin, skull), the body's own distribution kept.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from training.anatomy import wrap as wrap_module
from training.geometry import checks, operators


def skin_deficit(skin: np.ndarray, wrap: np.ndarray, faces: np.ndarray, floor_m: float) -> np.ndarray:
    """Per skin vertex (V,) how far it lacks `floor_m` of tissue, meters: its own height over
    the wrap, and the depth of every wrap vertex under the skin face nearest that wrap vertex
    (given to that face's corners: a wrap ridge can come close to the inside of a large skin
    triangle whose corners all lie well over the wrap)."""
    deficit = np.maximum(0.0, floor_m - checks.signed_distance(skin, wrap, faces))
    signs, closest, face = checks.closest_points(wrap, skin, faces)
    depth = -signs * np.linalg.norm(wrap - closest, axis=1)
    wrap_deficit = np.where(face >= 0, np.maximum(0.0, floor_m - depth), 0.0)
    np.maximum.at(deficit, np.arange(len(wrap)), wrap_deficit)
    for corner in range(3):
        np.maximum.at(deficit, faces[np.maximum(face, 0), corner], np.where(face >= 0, wrap_deficit, 0.0))
    return deficit


def lift_skin_over_wrap(skin: np.ndarray, wrap: np.ndarray, faces: np.ndarray, laplacian: sp.csr_matrix,
                        e_vertex_mask: np.ndarray, floor_m: float, normal_smoothing_m: float,
                        rounds: int = 8) -> np.ndarray:
    """The skin (V, 3) moved out along its diffused normals where its tissue over the wrap is
    under `floor_m` (outside E, where the wrap is a shell of the skin itself). The deficit
    is widened over a few rings and smoothed above itself, so the skin moves as a sheet; a
    few rounds, each closing most of what is left (to 0.2 mm)."""
    lifted, normals = skin.copy(), None
    for _ in range(rounds):
        deficit = np.where(e_vertex_mask, 0.0, skin_deficit(lifted, wrap, faces, floor_m))
        if deficit.max() <= 2e-4:
            break
        lift = operators.ring_filter(deficit, laplacian, 3, "max")
        lift = operators.ring_filter(lift, laplacian, 10, "max", bound=deficit)
        if normals is None:  # the starting skin's: the lifts are millimetres, the normals' reach 6 mm
            normals = operators.diffused_vertex_normals(skin, faces, normal_smoothing_m)
        lifted = lifted + 1.05 * lift[:, None] * normals
    return lifted


def thicken_tissue(skins: np.ndarray, wraps: np.ndarray, scales: np.ndarray, faces: np.ndarray,
                   laplacian: sp.csr_matrix, focal_fraction: float) -> np.ndarray:
    """Skins (B, V, 3) whose soft tissue over their wraps (B, V, 3) is scaled along its fibers
    by scales (B,) (1: unchanged, below 1 thinner).

    Stretched, fibers that converge outward (the fold under the belly or the breasts, the
    front of the armpit) would cross: there the extension stays under `focal_fraction` of the
    distance at which neighbouring fibers meet (as the wrap's depth does, wrap.py), the limit
    eroded and smoothed under itself so the skin moves as a sheet; the crease keeps less of
    the extra tissue."""
    out = np.empty_like(skins)
    for b, (skin, wrap, scale) in enumerate(zip(skins, wraps, np.asarray(scales, dtype=float))):
        fibers = skin - wrap
        if scale <= 1.0:
            out[b] = wrap + scale * fibers
            continue
        length = np.linalg.norm(fibers, axis=1)
        directions = fibers / np.maximum(length, 1e-9)[:, None]
        extension = (scale - 1.0) * length
        limit = focal_fraction * wrap_module.focal_distance(skin, -directions, faces)
        limit = operators.ring_filter(np.minimum(limit, 1.0), laplacian, 3, "min")
        limit = operators.ring_filter(limit, laplacian, 10, "min", bound=limit)
        out[b] = skin + np.minimum(extension, limit)[:, None] * directions
    return out
