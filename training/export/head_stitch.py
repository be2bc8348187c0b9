"""Head stitching's linear system (Section 6.5), factorized at export for the browser.

After a delta edit the browser puts the scan's own head back and blends it into the edited
body with differential coordinates. The unknowns are the head (region E's component at the top
of the body) and a band of ``band_hops`` rings below it; every vertex just outside the band stays
at the edited body. For the displacement d = x - s from the scan s, each unknown i satisfies

    deg(i) d_i - sum_{j in N(i), j unknown} d_j = sum_{j in N(i), j fixed} d_j,

the graph Laplacian restricted to the unknowns (symmetric positive definite, since every part
of the region touches the fixed ring). The matrix depends on the triangulation only, so it is
factorized here, once, and the browser only back-substitutes (two triangular sweeps per
coordinate and edit).

The factor is sparse: the unknowns are ordered by minimum degree (anny's head is dense: 4,200
skin vertices, 4,326 unknowns with the band; reverse Cuthill-McKee's envelope held 683,727
entries, minimum degree leaves about 105,000), the values are stored as float32 (the
right-hand side is the edit's displacement, centimeters, so float32's relative 6e-8 per entry
stays far below a micrometer) and the row indices as uint16 when they fit.
"""
from __future__ import annotations

import dataclasses
import heapq

import numpy as np

from training.export.bundle_files import b64

BAND_HOPS = 3  # rings of skin below the head that blend the scan's head into the edited neck


@dataclasses.dataclass(frozen=True)
class HeadStitchSystem:
    """The region and the Cholesky factor P A Pᵀ = L Lᵀ of its restricted Laplacian A."""

    unknowns: np.ndarray  # (m,) vertex ids: the head's first (ascending), then the band's
    head_count: int
    order: np.ndarray  # (m,) elimination order: factor row k is unknown order[k]
    column_starts: np.ndarray  # (m + 1,) CSC of L: column k at column_starts[k]:column_starts[k+1]
    rows: np.ndarray  # row of each entry; the diagonal comes first in its column
    values: np.ndarray  # float64 here, float32 in the bundle

    @property
    def nonzeros(self) -> int:
        return int(len(self.values))


def vertex_neighbours(faces: np.ndarray, vertex_count: int) -> list[np.ndarray]:
    """Sorted unique edge neighbours of each vertex of a triangle mesh."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    edges = np.unique(np.concatenate([edges, edges[:, ::-1]]), axis=0)
    starts = np.searchsorted(edges[:, 0], np.arange(vertex_count + 1))
    return [edges[starts[v]:starts[v + 1], 1] for v in range(vertex_count)]


def head_mask(neighbours: list[np.ndarray], e_mask: np.ndarray, skin: np.ndarray) -> np.ndarray:
    """The component of E (edges between E vertices) holding E's highest vertex: in the A-pose
    the hands and feet are E's other components, so the one at the top is the head."""
    head = np.zeros(len(e_mask), bool)
    e_ids = np.flatnonzero(e_mask)
    if not len(e_ids):
        return head
    top = int(e_ids[np.argmax(skin[e_ids, 2])])
    head[top] = True
    stack = [top]
    while stack:
        v = stack.pop()
        for w in neighbours[v]:
            if e_mask[w] and not head[w]:
                head[w] = True
                stack.append(int(w))
    return head


def region_unknowns(neighbours: list[np.ndarray], head: np.ndarray, band_hops: int = BAND_HOPS) -> np.ndarray:
    """The head's vertices, then those at 1..band_hops rings from it, each part ascending."""
    hops = np.full(len(head), -1)
    hops[head] = 0
    frontier = np.flatnonzero(head)
    for hop in range(1, band_hops + 1):
        reached = np.unique(np.concatenate([neighbours[v] for v in frontier])) if len(frontier) else frontier
        frontier = reached[hops[reached] < 0]
        hops[frontier] = hop
    return np.concatenate([np.flatnonzero(hops == 0), np.flatnonzero(hops > 0)]).astype(np.int64)


def restricted_laplacian(neighbours: list[np.ndarray], unknowns: np.ndarray) -> list[dict[int, float]]:
    """Row k of A as {column: value}: deg(i) on the diagonal (the whole mesh's degree), -1 per
    unknown neighbour (fixed neighbours go to the right-hand side)."""
    slot = np.full(len(neighbours), -1)
    slot[unknowns] = np.arange(len(unknowns))
    rows = []
    for k, i in enumerate(unknowns):
        row = {k: float(len(neighbours[i]))}
        for j in neighbours[i]:
            if slot[j] >= 0:
                row[int(slot[j])] = -1.0
        rows.append(row)
    return rows


