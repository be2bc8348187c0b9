"""Mesh hierarchy for the SpiralNet++ autoencoder: QEM decimation, pooling operators, spirals.

Each component (the closed skin; the open wrap without region E) is decimated on its own,
``levels`` times by about ``factor`` (COMA / SpiralNet++). Decimation is a quadric-error
*half-edge* collapse (the kept endpoint does not move), so every coarse level is a subset of
the finer one: down-sampling is the gather ``x[:, keep]``. Up-sampling projects each fine
vertex onto the nearest coarse triangle around the coarse vertex it was merged into and uses
the barycentric weights (fixed K = 3). Spirals (SpiralNet++) are built on every level.
Positions are in meters; they only steer the decimation and the up-sampling weights.
"""
from __future__ import annotations

import dataclasses
import hashlib
import heapq
import os
import tempfile
from pathlib import Path

import numpy as np

FORMAT_VERSION = 1
BOUNDARY_WEIGHT = 10.0  # weight of the planes through boundary edges, relative to face planes
LENGTH_WEIGHT = 0.05  # edge-length regulariser (x mean face area): even vertex spacing
# Geometric checks per pass (cos of the largest normal change, least triangle quality);
# later passes relax them so that small coarse levels still reach their target.
PASSES = ((0.3, 0.05), (0.0, 0.01), (-0.5, 1e-4))


@dataclasses.dataclass(frozen=True)
class ComponentHierarchy:
    """One component's levels; level 0 is the input mesh, level ``l + 1`` is coarser.

    vertex_counts: (levels + 1) vertex counts. faces[l]: (F_l, 3) int64 on level l.
    keep[l]: (V_{l+1},) int64 indices into level l (down-sampling gather).
    up_idx[l]: (V_l, 3) int64 indices into level l + 1; up_weight[l]: (V_l, 3) float32,
    non-negative, rows sum to 1. spirals[l]: (V_l, spiral_length) int64 into level l.
    """

    vertex_counts: list[int]
    faces: list[np.ndarray]
    keep: list[np.ndarray]
    up_idx: list[np.ndarray]
    up_weight: list[np.ndarray]
    spirals: list[np.ndarray]

    @property
    def levels(self) -> int:
        return len(self.keep)


@dataclasses.dataclass(frozen=True)
class Hierarchy:
    """Both components of a sample X = [skin (Vs rows); wrap outside E (Vw rows)].

    wrap_to_skin: (Vw,) int64 skin vertex id of each wrap row of X (the outside-E vertices).
    """

    skin: ComponentHierarchy
    wrap: ComponentHierarchy
    wrap_to_skin: np.ndarray


# ----------------------------------------------------------------------------- decimation


