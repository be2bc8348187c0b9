"""Volumetric deformation transfer (Section 3.2) and the two baselines it is compared with.

The soft tissue of subject i goes onto the skeleton of subject j by solving Eq. (2),
(Gᵀ D G) X = Gᵀ D F, on the tet mesh between mean wrap and mean skin, with the wrap of j and
region E of j as Dirichlet constraints. The matrix depends only on the mean meshes, so it is
factorized once (`TransferSystem`) and every pair costs one back-substitution.

Eq. (1) as printed, F = R_j R_μᵀ E_i E_μ⁻¹, applies the frame change of the mean skeleton on top
of the deformation mean -> i, which already contains the skeleton of i: for j = i it rotates
twice and does not give back subject i. We use F = R_j R_iᵀ E_i E_μ⁻¹: remove the frame of i's
wrap triangle, apply the frame of j's. For j = i it is exactly E_i E_μ⁻¹, whose least-squares
solution with i's own wrap and E fixed is subject i itself (checked: identity_transfer_max_mm).

Each subject's interior levels (the tet mesh's vertices between wrap and skin) are not data:
they sit on the straight fibers, moved off them only where a tet would invert
(``tets.untangle_interior``), so that every M_i is a deformation without a fold. They are free
in the solve, so they leave the identity check exact.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from training.data.config import TransferConfig
from training.geometry import operators, tets as tet_mesh


@dataclasses.dataclass
class Layers:
    """Per-subject precomputation: what the transfer needs of each subject's two layers."""

    skin: np.ndarray  # (N, V, 3)
    wrap: np.ndarray  # (N, V, 3)
    mean_to_subject: np.ndarray  # (N, T, 3, 3): M_i = E_i E_μ⁻¹
    frame_free_gradient: np.ndarray  # (N, T, 3, 3): R_iᵀ M_i
    wrap_frames: np.ndarray  # (N, T, 3, 3): R_i of each tet's wrap triangle


