"""Mesh checks the data report relies on: signed distances, self-intersections, inversions.

Signed distances use NVIDIA warp's BVH queries on the CPU (warp comes with anny); the sign is
the winding-number sign, robust on the watertight anny skin. Self-intersection is an exact
segment-triangle test over candidate pairs found by a uniform grid, skipping pairs of faces
that share a vertex (they touch by construction).
"""
from __future__ import annotations

import functools

import numpy as np


@functools.lru_cache(maxsize=1)
def _warp():
    import warp as wp

    wp.config.quiet = True
    wp.init()

    @wp.kernel
    def closest_point_kernel(mesh: wp.uint64, points: wp.array(dtype=wp.vec3), max_distance: float,
                             signs: wp.array(dtype=float), faces: wp.array(dtype=int),
                             closest: wp.array(dtype=wp.vec3)):
        tid = wp.tid()
        query = wp.mesh_query_point_sign_winding_number(mesh, points[tid], max_distance)
        if query.result:
            closest[tid] = wp.mesh_eval_position(mesh, query.face, query.u, query.v)
            signs[tid] = query.sign
            faces[tid] = query.face
        else:
            closest[tid] = points[tid]
            faces[tid] = -1

    @wp.kernel
    def ray_kernel(mesh: wp.uint64, origins: wp.array(dtype=wp.vec3),
                   directions: wp.array(dtype=wp.vec3), max_distance: float,
                   out: wp.array(dtype=float)):
        tid = wp.tid()
        query = wp.mesh_query_ray(mesh, origins[tid], directions[tid], max_distance)
        if query.result:
            out[tid] = query.t
        else:
            out[tid] = max_distance

    return wp, closest_point_kernel, ray_kernel


def signed_distance(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray,
                    max_distance: float = 10.0) -> np.ndarray:
    """Signed distance (P,) of points to a closed mesh, meters: negative inside, positive out."""
    signs, closest, face = closest_points(points, vertices, faces, max_distance)
    return np.where(face >= 0, signs * np.linalg.norm(points - closest, axis=1), max_distance)


def closest_points(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray,
                   max_distance: float = 10.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per point (P,) of a closed mesh: the sign (-1 inside, +1 outside), the closest point
    (P, 3) and its face (P,); face -1 (and the point itself) beyond max_distance."""
    wp, kernel, _ = _warp()
    mesh = wp.Mesh(points=wp.array(vertices.astype(np.float32), dtype=wp.vec3),
                   indices=wp.array(faces.astype(np.int32).ravel(), dtype=int))
    signs, face = wp.zeros(len(points), dtype=float), wp.zeros(len(points), dtype=int)
    closest = wp.zeros(len(points), dtype=wp.vec3)
    wp.launch(kernel, dim=len(points), inputs=[mesh.id, wp.array(points.astype(np.float32), dtype=wp.vec3),
                                               max_distance, signs, face, closest])
    return signs.numpy().astype(np.float64), closest.numpy().astype(np.float64), face.numpy().astype(np.int64)


def ray_hit_distance(origins: np.ndarray, directions: np.ndarray, vertices: np.ndarray,
                     faces: np.ndarray, max_distance: float = 10.0) -> np.ndarray:
    """Distance (P,) along unit directions to the first hit of a mesh; max_distance if none."""
    wp, _, kernel = _warp()
    mesh = wp.Mesh(points=wp.array(vertices.astype(np.float32), dtype=wp.vec3),
                   indices=wp.array(faces.astype(np.int32).ravel(), dtype=int))
    out = wp.zeros(len(origins), dtype=float)
    wp.launch(kernel, dim=len(origins), inputs=[
        mesh.id, wp.array(origins.astype(np.float32), dtype=wp.vec3),
        wp.array(directions.astype(np.float32), dtype=wp.vec3), max_distance, out])
    return out.numpy().astype(np.float64)


def self_intersecting_face_pairs(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(K, 2) pairs of faces that intersect and share no vertex."""
    tri = vertices[faces]
    low, high = tri.min(1), tri.max(1)
    cell = np.median(np.linalg.norm(tri[:, 0] - tri[:, 1], axis=1)) * 2.0
    pairs = _grid_candidate_pairs(low, high, cell)
    if len(pairs) == 0:
        return pairs
    overlap = np.all((low[pairs[:, 0]] <= high[pairs[:, 1]]) & (low[pairs[:, 1]] <= high[pairs[:, 0]]), 1)
    pairs = pairs[overlap]
    shared = (faces[pairs[:, 0]][:, :, None] == faces[pairs[:, 1]][:, None, :]).any((1, 2))
    pairs = pairs[~shared]
    hit = np.zeros(len(pairs), dtype=bool)
    for a, b in ((0, 1), (1, 0)):
        for i, j in ((0, 1), (1, 2), (2, 0)):
            hit |= _segments_cross_triangles(tri[pairs[:, a], i], tri[pairs[:, a], j], tri[pairs[:, b]])
    return pairs[hit]


def _grid_candidate_pairs(low: np.ndarray, high: np.ndarray, cell: float) -> np.ndarray:
    """Face pairs whose bounding boxes share a grid cell (each face in every cell it spans)."""
    origin = low.min(0)
    lo = np.floor((low - origin) / cell).astype(np.int64)
    hi = np.floor((high - origin) / cell).astype(np.int64)
    spans = hi - lo + 1
    counts = spans.prod(1)
    face = np.repeat(np.arange(len(low)), counts)
    offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    s = spans[face]
    ix = lo[face, 0] + offsets % s[:, 0]
    iy = lo[face, 1] + (offsets // s[:, 0]) % s[:, 1]
    iz = lo[face, 2] + offsets // (s[:, 0] * s[:, 1])
    key = (ix * 100003 + iy) * 100019 + iz
    order = np.argsort(key, kind="stable")
    key, face = key[order], face[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    sizes = np.diff(np.r_[starts, len(key)])
    pairs = []
    for size in np.unique(sizes[sizes > 1]):
        groups = face[starts[sizes == size][:, None] + np.arange(size)]
        a, b = np.triu_indices(size, 1)
        pairs.append(np.stack([groups[:, a].ravel(), groups[:, b].ravel()], 1))
    if not pairs:
        return np.zeros((0, 2), dtype=np.int64)
    pairs = np.sort(np.concatenate(pairs), axis=1)
    # Unique rows through one integer key per pair: np.unique(axis=0) sorts rows as records,
    # ten times slower, for the same sorted pairs.
    faces = len(low)
    keys = np.unique(pairs[:, 0] * faces + pairs[:, 1])
    return np.stack([keys // faces, keys % faces], 1)


def _segments_cross_triangles(p: np.ndarray, q: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Möller-Trumbore: does segment p->q (K,3) cross triangle tri (K,3,3)? Strict interior."""
    eps = 1e-12
    direction = q - p
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    h = np.cross(direction, e2)
    det = np.einsum("ki,ki->k", e1, h)
    ok = np.abs(det) > eps
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = p - tri[:, 0]
    u = inv * np.einsum("ki,ki->k", s, h)
    qv = np.cross(s, e1)
    v = inv * np.einsum("ki,ki->k", direction, qv)
    t = inv * np.einsum("ki,ki->k", e2, qv)
    return ok & (u > 0) & (v > 0) & (u + v < 1) & (t > 0) & (t < 1)


def inverted_tets(points: np.ndarray, tets: np.ndarray) -> int:
    """Number of tets with non-positive signed volume."""
    from training.geometry.tets import tet_signed_volumes

    return int((tet_signed_volumes(points, tets) <= 0).sum())