def _face_quadrics(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V, 4, 4) area-weighted plane quadrics plus boundary-edge planes."""
    tri = points[faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    double_area = np.linalg.norm(cross, axis=1)
    normal = cross / np.maximum(double_area, 1e-30)[:, None]
    plane = np.concatenate([normal, -(normal * tri[:, 0]).sum(1, keepdims=True)], axis=1)
    face_q = 0.5 * double_area[:, None, None] * plane[:, :, None] * plane[:, None, :]
    quadrics = np.zeros((len(points), 4, 4))
    for corner in range(3):
        np.add.at(quadrics, faces[:, corner], face_q)
    # Boundary edges: a plane containing the edge, perpendicular to its face.
    owner, edges = _boundary_edges(faces)
    if len(edges):
        a, b = points[edges[:, 0]], points[edges[:, 1]]
        edge_normal = np.cross(b - a, normal[owner])
        length = np.linalg.norm(edge_normal, axis=1)
        edge_normal /= np.maximum(length, 1e-30)[:, None]
        eplane = np.concatenate([edge_normal, -(edge_normal * a).sum(1, keepdims=True)], axis=1)
        edge_q = BOUNDARY_WEIGHT * (length**2)[:, None, None] * eplane[:, :, None] * eplane[:, None, :]
        np.add.at(quadrics, edges[:, 0], edge_q)
        np.add.at(quadrics, edges[:, 1], edge_q)
    return quadrics


def _boundary_edges(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Owning face (E,) and directed vertex pair (E, 2) of each edge that has only one face."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, inverse, counts = np.unique(np.sort(edges, axis=1), axis=0, return_inverse=True, return_counts=True)
    boundary = counts[inverse.ravel()] == 1
    return np.tile(np.arange(len(faces)), 3)[boundary], edges[boundary]


class _Decimator:
    """Half-edge-collapse state of one mesh; ``run(target)`` collapses down to ``target``."""

    def __init__(self, points: np.ndarray, faces: np.ndarray):
        self.points = points
        self.hom = np.concatenate([points, np.ones((len(points), 1))], axis=1)
        self.faces = faces.copy()
        self.face_alive = np.ones(len(faces), bool)
        self.alive = np.ones(len(points), bool)
        self.merged_into = np.arange(len(points))
        self.stamp = np.zeros(len(points), np.int64)
        self.vf: list[set[int]] = [set() for _ in range(len(points))]
        for f, tri in enumerate(faces.tolist()):
            for w in tri:
                self.vf[w].add(f)
        self.quadrics = _face_quadrics(points, faces)
        tri = points[faces]
        area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        self.length_weight = LENGTH_WEIGHT * area.mean()
        self.boundary = np.zeros(len(points), bool)
        self.boundary[_boundary_edges(faces)[1].ravel()] = True
        self.heap: list[tuple[float, int, int, int, int]] = []

    def neighbours(self, w: int) -> set[int]:
        out = set(self.faces[list(self.vf[w])].ravel().tolist()) if self.vf[w] else set()
        out.discard(w)
        return out

    def push(self, pairs: list[tuple[int, int]]) -> None:
        if not pairs:
            return
        us, vs = np.array(pairs).T
        q = self.quadrics[us] + self.quadrics[vs]
        p = self.hom[vs]
        cost = np.einsum("ni,nij,nj->n", p, q, p)
        cost += self.length_weight * ((self.points[us] - self.points[vs]) ** 2).sum(1)
        st = self.stamp
        for c, u, v in zip(cost.tolist(), us.tolist(), vs.tolist()):
            heapq.heappush(self.heap, (c, u, v, int(st[u]), int(st[v])))

    def push_all(self) -> None:
        pairs = []
        for u in np.flatnonzero(self.alive).tolist():
            pairs.extend((u, v) for v in self.neighbours(u))
        self.heap = []
        self.push(pairs)

    def valid(self, u: int, v: int, cos_limit: float, min_quality: float) -> bool:
        shared = self.vf[u] & self.vf[v]
        if not shared or (self.boundary[u] and len(shared) != 1):
            return False  # no longer an edge, or it would move / pinch a boundary
        opposite = set(self.faces[list(shared)].ravel().tolist()) - {u, v}
        if self.neighbours(u) & self.neighbours(v) != opposite:
            return False  # link condition: the collapse must keep a 2-manifold
        moved = list(self.vf[u] - shared)
        if not moved:
            return True
        old = self.faces[moved]
        new = np.where(old == u, v, old)
        p_old, p_new = self.points[old], self.points[new]
        n_old = np.cross(p_old[:, 1] - p_old[:, 0], p_old[:, 2] - p_old[:, 0])
        n_new = np.cross(p_new[:, 1] - p_new[:, 0], p_new[:, 2] - p_new[:, 0])
        len_old, len_new = np.linalg.norm(n_old, axis=1), np.linalg.norm(n_new, axis=1)
        if (len_new <= 1e-14).any():
            return False
        if ((n_old * n_new).sum(1) <= cos_limit * len_old * len_new).any():
            return False
        sq = sum(((p_new[:, i] - p_new[:, (i + 1) % 3]) ** 2).sum(1) for i in range(3))
        quality = 2.0 * np.sqrt(3.0) * len_new / np.maximum(sq, 1e-30)  # 1 for equilateral
        return bool((quality >= min_quality).all())

    def collapse(self, u: int, v: int) -> None:
        shared = self.vf[u] & self.vf[v]
        for f in shared:
            self.face_alive[f] = False
            for w in self.faces[f].tolist():
                self.vf[w].discard(f)
        for f in self.vf[u]:
            self.faces[f][self.faces[f] == u] = v
            self.vf[v].add(f)
        self.vf[u] = set()
        self.alive[u] = False
        self.merged_into[u] = v
        self.quadrics[v] += self.quadrics[u]
        ring = self.neighbours(v) | {v}
        pairs = set()
        for a in ring:
            self.stamp[a] += 1
        for a in ring:
            for b in self.neighbours(a):
                pairs.add((a, b))
                pairs.add((b, a))
        self.push(sorted(pairs))

    def run(self, target: int) -> None:
        count = int(self.alive.sum())
        for cos_limit, min_quality in PASSES:
            self.push_all()
            while count > target and self.heap:
                _, u, v, su, sv = heapq.heappop(self.heap)
                if not (self.alive[u] and self.alive[v]) or self.stamp[u] != su or self.stamp[v] != sv:
                    continue
                if self.valid(u, v, cos_limit, min_quality):
                    self.collapse(u, v)
                    count -= 1
            if count <= target:
                return

    def result(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """keep (Vc,) sorted fine ids, coarse faces (Fc, 3), rep (Vf,) coarse id of each fine vertex."""
        keep = np.flatnonzero(self.alive)
        remap = -np.ones(len(self.points), np.int64)
        remap[keep] = np.arange(len(keep))
        root = self.merged_into.copy()
        while True:  # follow the collapse chains to a surviving vertex
            nxt = root[root]
            if np.array_equal(nxt, root):
                break
            root = nxt
        return keep, remap[self.faces[self.face_alive]], remap[root]


# ----------------------------------------------------------------------------- up-sampling


def _closest_on_triangles(p: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Squared distance (N,) and barycentrics (N, 3) of the closest points of p (N, 3) on tri (N, 3, 3)."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    e1, e2, d = b - a, c - a, p - a
    m11, m12, m22 = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
    r1, r2 = (d * e1).sum(1), (d * e2).sum(1)
    det = np.maximum(m11 * m22 - m12 * m12, 1e-30)
    s = (m22 * r1 - m12 * r2) / det
    t = (m11 * r2 - m12 * r1) / det
    cands = [np.stack([1 - s - t, s, t], axis=1)]
    inside = (s >= 0) & (t >= 0) & (s + t <= 1)
    for i, j in ((0, 1), (1, 2), (2, 0)):  # closest points on the three edges
        seg = tri[:, j] - tri[:, i]
        lam = np.clip(((p - tri[:, i]) * seg).sum(1) / np.maximum((seg * seg).sum(1), 1e-30), 0, 1)
        bary = np.zeros((len(p), 3))
        bary[:, i], bary[:, j] = 1 - lam, lam
        cands.append(bary)
    best_d = np.full(len(p), np.inf)
    best_b = np.zeros((len(p), 3))
    for k, bary in enumerate(cands):
        q = np.einsum("nk,nkc->nc", bary, tri)
        dist = ((q - p) ** 2).sum(1)
        if k == 0:
            dist = np.where(inside, dist, np.inf)
        better = dist < best_d
        best_d = np.where(better, dist, best_d)
        best_b[better] = bary[better]
    return best_d, best_b


def _upsample_weights(points: np.ndarray, keep: np.ndarray, coarse_faces: np.ndarray,
                      rep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Vf, 3) int64 coarse ids and (Vf, 3) float32 barycentric weights of each fine vertex."""
    vc = len(keep)
    vert_faces: list[set[int]] = [set() for _ in range(vc)]
    for f, tri in enumerate(coarse_faces.tolist()):
        for w in tri:
            vert_faces[w].add(f)
    # Candidates: the coarse faces within the 1-ring of the vertex a fine vertex merged into.
    candidates = []
    for r in range(vc):
        ring = set(coarse_faces[list(vert_faces[r])].ravel().tolist())
        candidates.append(sorted(set().union(*(vert_faces[w] for w in ring))))
    width = max(len(c) for c in candidates)
    cand = np.array([c + [c[0]] * (width - len(c)) for c in candidates], np.int64)
    fine_cand = cand[rep]  # (Vf, width)
    tri_ids = coarse_faces[fine_cand]  # (Vf, width, 3)
    coarse_pts = points[keep]
    vf = len(points)
    dist, bary = _closest_on_triangles(np.repeat(points, width, axis=0), coarse_pts[tri_ids.reshape(-1, 3)])
    best = dist.reshape(vf, width).argmin(1)
    idx = tri_ids[np.arange(vf), best]
    weight = bary.reshape(vf, width, 3)[np.arange(vf), best]
    weight = np.clip(weight, 0, None)
    weight /= weight.sum(1, keepdims=True)
    # Kept vertices copy their coarse value exactly.
    idx[keep] = np.arange(vc)[:, None]
    weight[keep] = (1.0, 0.0, 0.0)
    return idx.astype(np.int64), weight.astype(np.float32)