class TransferSystem:
    """Factorized Eq. (2) for one data set: built from the mean layers and the topology."""

    def __init__(self, mean_skin: np.ndarray, mean_wrap: np.ndarray, faces: np.ndarray,
                 e_vertex_mask: np.ndarray, config: TransferConfig = TransferConfig(),
                 split_wrap: np.ndarray | None = None):
        """split_wrap (V, 3): the wrap, over mean_skin, that the prism split is chosen on
        (default mean_wrap). The greedy split is sensitive to small changes of the mean: on the
        male N = 40, choosing it over the mean of the carried wraps (before the push under each
        skeleton's innermost skin, LayeredData.carried_wraps) leaves 0 inverted tets, over the
        mean of the pushed wraps 30 (three subjects' mid-backs, where their skin folds over the
        wrap); docs/notes/data.md."""
        vertex_count = len(mean_skin)
        self.tissue_layers = config.tissue_layers
        # Prisms over every face with a vertex outside E; E's skin is fixed, so the seam into
        # E is constrained rather than left free.
        self.prism_faces = np.flatnonzero(~e_vertex_mask[faces].all(1))
        # The prism split is chosen on mean_skin over split_wrap, where the index rule would invert tets.
        self.tets = tet_mesh.prism_tets(
            faces[self.prism_faces], vertex_count,
            tet_mesh.stack_layers(mean_skin, mean_wrap if split_wrap is None else split_wrap,
                                  self.tissue_layers), layers=self.tissue_layers)
        self.tet_face = np.repeat(self.prism_faces, 3 * self.tissue_layers)
        self.faces = faces
        self.vertex_count = vertex_count
        self.min_volume_fraction = config.min_tet_volume_fraction
        self.untangle_iterations = config.untangle_iterations
        self._interior = np.zeros((self.tissue_layers + 1) * vertex_count, bool)
        self._interior[vertex_count:self.tissue_layers * vertex_count] = True
        mean_points = self.points(mean_skin, mean_wrap)
        self.mean_edge_inverse = np.linalg.inv(operators.edge_matrices(mean_points, self.tets))
        gradient, volumes = operators.gradient_matrix(mean_points, self.tets)
        weighted = (gradient.T @ sp.diags(np.repeat(volumes, 3))).tocsr()  # Gᵀ D
        laplacian = (weighted @ gradient).tocsc()  # Gᵀ D G
        used = np.unique(self.tets)
        skin_used = used[used < vertex_count]
        # Free: the skin outside E and every interior level; fixed: E's skin and the wrap.
        interior = used[(used >= vertex_count) & (used < self.tissue_layers * vertex_count)]
        self.free = np.concatenate([skin_used[~e_vertex_mask[skin_used]], interior])
        self.skin_free = self.free < vertex_count
        self.constrained = np.setdiff1d(used, self.free)
        self._divergence_free = weighted[self.free]
        self._laplacian_fc = laplacian[self.free][:, self.constrained].tocsr()
        self._solve = spla.factorized(laplacian[self.free][:, self.free].tocsc())
        # w^t: 0 at E, 1 beyond e_blend_distance (smoothstep of the distance to E).
        from scipy.spatial import cKDTree

        centroids = mean_skin[faces[self.tet_face]].mean(1)
        distance, _ = cKDTree(mean_skin[e_vertex_mask]).query(centroids)
        s = np.clip(distance / config.e_blend_distance_m, 0.0, 1.0)
        self.blend_weight = s * s * (3 - 2 * s)

    def points(self, skins: np.ndarray, wraps: np.ndarray) -> np.ndarray:
        """Tet-mesh vertices (..., (L + 1)V, 3) of bodies given by skin and wrap (..., V, 3):
        the interior levels on the straight fibers, moved where a tet would be thinner than
        `min_tet_volume_fraction` of its upright volume (``tet_mesh.untangle_interior``)."""
        straight = tet_mesh.stack_layers(skins, wraps, self.tissue_layers)
        flat = straight.reshape(-1, *straight.shape[-2:])
        untangled = np.stack([self._untangle(body) for body in flat])
        return untangled.reshape(straight.shape)

    def _untangle(self, points: np.ndarray) -> np.ndarray:
        nominal = tet_mesh.nominal_tet_volumes(points, self.faces[self.tet_face], self.vertex_count,
                                               self.tissue_layers)
        return tet_mesh.untangle_interior(points, self.tets, self._interior,
                                          self.min_volume_fraction * nominal,
                                          self.untangle_iterations)

    def layers(self, skins: np.ndarray, wraps: np.ndarray, points: np.ndarray | None = None) -> Layers:
        """Precomputes M_i, R_i and R_iᵀ M_i for a batch of subjects; `points`: their tet-mesh
        vertices if the caller has them already (``points``, seconds a subject)."""
        if points is None:
            points = self.points(skins, wraps)
        mean_to_subject = operators.edge_matrices(points, self.tets) @ self.mean_edge_inverse
        frames = operators.triangle_frames(wraps, self.faces[self.tet_face])
        return Layers(skins, wraps, mean_to_subject,
                      np.swapaxes(frames, -1, -2) @ mean_to_subject, frames)

    def transfer(self, layers: Layers, skeleton: int, tissue: int) -> np.ndarray:
        """Skin (V, 3) of `tissue`'s soft tissue on `skeleton`'s skeleton (Eqs. 1-2)."""
        j, i = skeleton, tissue
        target = layers.wrap_frames[j] @ layers.frame_free_gradient[i]
        w = self.blend_weight[:, None, None]
        target = w * target + (1 - w) * layers.mean_to_subject[j]
        return self.solve(target, layers.skin[j], layers.wrap[j])

    def solve(self, gradients: np.ndarray, skin_j: np.ndarray, wrap_j: np.ndarray) -> np.ndarray:
        """Least-squares positions for per-tet deformation gradients (T, 3, 3); E and the wrap
        are taken from subject j."""
        stacked = np.swapaxes(gradients, -1, -2).reshape(-1, 3)  # rows of G X are Fᵀ
        # Only E's skin and the wrap are known: the interior levels need no untangling here.
        known = tet_mesh.stack_layers(skin_j, wrap_j, self.tissue_layers)[self.constrained]
        rhs = self._divergence_free @ stacked - self._laplacian_fc @ known
        result = skin_j.copy()
        result[self.free[self.skin_free]] = self._solve(rhs)[self.skin_free]
        return result


