"""Mesh primitives for the procedural skeleton, and skin queries (ray hits, signed depth).

Primitives return ``(vertices (n, 3) float64 m, faces (m, 3) int64)`` closed, outward-oriented
triangle meshes: tubes swept along a polyline with a radius profile (open ends capped by
hemispherical domes, or closed loops as tori), star-shaped surfaces (ellipsoids, curved plates)
and x-mirroring with the winding fixed. ``SkinQuery`` answers, for a watertight skin, the
first hit distance of rays and the signed depth of points (positive inside), exactly, with
Baerentzen-Aanaes pseudo-normals for the sign; it needs only numpy and scipy.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

Mesh = tuple[np.ndarray, np.ndarray]


def normalize(v: np.ndarray) -> np.ndarray:
    """Unit vectors along the last axis (zero vectors stay zero)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def _grid_faces(rows: int, cols: int, wrap_rows: bool) -> np.ndarray:
    """Quads of a (rows, cols) vertex grid, columns wrapping; rows wrap if ``wrap_rows``."""
    r = np.arange(rows if wrap_rows else rows - 1)[:, None]
    c = np.arange(cols)[None, :]
    a = r * cols + c
    b = r * cols + (c + 1) % cols
    d = ((r + 1) % rows) * cols + c
    e = ((r + 1) % rows) * cols + (c + 1) % cols
    return np.concatenate([np.stack([a, b, e], -1).reshape(-1, 3),
                           np.stack([a, e, d], -1).reshape(-1, 3)])


