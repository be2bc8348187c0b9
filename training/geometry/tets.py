"""The soft-tissue tet mesh: prisms between wrap and skin faces, three tets each (Section 3.2).

The tissue between a wrap face and its skin face is cut into L stacked prisms (``layers``) by
L - 1 interior layers, placed at k/L of the way from each skin vertex to its wrap vertex. The
paper uses one prism; a prism 3-5 cm tall over a 1 cm face inverts a tet when the skin slides
by about one face width over the wrap (groin, armpit, under the breasts), and L prisms each see
1/L of that slide against the same face width.

Vertices of the tet mesh are stacked level by level from the skin inward, [skin (V),
interior 1 (V), ..., interior L-1 (V), wrap (V)]: skin vertex i is i, level k's vertex i is
kV + i, wrap vertex i is LV + i. A prism (lower a b c, upper a' b' c') is split by an order
v0, v1, v2 of its corners into (v0 v1 v2 v0'), (v1 v2 v0' v1'), (v2 v0' v1' v2'). Each quad
side then gets the diagonal from the top of the earlier corner to the bottom of the later one.
The order of a face's corners comes from a direction on every mesh edge (the same at every
level), so the two prisms sharing a quad side always agree and the mesh is conforming; a
face's three edge directions must not form a cycle.

The plain rule directs every edge from lower to higher vertex index. With rest points, edges are
re-directed (one edge at a time, greedily) where that raises the smallest tet volume of the
prisms beside it: where the skin slides tangentially over the wrap, one of the six splits of a
prism keeps all three tets positive while the index rule inverts one.

Where the skin also twists over the wrap (anny's blendshapes slide the male upper arm's skin
around the humerus), no split of a straight prism stays positive, however many levels it has.
The interior levels are free of the data, so ``untangle_interior`` moves them there, and only
there, until every tet has a small positive volume.
"""
from __future__ import annotations

import numpy as np

_EDGE_CORNERS = ((0, 1), (1, 2), (2, 0))
_ROTATIONS = np.array([[0, 1, 2], [1, 2, 0], [2, 0, 1]])


def prism_tets(faces: np.ndarray, vertex_count: int, rest_points: np.ndarray | None = None,
               layers: int = 1, passes: int = 6, candidates: int = 3000) -> np.ndarray:
    """(3LF, 4) tets of the L = `layers` stacked prisms over `faces` (vertex numbering in the
    module docstring).

    Tets are ordered face by face, then level by level from the skin (tet 3Lf + 3l + k belongs
    to face f and level l), and each is oriented so that its signed volume is positive when the
    skin lies outside the wrap along the face normal. rest_points ((L + 1)V, 3), as
    ``stack_layers`` gives them: choose the split on them (see module docstring); `candidates`
    prisms of smallest volume are revisited in each of at most `passes` passes.
    """
    edge_count, face_edges, low_first = _face_edges(faces)
    forward = np.ones(edge_count, bool)  # edge runs from its lower to its higher index
    if rest_points is not None:
        forward = _optimized_directions(faces, vertex_count, layers, rest_points, face_edges,
                                        low_first, forward, passes, candidates)
    orders = _corner_orders(face_edges, low_first, forward)
    assert (orders >= 0).all(), "edge directions form a cycle on a face"
    return _tets(faces, orders, vertex_count, layers).reshape(-1, 4)


def _face_edges(faces: np.ndarray) -> tuple[int, np.ndarray, np.ndarray]:
    """The number of unique edges E, each face's edges (F, 3) as ids < E in _EDGE_CORNERS order,
    and whether the face's first corner of that edge has the lower index (F, 3)."""
    pairs = np.stack([faces[:, list(c)] for c in _EDGE_CORNERS], 1)  # (F, 3, 2)
    edges, inverse = np.unique(np.sort(pairs, -1).reshape(-1, 2), axis=0, return_inverse=True)
    return len(edges), inverse.reshape(-1, 3), pairs[..., 0] < pairs[..., 1]