def minimum_degree_order(rows: list[dict[int, float]]) -> np.ndarray:
    """Elimination order by minimum degree on the explicit elimination graph (ties by index, so
    it is deterministic); small enough here (a few thousand unknowns) to simulate exactly."""
    graph = [set(row) - {k} for k, row in enumerate(rows)]
    eliminated = np.zeros(len(rows), bool)
    heap = [(len(g), k) for k, g in enumerate(graph)]
    heapq.heapify(heap)
    order = []
    while heap:
        degree, k = heapq.heappop(heap)
        if eliminated[k] or degree != len(graph[k]):
            continue
        eliminated[k] = True
        order.append(k)
        clique = graph[k]
        for j in clique:
            graph[j].discard(k)
            graph[j] |= clique - {j}
            heapq.heappush(heap, (len(graph[j]), j))
    return np.asarray(order, np.int64)


def cholesky_columns(rows: list[dict[int, float]], order: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSC lower factor L of P A Pᵀ (P from ``order``): (column_starts, rows, values).

    Dense factorization of the permuted matrix, then its nonzeros: entries outside the fill
    pattern come out exactly 0.0 (sums of products with a zero factor), so dropping zeros keeps
    the sparse factor exact. 4,326 unknowns take about 2 s and 150 MB."""
    m = len(rows)
    rank = np.empty(m, np.int64)
    rank[order] = np.arange(m)
    dense = np.zeros((m, m))
    for k, row in enumerate(rows):
        for j, value in row.items():
            dense[rank[k], rank[j]] = value
    lower = np.linalg.cholesky(dense)  # raises LinAlgError unless positive definite
    starts, entries, values = [0], [], []
    for col in range(m):
        below = np.flatnonzero(lower[col + 1:, col]) + col + 1
        entries.extend([col, *below.tolist()])
        values.extend([lower[col, col], *lower[below, col].tolist()])
        starts.append(len(entries))
    return np.asarray(starts, np.int64), np.asarray(entries, np.int64), np.asarray(values, np.float64)


def head_stitch_system(faces: np.ndarray, e_mask: np.ndarray, skin: np.ndarray,
                       band_hops: int = BAND_HOPS) -> HeadStitchSystem:
    neighbours = vertex_neighbours(faces, len(e_mask))
    head = head_mask(neighbours, e_mask, skin)
    unknowns = region_unknowns(neighbours, head, band_hops)
    rows = restricted_laplacian(neighbours, unknowns)
    order = minimum_degree_order(rows)
    column_starts, entry_rows, values = cholesky_columns(rows, order)
    return HeadStitchSystem(unknowns, int(head.sum()), order, column_starts, entry_rows, values)


def solve(system: HeadStitchSystem, rhs: np.ndarray) -> np.ndarray:
    """A x = rhs (rhs in unknowns' order) by the factor, as the browser does; for tests."""
    y = np.asarray(rhs, np.float64)[system.order].copy()
    starts, rows, values = system.column_starts, system.rows, system.values
    for col in range(len(y)):
        y[col] /= values[starts[col]]
        span = slice(starts[col] + 1, starts[col + 1])
        y[rows[span]] -= values[span] * y[col]
    for col in reversed(range(len(y))):
        span = slice(starts[col] + 1, starts[col + 1])
        y[col] = (y[col] - values[span] @ y[rows[span]]) / values[starts[col]]
    x = np.empty_like(y)
    x[system.order] = y
    return x


def head_stitch_json(system: HeadStitchSystem, band_hops: int = BAND_HOPS, seed: int = 0) -> dict:
    """The bundle's head_stitch.json, with one test vector: a right-hand side and its solution
    by float64 elimination, which the browser's float32 factor must reproduce."""
    m = len(system.unknowns)
    rows_key, rows_dtype = ("rows_u16_base64", "<u2") if m <= 65536 else ("rows_i32_base64", "<i4")
    rhs = np.random.default_rng(seed).normal(0.0, 0.01, m)
    return {
        "about": "head stitching (Section 6.5): unknowns = the head (first head_count) then band_hops rings below it; "
                 "A = graph Laplacian of the skin restricted to them (deg(i) on the diagonal, -1 per unknown "
                 "neighbour); for the displacement d = x - scan: A d = sum of the fixed neighbours' d. "
                 "P A P^T = L L^T with factor row k = unknown order[k]; L in CSC, the diagonal first in each column",
        "band_hops": band_hops, "unknown_count": m, "head_count": system.head_count,
        "nonzeros": system.nonzeros,
        "unknowns_i32_base64": b64(system.unknowns, "<i4"),
        "order_i32_base64": b64(system.order, "<i4"),
        "column_starts_i32_base64": b64(system.column_starts, "<i4"),
        rows_key: b64(system.rows, rows_dtype),
        "values_f32_base64": b64(system.values, "<f4"),
        "test": {"rhs_f64_base64": b64(rhs, "<f8"), "solution_f64_base64": b64(solve(system, rhs), "<f8")},
    }