# ----------------------------------------------------------------------------- spirals


def _ordered_rings(faces: np.ndarray, vertex_count: int) -> list[list[int]]:
    """Each vertex's 1-ring in the rotational order of the (consistently oriented) faces."""
    nxt: list[dict[int, int]] = [dict() for _ in range(vertex_count)]
    for a, b, c in faces.tolist():
        nxt[a][b], nxt[b][c], nxt[c][a] = c, a, b
    rings = []
    for v in range(vertex_count):
        links = nxt[v]
        if not links:
            rings.append([])
            continue
        targets = set(links.values())
        starts = sorted(set(links) - targets)  # boundary vertex: the fan starts where nothing leads in
        ring: list[int] = []
        seen: set[int] = set()
        for start in starts + sorted(links):
            w = start
            while w is not None and w not in seen:
                seen.add(w)
                ring.append(w)
                w = links.get(w)
        rings.append(ring)
    return rings


def spirals(faces: np.ndarray, vertex_count: int, length: int = 9) -> np.ndarray:
    """(V, length) int64 spirals: the vertex, its 1-ring in rotational order, the 2-ring, ...

    Each ring vertex adds its unseen neighbours in its own rotational order starting after the
    centre direction. Too-short spirals (tiny components) repeat their sequence cyclically.
    """
    rings = _ordered_rings(faces, vertex_count)
    out = np.empty((vertex_count, length), np.int64)
    for v in range(vertex_count):
        seq, seen, frontier = [v], {v}, [v]
        while len(seq) < length and frontier:
            new_frontier = []
            for w in frontier:
                ring = rings[w]
                if len(seq) > 1 and seq[0] in ring:  # rotate to start just after the centre
                    k = ring.index(seq[0])
                    ring = ring[k + 1:] + ring[:k + 1]
                for n in ring:
                    if n not in seen:
                        seen.add(n)
                        seq.append(n)
                        new_frontier.append(n)
            frontier = new_frontier
        seq = seq[:length]
        out[v] = [seq[i % len(seq)] for i in range(length)]
    return out