def offset_transfer(skin_i: np.ndarray, wrap_i: np.ndarray, wrap_j: np.ndarray) -> np.ndarray:
    """Baseline: per-vertex offsets, wrap_j + (skin_i - wrap_i)."""
    return wrap_j + (skin_i - wrap_i)


class SurfaceTransfer:
    """Baseline of the paper's Fig. 4: deformation transfer between surfaces (Sumner-Popović).

    Q_f maps the wrap triangle of i onto its skin triangle (frames with the scaled normal as
    third column); the skin of the result should deform from the mean skin like Q_f applied
    to the wrap triangle of j. Solved over the skin with a virtual vertex per face, E fixed
    to j. It knows nothing of the volume between the layers, which is why it can protrude.
    """

    def __init__(self, mean_skin: np.ndarray, faces: np.ndarray, e_vertex_mask: np.ndarray):
        self.faces = faces
        self.active = np.flatnonzero(~e_vertex_mask[faces].all(1))
        active = faces[self.active]
        v = len(mean_skin)
        self.virtual = v + np.arange(len(active))
        self.pseudo_tets = np.concatenate([active, self.virtual[:, None]], 1)
        points = np.concatenate([mean_skin, self._virtual_points(mean_skin, active)])
        self.mean_frame_inverse = np.linalg.inv(operators.triangle_edge_frames(mean_skin, active))
        gradient, _ = operators.gradient_matrix(points, self.pseudo_tets)
        a, b, c = (mean_skin[active[:, k]] for k in range(3))
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
        weighted = (gradient.T @ sp.diags(np.repeat(area, 3))).tocsr()
        laplacian = (weighted @ gradient).tocsc()
        used = np.unique(self.pseudo_tets)
        self.free = used[(used >= v) | ~np.r_[e_vertex_mask, np.zeros(len(active), bool)][used]]
        self.constrained = np.setdiff1d(used, self.free)
        self._divergence_free = weighted[self.free]
        self._laplacian_fc = laplacian[self.free][:, self.constrained].tocsr()
        self._solve = spla.factorized(laplacian[self.free][:, self.free].tocsc())
        self.vertex_count = v

    @staticmethod
    def _virtual_points(skin: np.ndarray, active: np.ndarray) -> np.ndarray:
        a, b, c = (skin[active[:, k]] for k in range(3))
        normal = np.cross(b - a, c - a)
        return (a + b + c) / 3 + normal / np.sqrt(np.linalg.norm(normal, axis=1, keepdims=True))

    def transfer(self, skin_i: np.ndarray, wrap_i: np.ndarray, skin_j: np.ndarray,
                 wrap_j: np.ndarray) -> np.ndarray:
        """Skin (V, 3) of i's soft tissue on j's skeleton, by surface deformation transfer."""
        active = self.faces[self.active]
        frame = lambda x: operators.triangle_edge_frames(x, active)
        q = frame(skin_i) @ np.linalg.inv(frame(wrap_i))  # wrap_i triangle -> skin_i triangle
        gradients = q @ frame(wrap_j) @ self.mean_frame_inverse  # mean skin -> target
        stacked = np.swapaxes(gradients, -1, -2).reshape(-1, 3)
        known = np.concatenate([skin_j, np.zeros((len(active), 3))])[self.constrained]
        rhs = self._divergence_free @ stacked - self._laplacian_fc @ known
        solution = skin_j.copy()
        solution[self.free[self.free < self.vertex_count]] = \
            self._solve(rhs)[self.free < self.vertex_count]
        return solution