def _corner_orders(face_edges: np.ndarray, low_first: np.ndarray, forward: np.ndarray) -> np.ndarray:
    """(F, 3) local corner positions in split order v0, v1, v2; rows of -1 where the face's
    edge directions form a cycle."""
    first_precedes = low_first == forward[face_edges]  # (F, 3): corner i of edge k comes first
    precedes = np.zeros((len(face_edges), 3), int)  # how many corners each corner comes before
    for k, (i, j) in enumerate(_EDGE_CORNERS):
        precedes[:, i] += first_precedes[:, k]
        precedes[:, j] += ~first_precedes[:, k]
    orders = np.argsort(-precedes, axis=1, kind="stable")
    cyclic = (np.sort(precedes, 1) != [0, 1, 2]).any(1)
    orders[cyclic] = -1
    return orders


def _tets(faces: np.ndarray, orders: np.ndarray, vertex_count: int, layers: int) -> np.ndarray:
    """(F, L, 3, 4) positively oriented tets for the given corner orders."""
    v0, v1, v2 = np.take_along_axis(faces, orders, 1).T
    levels = []
    for level in range(layers):
        top = lambda v, level=level: v + level * vertex_count  # toward the skin
        bottom = lambda v, level=level: v + (level + 1) * vertex_count  # toward the wrap
        levels.append(np.stack([
            np.stack([bottom(v0), bottom(v1), bottom(v2), top(v0)], 1),
            np.stack([bottom(v1), bottom(v2), top(v0), top(v1)], 1),
            np.stack([bottom(v2), top(v0), top(v1), top(v2)], 1),
        ], 1))
    tets = np.stack(levels, 1)
    # The outward triangle in the face's own winding with its apex above has negative volume in
    # the convention of tet_signed_volumes; an even reordering keeps that winding, so swap there.
    even = (orders[:, None, :] == _ROTATIONS[None]).all(-1).any(-1)
    tets[even] = tets[even][..., [1, 0, 2, 3]]
    return tets


def _smallest_volumes(faces, vertex_count, layers, points, face_edges, low_first, forward, which):
    """Smallest tet volume of each face's prism stack in `which` (−inf where the split would
    be cyclic)."""
    orders = _corner_orders(face_edges[which], low_first[which], forward)
    result = np.full(len(which), -np.inf)
    ok = orders[:, 0] >= 0
    tets = _tets(faces[which][ok], orders[ok], vertex_count, layers).reshape(-1, 4)
    result[ok] = tet_signed_volumes(points, tets).reshape(-1, 3 * layers).min(1)
    return result


def best_split_smallest_volumes(faces: np.ndarray, vertex_count: int, points: np.ndarray,
                                layers: int = 1) -> np.ndarray:
    """Per face (F,), the smallest tet volume of its prism stack under the best of the six
    corner orders, each prism split on its own (ignoring its neighbours). Where this is <= 0,
    no split of the conforming mesh can keep that prism positive."""
    best = np.full(len(faces), -np.inf)
    for order in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
        orders = np.tile(order, (len(faces), 1))
        tets = _tets(faces, orders, vertex_count, layers).reshape(-1, 4)
        best = np.maximum(best, tet_signed_volumes(points, tets).reshape(-1, 3 * layers).min(1))
    return best


def _optimized_directions(faces, vertex_count, layers, points, face_edges, low_first, forward,
                          passes, candidates):
    forward = forward.copy()
    edge_faces = [[] for _ in range(forward.size)]
    for face, edges in enumerate(face_edges):
        for edge in edges:
            edge_faces[edge].append(face)
    everything = np.arange(len(faces))
    smallest = _smallest_volumes(faces, vertex_count, layers, points, face_edges, low_first, forward,
                                 everything)
    for _ in range(passes):
        changed = 0
        for face in np.argsort(smallest)[:candidates]:
            for edge in face_edges[face]:
                beside = np.array(edge_faces[edge])
                forward[edge] = ~forward[edge]
                after = _smallest_volumes(faces, vertex_count, layers, points, face_edges, low_first,
                                          forward, beside)
                if after.min() > smallest[beside].min():
                    smallest[beside] = after
                    changed += 1
                else:
                    forward[edge] = ~forward[edge]
        if not changed:
            break
    return forward