# ----------------------------------------------------------------------------- building


def build_component_hierarchy(vertices: np.ndarray, faces: np.ndarray, levels: int = 4,
                              factor: int = 4, spiral_length: int = 9) -> ComponentHierarchy:
    """Decimate one component (vertices (V, 3) m, faces (F, 3)) ``levels`` times by ``factor``."""
    points = np.asarray(vertices, np.float64)
    level_faces = [np.asarray(faces, np.int64)]
    counts, keeps, up_idx, up_w = [len(points)], [], [], []
    for _ in range(levels):
        dec = _Decimator(points, level_faces[-1])
        dec.run(max(int(np.ceil(len(points) / factor)), 4))
        keep, coarse_faces, rep = dec.result()
        idx, w = _upsample_weights(points, keep, coarse_faces, rep)
        keeps.append(keep)
        up_idx.append(idx)
        up_w.append(w)
        level_faces.append(coarse_faces)
        counts.append(len(keep))
        points = points[keep]
    spir = [spirals(f, n, spiral_length) for f, n in zip(level_faces, counts)]
    return ComponentHierarchy(counts, level_faces, keeps, up_idx, up_w, spir)


def wrap_faces(faces: np.ndarray, e_vertex_mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Faces (F', 3) of the wrap without E reindexed to its vertices, and those vertices' skin ids."""
    outside = ~np.asarray(e_vertex_mask, bool)
    ids = np.flatnonzero(outside)
    remap = -np.ones(len(outside), np.int64)
    remap[ids] = np.arange(len(ids))
    return remap[faces[outside[faces].all(axis=1)]], ids


def build_hierarchy(skin_vertices: np.ndarray, faces: np.ndarray, e_vertex_mask: np.ndarray,
                    levels: int = 4, factor: int = 4, spiral_length: int = 9) -> Hierarchy:
    """Both components from the skin (V, 3) m; the wrap part uses the skin positions outside E."""
    skin = build_component_hierarchy(skin_vertices, faces, levels, factor, spiral_length)
    wfaces, ids = wrap_faces(faces, e_vertex_mask)
    wrap = build_component_hierarchy(np.asarray(skin_vertices)[ids], wfaces, levels, factor, spiral_length)
    return Hierarchy(skin, wrap, ids)


def cache_key(faces: np.ndarray, e_vertex_mask: np.ndarray, levels: int, factor: int,
              spiral_length: int) -> str:
    """sha256 of the topology, region E and parameters (positions are a fixed template)."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(faces, np.int64).tobytes())
    h.update(np.ascontiguousarray(e_vertex_mask, bool).tobytes())
    h.update(f"v{FORMAT_VERSION}-{levels}-{factor}-{spiral_length}".encode())
    return h.hexdigest()


def _to_arrays(hier: Hierarchy) -> dict[str, np.ndarray]:
    out = {"wrap_to_skin": hier.wrap_to_skin}
    for name in ("skin", "wrap"):
        comp: ComponentHierarchy = getattr(hier, name)
        out[f"{name}/vertex_counts"] = np.asarray(comp.vertex_counts, np.int64)
        for field in ("faces", "keep", "up_idx", "up_weight", "spirals"):
            for level, arr in enumerate(getattr(comp, field)):
                out[f"{name}/{field}/{level}"] = arr
    return out


def _from_arrays(data) -> Hierarchy:
    comps = {}
    for name in ("skin", "wrap"):
        counts = [int(c) for c in data[f"{name}/vertex_counts"]]
        levels = len(counts) - 1
        fields = {f: [data[f"{name}/{f}/{l}"] for l in range(levels + (f in ("faces", "spirals")))]
                  for f in ("faces", "keep", "up_idx", "up_weight", "spirals")}
        comps[name] = ComponentHierarchy(counts, **fields)
    return Hierarchy(comps["skin"], comps["wrap"], data["wrap_to_skin"])


def load_or_build_hierarchy(cache_dir: str | os.PathLike, skin_vertices: np.ndarray, faces: np.ndarray,
                            e_vertex_mask: np.ndarray, levels: int = 4, factor: int = 4,
                            spiral_length: int = 9) -> Hierarchy:
    """``build_hierarchy`` cached in ``cache_dir/hierarchy-<sha256>.npz`` (written atomically)."""
    key = cache_key(faces, e_vertex_mask, levels, factor, spiral_length)
    path = Path(cache_dir) / f"hierarchy-{key[:32]}.npz"
    if path.exists():
        with np.load(path) as data:
            return _from_arrays(data)
    hier = build_hierarchy(skin_vertices, faces, e_vertex_mask, levels, factor, spiral_length)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz")
    os.close(fd)
    try:
        np.savez(tmp, **_to_arrays(hier))
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return hier
