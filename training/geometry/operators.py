"""Discrete differential operators as sparse matrices (after Botsch et al., pmp-library).

gradient_matrix(tets) maps per-vertex values to per-tet gradients; with the volume weights D,
GᵀDG is the tet Laplacian of Eq. (2). The surface versions do the same on triangles.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def edge_matrices(points: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """E^t = (x1 - x4, x2 - x4, x3 - x4) as columns, (T, 3, 3) (the paper's edge matrix)."""
    x = points[..., tets, :]
    return np.swapaxes(x[..., :3, :] - x[..., 3:4, :], -1, -2)


def gradient_matrix(points: np.ndarray, tets: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """G (3T x P) with (G f)[3t:3t+3] = gradient of the piecewise-linear f on tet t, and the
    tet volumes (T,). Gradients of the barycentric coordinates come from the inverse edge
    matrix: for f linear, f(x) - f(x4) = (E^{-T} ...) so grad = E^{-T} (f1-f4, f2-f4, f3-f4).
    """
    edges = edge_matrices(points, tets)
    inverse_t = np.swapaxes(np.linalg.inv(edges), -1, -2)  # (T, 3, 3): columns grad of bary
    count = len(tets)
    rows = np.repeat(np.arange(3 * count).reshape(count, 3), 4, axis=1)  # (T*3, 4) layout
    grads = np.concatenate([inverse_t, -inverse_t.sum(-1, keepdims=True)], axis=-1)  # (T,3,4)
    cols = np.repeat(tets[:, None, :], 3, axis=1)
    matrix = sp.csr_matrix((grads.ravel(), (rows.reshape(count, 3, 4).ravel(), cols.ravel())),
                           shape=(3 * count, len(points)))
    volumes = np.abs(np.linalg.det(edges)) / 6.0
    return matrix, volumes


def triangle_frames(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Orthonormal frames (…, F, 3, 3) of triangles: columns (e1 unit, n x e1, n)."""
    a, b, c = (points[..., faces[:, i], :] for i in range(3))
    e1 = b - a
    normal = np.cross(e1, c - a)
    e1 = e1 / np.linalg.norm(e1, axis=-1, keepdims=True)
    normal = normal / np.linalg.norm(normal, axis=-1, keepdims=True)
    return np.stack([e1, np.cross(normal, e1), normal], axis=-1)


def triangle_edge_frames(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Sumner-Popović triangle frames (…, F, 3, 3): columns (b-a, c-a, n/sqrt|n|)."""
    a, b, c = (points[..., faces[:, i], :] for i in range(3))
    normal = np.cross(b - a, c - a)
    normal = normal / np.sqrt(np.linalg.norm(normal, axis=-1, keepdims=True))
    return np.stack([b - a, c - a, normal], axis=-1)


def unique_edges(faces: np.ndarray) -> np.ndarray:
    """(E, 2) the undirected edges of a triangle list, each once, lower index first."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    return np.unique(np.sort(edges, 1), axis=0)


def uniform_laplacian(faces: np.ndarray, vertex_count: int) -> sp.csr_matrix:
    """Graph Laplacian L = I - D^-1 A over the mesh edges (rows sum to zero)."""
    i = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]])
    j = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]])
    adjacency = sp.coo_matrix((np.ones(len(i)), (i, j)), shape=(vertex_count,) * 2).tocsr()
    adjacency = ((adjacency + adjacency.T) > 0).astype(np.float64)
    degree = np.asarray(adjacency.sum(1)).ravel()
    return (sp.identity(vertex_count) - sp.diags(1.0 / np.maximum(degree, 1)) @ adjacency).tocsr()


def ring_filter(values: np.ndarray, laplacian: sp.csr_matrix, rounds: int, keep: Literal["max", "min"],
                bound: np.ndarray | None = None) -> np.ndarray:
    """`rounds` smoothing steps x <- x - Lx / 2 of a per-vertex field (V,) under a uniform
    Laplacian, each clamped by `keep` ("max" or "min") against `bound`, or against x itself
    when bound is None. Against itself this is a maximum (or minimum) filter that spreads a
    field a ring per step (widening a deficit, eroding a limit); against a fixed bound it
    smooths the field while keeping it above (or below) the bound."""
    clamp = {"max": np.maximum, "min": np.minimum}[keep]
    for _ in range(rounds):
        values = clamp(values if bound is None else bound, values - 0.5 * (laplacian @ values))
    return values


def vertex_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (V, 3) of a triangle mesh."""
    a, b, c = (points[faces[:, i]] for i in range(3))
    face_normals = np.cross(b - a, c - a)
    normals = np.zeros_like(points)
    for k in range(3):
        np.add.at(normals, faces[:, k], face_normals)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)


def cotan_laplacian(points: np.ndarray, faces: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """Cotangent Laplacian L (V x V, positive semi-definite, rows sum to zero) and the lumped
    vertex areas (V,) (a third of each incident triangle's area) of a triangle mesh."""
    count = len(points)
    rows, cols, weights = [], [], []
    a, b, c = (points[faces[:, k]] for k in range(3))
    double_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    for k in range(3):  # the angle at corner k weighs the opposite edge (i, j)
        i, j = faces[:, (k + 1) % 3], faces[:, (k + 2) % 3]
        u, v = points[i] - points[faces[:, k]], points[j] - points[faces[:, k]]
        cot = np.einsum("ij,ij->i", u, v) / np.maximum(double_area, 1e-20)
        rows += [i, j]
        cols += [j, i]
        weights += [-0.5 * cot, -0.5 * cot]
    off = sp.coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                        shape=(count, count)).tocsr()
    laplacian = off - sp.diags(np.asarray(off.sum(1)).ravel())
    areas = np.zeros(count)
    for k in range(3):
        np.add.at(areas, faces[:, k], double_area / 6.0)
    return laplacian.tocsr(), areas


def diffused_vertex_normals(points: np.ndarray, faces: np.ndarray, scale: float) -> np.ndarray:
    """Unit vertex normals (V, 3) diffused over a length `scale`, meters: one implicit heat
    step of time scale² with the cotangent Laplacian. Unlike a number of uniform smoothing
    steps, the reach is a length, the same on dense (nipples, navel) and coarse parts of the
    mesh: an offset of d along normals that turn within a length much below d folds."""
    laplacian, areas = cotan_laplacian(points, faces)
    mass = sp.diags(areas)
    solve = spla.factorized((mass + scale**2 * laplacian).tocsc())
    rhs = mass @ vertex_normals(points, faces)
    normals = np.stack([solve(rhs[:, k]) for k in range(3)], 1)
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)