def _frames(path: np.ndarray, up: np.ndarray | None, closed: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Parallel-transport frames (tangent, u, v), each (K, 3), along a polyline."""
    if closed:
        tan = normalize(np.roll(path, -1, 0) - np.roll(path, 1, 0))
    else:
        tan = normalize(np.gradient(path, axis=0))
    ref = np.asarray(up, float) if up is not None else np.array([0.0, 0.0, 1.0])
    if abs(np.dot(ref, tan[0])) > 0.95:
        ref = np.array([1.0, 0.0, 0.0]) if abs(tan[0, 0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.empty_like(path)
    u[0] = normalize(ref - np.dot(ref, tan[0]) * tan[0])
    for i in range(1, len(path)):
        w = u[i - 1] - np.dot(u[i - 1], tan[i]) * tan[i]
        u[i] = normalize(w)
    if up is not None and not closed:  # keep the requested orientation all along
        blend = normalize(np.asarray(up, float)[None] - np.sum(up * tan, 1, keepdims=True) * tan)
        ok = np.linalg.norm(np.cross(tan, np.asarray(up, float)[None]), axis=1) > 0.3
        u[ok] = blend[ok]
    v = np.cross(tan, u)
    return tan, u, v


def tube(path: np.ndarray, radii: np.ndarray, n_around: int = 16, up: np.ndarray | None = None,
         closed: bool = False, cap_rings: int = 3) -> Mesh:
    """Sweep a circle/ellipse along ``path`` (K, 3) m with ``radii`` (K,) or (K, 2) m.

    Radii (K, 2) are the semi-axes along the frame's u (from ``up``) and v. Open tubes get
    hemispherical end domes; ``closed`` makes a torus-like loop.
    """
    path = np.asarray(path, float)
    r = np.asarray(radii, float)
    r = np.stack([r, r], -1) if r.ndim == 1 else r
    tan, u, v = _frames(path, up, closed)
    a = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    ca, sa = np.cos(a), np.sin(a)
    rings = (path[:, None] + r[:, None, 0:1] * ca[None, :, None] * u[:, None]
             + r[:, None, 1:2] * sa[None, :, None] * v[:, None])
    if closed:
        verts = rings.reshape(-1, 3)
        return verts, _grid_faces(len(path), n_around, True)
    # domes: rings shrinking as cos, advancing along the tangent as sin
    front, back = [], []
    for k in range(1, cap_rings + 1):
        t = k / (cap_rings + 1) * np.pi / 2
        for end, store, sign in ((0, front, -1.0), (-1, back, 1.0)):
            c = path[end] + sign * tan[end] * np.sin(t) * r[end].mean() * 0.8
            ring = (c + np.cos(t) * (r[end, 0] * ca[:, None] * u[end] + r[end, 1] * sa[:, None] * v[end]))
            store.append(ring)
    all_rings = np.concatenate([np.array(front[::-1]).reshape(-1, n_around, 3), rings,
                                np.array(back).reshape(-1, n_around, 3)])
    n_r = len(all_rings)
    verts = np.concatenate([all_rings.reshape(-1, 3),
                            [path[0] - tan[0] * r[0].mean() * 0.8, path[-1] + tan[-1] * r[-1].mean() * 0.8]])
    return verts, orient_outward(verts, _capped_grid_faces(n_r, n_around))


def _capped_grid_faces(rows: int, around: int) -> np.ndarray:
    """Faces of `rows` closed rings of `around` vertices, closed by two apex vertices stored
    after the rings (first ring's apex, then the last ring's)."""
    faces = _grid_faces(rows, around, False)
    first_apex, last_apex = rows * around, rows * around + 1
    c = np.arange(around)
    cap0 = np.stack([np.full(around, first_apex), (c + 1) % around, c], -1)
    last = (rows - 1) * around
    cap1 = np.stack([np.full(around, last_apex), last + c, last + (c + 1) % around], -1)
    return np.concatenate([faces, cap0, cap1])


def star_surface(center: np.ndarray, frame: np.ndarray, fn, n_lat: int = 12, n_lon: int = 20) -> Mesh:
    """Closed genus-0 surface: unit-sphere directions d (n, 3) mapped by ``fn(d) -> (n, 3)``
    local offsets, placed at ``center`` with ``frame`` (3, 3) columns as local axes."""
    th = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    ph = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    d = np.stack([np.sin(th)[:, None] * np.cos(ph)[None], np.sin(th)[:, None] * np.sin(ph)[None],
                  np.cos(th)[:, None] * np.ones_like(ph)[None]], -1).reshape(-1, 3)
    d = np.concatenate([d, [[0, 0, 1.0], [0, 0, -1.0]]])
    local = fn(d)
    verts = np.asarray(center, float) + local @ np.asarray(frame, float).T
    return verts, orient_outward(verts, _capped_grid_faces(n_lat - 1, n_lon))


def ellipsoid(center: np.ndarray, radii, frame: np.ndarray | None = None, n_lat: int = 10,
              n_lon: int = 16) -> Mesh:
    """Ellipsoid with semi-axes ``radii`` (3,) m along the columns of ``frame``."""
    frame = np.eye(3) if frame is None else frame
    r = np.asarray(radii, float)
    return star_surface(center, frame, lambda d: d * r, n_lat, n_lon)


def frame_from(axis: np.ndarray, up: np.ndarray) -> np.ndarray:
    """(3, 3) frame with columns (e1 from ``up`` orthogonalised, e2, e3 = axis)."""
    e3 = normalize(np.asarray(axis, float))
    e1 = normalize(np.asarray(up, float) - np.dot(up, e3) * e3)
    return np.stack([e1, np.cross(e3, e1), e3], 1)


def signed_volume(verts: np.ndarray, faces: np.ndarray) -> float:
    """Signed enclosed volume (m^3); positive for outward-oriented closed meshes."""
    t = verts[faces]
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)


def orient_outward(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces flipped if the closed mesh has negative signed volume."""
    return faces[:, ::-1].copy() if signed_volume(verts, faces) < 0 else faces


def mirror_x(verts: np.ndarray, faces: np.ndarray) -> Mesh:
    """Mirror through the x = 0 plane, reversing the winding so normals stay outward."""
    return verts * np.array([-1.0, 1.0, 1.0]), faces[:, ::-1].copy()


def smooth_curve(points: np.ndarray, n: int) -> np.ndarray:
    """Catmull-Rom resampling of control points (k, 3) into n points."""
    p = np.asarray(points, float)
    p = np.concatenate([2 * p[:1] - p[1:2], p, 2 * p[-1:] - p[-2:-1]])
    seg = len(p) - 3
    t = np.linspace(0, seg, n, endpoint=True)
    i = np.minimum(t.astype(int), seg - 1)
    s = (t - i)[:, None]
    p0, p1, p2, p3 = p[i], p[i + 1], p[i + 2], p[i + 3]
    return 0.5 * ((2 * p1) + (-p0 + p2) * s + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s ** 2
                  + (-p0 + 3 * p1 - 3 * p2 + p3) * s ** 3)


class SkinQuery:
    """Exact ray hits and signed depth against a watertight triangle mesh (the skin)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        self.v = np.asarray(vertices, float)
        self.f = np.asarray(faces, np.int64)
        tri = self.v[self.f]
        self.tri = tri
        fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        self.fn = normalize(fn)
        self.lo, self.hi = tri.min(1), tri.max(1)
        # angle-weighted vertex pseudo-normals
        vn = np.zeros_like(self.v)
        for k in range(3):
            e1 = normalize(tri[:, (k + 1) % 3] - tri[:, k])
            e2 = normalize(tri[:, (k + 2) % 3] - tri[:, k])
            ang = np.arccos(np.clip(np.einsum("ij,ij->i", e1, e2), -1, 1))
            np.add.at(vn, self.f[:, k], self.fn * ang[:, None])
        self.vn = normalize(vn)
        # edge pseudo-normals: edge k of a face joins corners k and k+1
        e = np.sort(np.stack([self.f, np.roll(self.f, -1, 1)], -1).reshape(-1, 2), 1)
        _, inv = np.unique(e, axis=0, return_inverse=True)
        en = np.zeros((inv.max() + 1, 3))
        np.add.at(en, inv, np.repeat(self.fn, 3, 0))
        self.en = normalize(en)[inv.reshape(-1, 3)]  # (F, 3 edges, 3)
        # vertex -> incident faces, padded with -1
        order = np.argsort(self.f.ravel(), kind="stable")
        vid = self.f.ravel()[order]
        counts = np.bincount(vid, minlength=len(self.v))
        start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        self.vf = -np.ones((len(self.v), counts.max()), np.int64)
        col = np.arange(len(vid)) - start[vid]
        self.vf[vid, col] = order // 3
        self.tree = cKDTree(self.v)
        # surface samples on a barycentric grid, spacing <= 4 mm (cover radius): candidates for exact queries
        edge = np.linalg.norm(tri - np.roll(tri, 1, 1), axis=2).max(1)
        sub = np.maximum(1, np.ceil(edge / 0.004)).astype(int)
        pts, owner = [], []
        for m in np.unique(sub):
            ids = np.where(sub == m)[0]
            i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
            keep = (i + j) <= m
            w = np.stack([i[keep], j[keep]], 1) / m
            w = np.concatenate([1 - w.sum(1, keepdims=True), w], 1)  # (g, 3)
            pts.append(np.einsum("gk,fkd->fgd", w, tri[ids]).reshape(-1, 3))
            owner.append(np.repeat(ids, len(w)))
        self.sample_face = np.concatenate(owner)
        self.samples = np.concatenate(pts)
        self.sample_tree = cKDTree(self.samples)
        self.cover = 0.004

    def ray_hits(self, origins: np.ndarray, dirs: np.ndarray, max_len: float = 0.5) -> np.ndarray:
        """First positive hit distance (n,) m of rays; inf where none within ``max_len``."""
        o = np.atleast_2d(origins).astype(float)
        d = normalize(np.atleast_2d(dirs).astype(float))
        o, d = np.broadcast_arrays(o, d)
        ends = o + d * max_len
        lo, hi = np.minimum(o, ends).min(0), np.maximum(o, ends).max(0)
        cand = np.where(np.all(self.hi >= lo, 1) & np.all(self.lo <= hi, 1))[0]
        out = np.full(len(o), np.inf)
        tri = self.tri[cand]
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        step = max(1, int(4e6 // max(len(cand), 1)))
        for s in range(0, len(o), step):
            oo, dd = o[s:s + step, None], d[s:s + step, None]
            p = np.cross(dd, e2[None])
            det = np.einsum("rtk,tk->rt", p, e1)
            inv = 1.0 / np.where(np.abs(det) > 1e-14, det, np.inf)
            tv = oo - tri[None, :, 0]
            uu = np.einsum("rtk,rtk->rt", tv, p) * inv
            q = np.cross(tv, e1[None])
            vv = np.einsum("rtk,rtk->rt", np.broadcast_to(dd, q.shape), q) * inv
            tt = np.einsum("rtk,tk->rt", q, e2) * inv
            ok = (uu >= 0) & (vv >= 0) & (uu + vv <= 1) & (tt > 1e-9) & (tt <= max_len)
            out[s:s + step] = np.where(ok, tt, np.inf).min(1) if len(cand) else np.inf
        return out

    def closest(self, points: np.ndarray, exact_within: float = 0.03) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Signed depth (n,) m (positive inside), closest skin points (n, 3) and pseudo-normals.

        Exact for points closer than ``exact_within`` m to the skin: candidate triangles are
        those of the surface samples within (upper bound + sample cover radius) of the point.
        """
        p = np.asarray(points, float)
        n = len(p)
        ds, js = self.sample_tree.query(p, k=2)
        _, nv = self.tree.query(p, k=1)
        cand = np.concatenate([self.sample_face[js], self.vf[nv]], 1)
        d2, cp, nrm = self._point_tri(p, cand)
        best = np.argmin(d2, 1)
        r = np.arange(n)
        dist, cpt, cn = np.sqrt(d2[r, best]), cp[r, best], nrm[r, best]
        lower = ds[:, 0] - self.cover
        self.last_todo = int(np.sum((dist - lower > 1e-5) & (lower < exact_within)))
        todo = np.where((dist - lower > 1e-5) & (lower < exact_within))[0]
        if len(todo):
            balls = self.sample_tree.query_ball_point(p[todo], dist[todo] + self.cover)
            lens = np.array([len(b) for b in balls])
            pid = np.repeat(todo, lens)
            fid = self.sample_face[np.concatenate(balls).astype(np.int64)]
            key = np.unique(pid * len(self.f) + fid)
            pid, fid = key // len(self.f), key % len(self.f)
            for s in range(0, len(pid), 400000):
                pp, ff = pid[s:s + 400000], fid[s:s + 400000]
                e2, ecp, enr = self._point_tri(p[pp], ff[:, None])
                e = np.sqrt(e2[:, 0])
                order = np.lexsort((e, pp))
                pp_o = pp[order]
                first = np.concatenate([[True], pp_o[1:] != pp_o[:-1]])
                sel = order[first]
                tgt = pp[sel]
                better = e[sel] < dist[tgt]
                tgt, sel = tgt[better], sel[better]
                dist[tgt], cpt[tgt], cn[tgt] = e[sel], ecp[sel, 0], enr[sel, 0]
        sign = np.sign(np.einsum("ij,ij->i", p - cpt, cn))
        return -sign * dist, cpt, cn

    def signed_depth(self, points: np.ndarray, exact_within: float = 0.03) -> np.ndarray:
        """Depth (n,) m of points beneath the skin: positive inside, negative outside (exact
        below ``exact_within``, an upper bound above it)."""
        return self.closest(points, exact_within)[0]

    def surely_deeper(self, points: np.ndarray, depth: float) -> np.ndarray:
        """(n,) bool: points certainly inside and deeper than ``depth`` m (cheap test: far from
        every surface sample and behind the nearest sample's face)."""
        ds, js = self.sample_tree.query(points, k=1)
        behind = np.einsum("ij,ij->i", points - self.samples[js], self.fn[self.sample_face[js]]) < 0
        return (ds - self.cover > depth) & behind

    def _point_tri(self, q: np.ndarray, cand: np.ndarray):
        valid = cand >= 0
        cf = np.where(valid, cand, 0)
        tri = self.tri[cf]  # (n, c, 3, 3)
        qq = q[:, None]
        best_d = np.full(cf.shape, np.inf)
        best_p = np.zeros(cf.shape + (3,))
        best_n = np.zeros(cf.shape + (3,))
        fnrm = self.fn[cf]
        # face interior
        a = tri[..., 0, :]
        proj = qq - np.sum((qq - a) * fnrm, -1, keepdims=True) * fnrm
        inside = np.ones(cf.shape, bool)
        for i0, i1 in ((0, 1), (1, 2), (2, 0)):
            ei = tri[..., i1, :] - tri[..., i0, :]
            inside &= np.sum(np.cross(ei, proj - tri[..., i0, :]) * fnrm, -1) >= 0
        dp = np.sum((qq - proj) ** 2, -1)
        sel = inside & (dp < best_d)
        best_d[sel], best_p[sel], best_n[sel] = dp[sel], proj[sel], fnrm[sel]
        # edges and vertices
        corner_ids = self.f[cf]
        for k in range(3):
            p0, p1 = tri[..., k, :], tri[..., (k + 1) % 3, :]
            e = p1 - p0
            t = np.clip(np.sum((qq - p0) * e, -1) / np.maximum(np.sum(e * e, -1), 1e-20), 0, 1)
            pt = p0 + t[..., None] * e
            dd = np.sum((qq - pt) ** 2, -1)
            nrm = np.where((t <= 0)[..., None], self.vn[corner_ids[..., k]],
                           np.where((t >= 1)[..., None], self.vn[corner_ids[..., (k + 1) % 3]],
                                    self.en[cf, k]))
            sel = dd < best_d - 1e-18
            best_d[sel], best_p[sel], best_n[sel] = dd[sel], pt[sel], nrm[sel]
        best_d[~valid] = np.inf
        return best_d, best_p, best_n


def push_inside(query: SkinQuery, verts: np.ndarray, min_depth, iterations: int = 12) -> np.ndarray:
    """Move vertices shallower than ``min_depth`` m (scalar or (n,)) inward along the skin
    normal until they are at least that deep (a safety net: the bones are built to fit)."""
    v = verts.copy()
    md = np.broadcast_to(np.asarray(min_depth, float), (len(v),))
    idx = np.where(~query.surely_deeper(v, float(md.max()) + 0.002))[0]
    for _ in range(iterations):
        depth, cp, nrm = query.closest(v[idx], exact_within=float(md.max()) + 0.002)
        bad = depth < md[idx]
        if not bad.any():
            break
        idx, nrm, depth = idx[bad], nrm[bad], depth[bad]
        v[idx] = v[idx] - nrm * (md[idx] + 0.0008 - depth)[:, None]
    return v


def thick_sheet(mid: np.ndarray, thickness: np.ndarray) -> Mesh:
    """Closed plate around a mid-surface grid ``mid`` (nu, nv, 3) m, ``thickness`` (nu, nv) m."""
    nu, nv, _ = mid.shape
    nrm = normalize(np.cross(np.gradient(mid, axis=0), np.gradient(mid, axis=1)))
    half = (np.asarray(thickness, float) / 2.0)[..., None]
    verts = np.concatenate([(mid + nrm * half).reshape(-1, 3), (mid - nrm * half).reshape(-1, 3)])
    idx_t = np.arange(nu * nv).reshape(nu, nv)
    idx_b = idx_t + nu * nv

    def quads(g: np.ndarray, flip: bool) -> np.ndarray:
        a, b, c, d = g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]
        f = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
        return f[:, ::-1] if flip else f

    ring = np.concatenate([idx_t[:, 0], idx_t[-1, 1:], idx_t[-2::-1, -1], idx_t[0, -2:0:-1]])
    ring_b = ring + nu * nv
    side = np.concatenate([np.stack([ring, np.roll(ring, -1), np.roll(ring_b, -1)], -1),
                           np.stack([ring, np.roll(ring_b, -1), ring_b], -1)])
    sheets = np.concatenate([quads(idx_t, False), quads(idx_b, True)])
    faces = np.concatenate([sheets, side])
    if not is_consistent(faces):  # the side strip must follow the sheets' winding
        faces = np.concatenate([sheets, side[:, ::-1]])
    return verts, orient_outward(verts, faces)


def is_consistent(faces: np.ndarray) -> bool:
    """True if every directed edge appears once (consistent winding of a closed mesh)."""
    e = np.stack([faces, np.roll(faces, -1, 1)], -1).reshape(-1, 2)
    return len(np.unique(e, axis=0)) == len(e)


def profile(t: np.ndarray, shaft: float, prox: float, dist: float, w_prox: float = 0.12,
            w_dist: float = 0.12) -> np.ndarray:
    """Long-bone radius (len(t),) m along t in [0, 1]: shaft radius flaring to ``prox`` and
    ``dist`` end radii over gaussian widths (fractions of the length)."""
    t = np.asarray(t, float)
    return shaft + (prox - shaft) * np.exp(-(t / w_prox) ** 2) + (dist - shaft) * np.exp(-((1 - t) / w_dist) ** 2)