def tet_signed_volumes(points: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Signed volumes (T,) of tets over points (P, 3): det(x1-x4, x2-x4, x3-x4) / 6."""
    x = points[tets]
    edges = x[:, :3] - x[:, 3:4]
    return np.linalg.det(edges) / 6.0


def stack_layers(skin: np.ndarray, wrap: np.ndarray, layers: int = 1) -> np.ndarray:
    """Tet-mesh vertex array of bodies (..., V, 3): [skin; interior levels; wrap], ((L + 1)V, 3),
    level k at skin + (k / L)(wrap - skin)."""
    levels = [skin + (k / layers) * (wrap - skin) for k in range(1, layers)]
    return np.concatenate([skin, *levels, wrap], axis=-2)


def nominal_tet_volumes(points: np.ndarray, tet_faces: np.ndarray, vertex_count: int,
                        layers: int) -> np.ndarray:
    """The volume (T,) each tet would have in an upright prism: the face's mean fiber length
    times the mean of its skin and wrap triangle areas, shared by the prism's 3L tets."""
    skin, wrap = points[:vertex_count], points[layers * vertex_count:]
    area = lambda x: 0.5 * np.linalg.norm(np.cross(x[tet_faces[:, 1]] - x[tet_faces[:, 0]],
                                                   x[tet_faces[:, 2]] - x[tet_faces[:, 0]]), axis=1)
    height = np.linalg.norm(skin[tet_faces] - wrap[tet_faces], axis=-1).mean(1)
    return height * 0.5 * (area(skin) + area(wrap)) / (3 * layers)


def untangle_interior(points: np.ndarray, tets: np.ndarray, movable: np.ndarray,
                      min_volumes: np.ndarray, iterations: int = 3000,
                      relaxation: float = 0.7, rings: int = 2) -> np.ndarray:
    """Points (P, 3) with the `movable` vertices moved until every tet's signed volume is at
    least its `min_volumes` entry; a mesh that already satisfies that comes back unchanged.

    A tet's volume is linear in each of its corners, so each tet below its bound asks its
    movable corners for the smallest joint move that lifts it exactly onto the bound (a
    projection onto a half-space); every vertex takes the mean of what its tets ask, times
    `relaxation`, and the sweep repeats. Only the movable vertices of tets below the bound and
    their movable neighbours through a tet, `rings` deep, take part, so the work is local.
    Returns the best it reached after `iterations` sweeps: the caller counts what is left
    (``tet_signed_volumes``).
    """
    volumes = tet_signed_volumes(points, tets)
    low = volumes < min_volumes
    if not low.any():
        return points
    corners_low = np.unique(tets[low])
    seeds = corners_low[movable[corners_low]]
    region = seeds
    for _ in range(rings):  # the seeds and their neighbours through a tet, `rings` deep
        ring = np.unique(tets[np.isin(tets, region).any(1)])
        region = ring[movable[ring]]
    touched = np.isin(tets, region).any(1)  # every tet a moved vertex touches
    active = tets[touched]
    local_min = min_volumes[touched]
    vertices = np.unique(active)
    local_tets = np.searchsorted(vertices, active)
    free = np.isin(active, region)[:, :, None]
    x_local = points[vertices].copy()
    count = len(x_local)
    for _ in range(iterations):
        x = x_local[local_tets]
        a, b, c, d = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
        volume = np.einsum("ti,ti->t", a - d, _cross(b - d, c - d)) / 6.0
        below = np.flatnonzero(volume < local_min)
        if not len(below):
            break
        a, b, c, d = a[below], b[below], c[below], d[below]
        grads = np.stack([_cross(b - d, c - d), _cross(c - d, a - d), _cross(a - d, b - d)], 1) / 6.0
        grads = np.concatenate([grads, -grads.sum(1, keepdims=True)], 1) * free[below]
        norm2 = (grads ** 2).sum((1, 2))
        lift = (local_min[below] - volume[below]) / np.where(norm2 > 0, norm2, np.inf)
        corners = local_tets[below].ravel()
        asked = (lift[:, None, None] * grads).reshape(-1, 3)
        # Sums in corner order, as np.add.at would add them, at a tenth of its cost.
        moves = np.stack([np.bincount(corners, asked[:, k], count) for k in range(3)], 1)
        counts = np.bincount(corners, minlength=count).astype(float)
        x_local += relaxation * moves / np.maximum(counts, 1)[:, None]
    result = points.copy()
    result[vertices] = x_local
    return result


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u × v of (n, 3) rows: np.cross's own products and differences without its per-call
    axis handling, which the untangling sweeps pay thousands of times."""
    w = np.empty_like(u)
    w[:, 0] = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
    w[:, 1] = u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2]
    w[:, 2] = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return w
