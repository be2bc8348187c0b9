"""A raw-like scan of a posed body: its own triangulation at a chosen density, then what a
scanner adds and misses.

Own topology: the posed skin's signed distance, sampled only in a narrow band around the
surface, is contoured by surface nets. The band is found coarse to fine: a cell is split into
eight only while its centre lies within half its diagonal of the surface (so every cell the
surface crosses is kept), and at the finest level the signed distances (warp's winding-number
sign, robust where a posed arm passes into the torso) are taken at the kept cells' corners.
Each cell whose corners change sign gets one vertex, the mean of its edges' crossings; each
grid edge whose ends change sign joins the four cells around it by a quad (two triangles,
facing out). The grid's spacing is chosen from the posed skin's area for the vertex count
asked. No vertex lies on a template vertex: those within `min_gap` of one are moved out to it.

Corruptions (drawn per scan by `draw_corruption`, all in the model frame, meters): holes where
a scanner sees nothing (the soles on the floor, the crown, the armpits, the crotch, random
patches), noise along the normal, stray points scattered near the body and in small clusters,
a patch of floor under the feet.
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np
from scipy.spatial import cKDTree


@functools.lru_cache(maxsize=1)
def _kernels():
    import warp as wp

    wp.config.quiet = True
    wp.init()

    @wp.kernel
    def unsigned_kernel(mesh: wp.uint64, points: wp.array(dtype=wp.vec3), max_distance: float,
                        out: wp.array(dtype=float)):
        tid = wp.tid()
        query = wp.mesh_query_point_no_sign(mesh, points[tid], max_distance)
        if query.result:
            out[tid] = wp.length(points[tid] - wp.mesh_eval_position(mesh, query.face, query.u, query.v))
        else:
            out[tid] = max_distance

    @wp.kernel
    def signed_kernel(mesh: wp.uint64, points: wp.array(dtype=wp.vec3), max_distance: float,
                      out: wp.array(dtype=float)):
        tid = wp.tid()
        query = wp.mesh_query_point_sign_winding_number(mesh, points[tid], max_distance)
        if query.result:
            out[tid] = query.sign * wp.length(points[tid] - wp.mesh_eval_position(mesh, query.face, query.u, query.v))
        else:
            out[tid] = max_distance

    return wp, unsigned_kernel, signed_kernel


class SurfaceQueries:
    """Distances of points to one triangle mesh (a BVH built once)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        wp, self._unsigned, self._signed = _kernels()
        self._wp = wp
        self._mesh = wp.Mesh(points=wp.array(np.ascontiguousarray(vertices, dtype=np.float32), dtype=wp.vec3),
                             indices=wp.array(np.ascontiguousarray(faces, dtype=np.int32).ravel(), dtype=int))

    def _run(self, kernel, points: np.ndarray, max_distance: float) -> np.ndarray:
        wp = self._wp
        if len(points) == 0:
            return np.zeros(0)
        out = wp.zeros(len(points), dtype=float)
        wp.launch(kernel, dim=len(points), inputs=[self._mesh.id, wp.array(np.ascontiguousarray(points, dtype=np.float32),
                                                                             dtype=wp.vec3), float(max_distance), out])
        return out.numpy().astype(np.float64)

    def unsigned(self, points: np.ndarray, max_distance: float) -> np.ndarray:
        return self._run(self._unsigned, points, max_distance)

    def signed(self, points: np.ndarray, max_distance: float) -> np.ndarray:
        """Negative inside (winding number over 1/2), positive outside."""
        return self._run(self._signed, points, max_distance)


# The cube's corners as offsets (bit 0: x, bit 1: y, bit 2: z) and its 12 edges.
CORNERS = np.array([[(c >> 0) & 1, (c >> 1) & 1, (c >> 2) & 1] for c in range(8)], dtype=np.int64)
EDGES = np.array([(a, b) for a in range(8) for b in range(8) if a < b and bin(a ^ b).count("1") == 1], dtype=np.int64)


def _keys(index: np.ndarray, shape: np.ndarray) -> np.ndarray:
    return (index[:, 0] * shape[1] + index[:, 1]) * shape[2] + index[:, 2]


def _lookup(sorted_keys: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Position of each key in sorted_keys, -1 where absent."""
    at = np.searchsorted(sorted_keys, keys)
    at = np.minimum(at, len(sorted_keys) - 1)
    return np.where(sorted_keys[at] == keys, at, -1)


def narrow_band_cells(surface: SurfaceQueries, low: np.ndarray, spacing: float, shape: np.ndarray) -> np.ndarray:
    """(C, 3) grid indices (minimum corners) of the unit cells that the surface may cross."""
    size = 1 << int(np.ceil(np.log2(max(shape.max() / 8.0, 1.0))))
    axes = [np.arange(0, n, size) for n in shape]
    cells = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    while True:
        centres = low + (cells + size / 2.0) * spacing
        reach = size * spacing * (np.sqrt(3.0) / 2.0) + 0.05 * spacing
        cells = cells[surface.unsigned(centres, reach * 1.01) < reach]
        if size == 1:
            return cells
        size //= 2
        cells = (cells[:, None, :] + CORNERS[None] * size).reshape(-1, 3)
        cells = cells[(cells < shape - 1).all(1)]


def surface_nets(surface: SurfaceQueries, low: np.ndarray, spacing: float, shape: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (N, 3) and outward triangles (F, 3) of the zero set of the signed distance."""
    cells = narrow_band_cells(surface, low, spacing, shape)
    corners = (cells[:, None, :] + CORNERS[None]).reshape(-1, 3)
    node_keys, inverse = np.unique(_keys(corners, shape), return_inverse=True)
    node_index = np.stack(np.unravel_index(node_keys, tuple(shape)), -1)
    values = surface.signed(low + node_index * spacing, 4.0 * spacing)
    values = np.where(values == 0.0, 1e-12, values)
    cell_values = values[inverse.reshape(-1, 8)]
    inside = cell_values < 0
    active = inside.any(1) & ~inside.all(1)
    cells, cell_values = cells[active], cell_values[active]
    # Each active cell's vertex: the mean of the crossings on its edges.
    a, b = cell_values[:, EDGES[:, 0]], cell_values[:, EDGES[:, 1]]
    crossing = (a < 0) != (b < 0)
    t = np.where(crossing, a / np.where(crossing, a - b, 1.0), 0.0)
    local = CORNERS[EDGES[:, 0]][None] + t[..., None] * (CORNERS[EDGES[:, 1]] - CORNERS[EDGES[:, 0]])[None]
    mean = (local * crossing[..., None]).sum(1) / crossing.sum(1, keepdims=True)
    vertices = low + (cells + mean) * spacing
    cell_keys = _keys(cells, shape)
    order = np.argsort(cell_keys)
    cell_keys, vertices = cell_keys[order], vertices[order]
    # Quads: a grid edge from node n along an axis whose ends change sign, the four cells around it
    # counter-clockwise seen from the axis' positive side (facing +axis), reversed when the
    # inside is at the edge's far end.
    node_inside = values < 0
    faces = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        step = np.zeros(3, dtype=np.int64)
        step[axis] = 1
        ahead = _lookup(node_keys, _keys(node_index + step, shape))
        start = np.flatnonzero(ahead >= 0)
        start = start[node_inside[start] != node_inside[ahead[start]]]
        ring = []
        for du, dv in ((0, 0), (-1, 0), (-1, -1), (0, -1)):
            offset = np.zeros(3, dtype=np.int64)
            offset[u], offset[v] = du, dv
            ring.append(_lookup(cell_keys, _keys(node_index[start] + offset, shape)))
        ring = np.stack(ring, 1)
        whole = (ring >= 0).all(1)
        ring, outward = ring[whole], node_inside[start[whole]]
        ring = np.where(outward[:, None], ring, ring[:, ::-1])
        faces.append(np.concatenate([ring[:, [0, 1, 2]], ring[:, [0, 2, 3]]]))
    return vertices, np.concatenate(faces).astype(np.int64)


def contour_body(surface: SurfaceQueries, vertices: np.ndarray, area_m2: float, target_vertices: int) -> tuple[
        np.ndarray, np.ndarray, float]:
    """The surface-nets mesh of a closed body with about `target_vertices` vertices, and the grid
    spacing (m): surface nets puts about 1.55 vertices per spacing squared of area (the cells a
    surface of random orientation crosses)."""
    spacing = float(np.sqrt(VERTICES_PER_CELL_AREA * area_m2 / target_vertices))
    low = vertices.min(0) - 2.0 * spacing
    shape = np.ceil((vertices.max(0) + 2.0 * spacing - low) / spacing).astype(np.int64) + 1
    points, triangles = surface_nets(surface, low, spacing, shape)
    return points, triangles, spacing


VERTICES_PER_CELL_AREA = 1.55


def keep_apart(points: np.ndarray, template_vertices: np.ndarray, min_gap: float, rng: np.random.Generator) -> int:
    """Moves, in place, every point closer than min_gap to a template vertex out to min_gap from
    it (along the line from the vertex, a random direction if they coincide). The count moved."""
    tree = cKDTree(template_vertices)
    distance, nearest = tree.query(points, distance_upper_bound=min_gap)
    close = np.flatnonzero(distance < min_gap)
    if len(close) == 0:
        return 0
    away = points[close] - template_vertices[nearest[close]]
    length = np.linalg.norm(away, axis=1)
    random = rng.normal(size=(len(close), 3))
    away = np.where(length[:, None] > 1e-9, away / np.maximum(length, 1e-12)[:, None],
                    random / np.linalg.norm(random, axis=1, keepdims=True))
    points[close] = template_vertices[nearest[close]] + away * min_gap * 1.001
    return len(close)


def vertex_normals(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted unit normals (N, 3); (0, 0, 1) for a vertex in no triangle."""
    corner = points[triangles]
    face = np.cross(corner[:, 1] - corner[:, 0], corner[:, 2] - corner[:, 0])
    normals = np.stack([sum(np.bincount(triangles[:, k], face[:, axis], len(points)) for k in range(3))
                        for axis in range(3)], 1)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.where(length > 0, normals / np.where(length > 0, length, 1.0), [0.0, 0.0, 1.0])


@dataclasses.dataclass(frozen=True)
class CorruptionConfig:
    """What a scan may lack or carry besides the body, each drawn per scan (model frame, meters)."""

    sole_probability: float = 0.75
    sole_height_m: tuple[float, float] = (0.005, 0.025)
    crown_probability: float = 0.5
    crown_depth_m: tuple[float, float] = (0.01, 0.04)
    armpit_probability: float = 0.4  # each side
    armpit_radius_m: tuple[float, float] = (0.025, 0.05)
    crotch_probability: float = 0.4
    crotch_radius_m: tuple[float, float] = (0.025, 0.05)
    patches: tuple[int, int] = (0, 3)
    patch_radius_m: tuple[float, float] = (0.02, 0.06)
    # Standard deviation of the noise along the normal, drawn per scan.
    noise_mm: tuple[float, float] = (0.0, 3.0)
    stray_share: float = 0.01
    # Of the strays, this share in clusters, the rest scattered 2-30 cm from the body.
    stray_cluster_share: float = 0.5
    stray_clusters: tuple[int, int] = (2, 6)
    stray_gap_m: tuple[float, float] = (0.02, 0.3)
    floor_probability: float = 0.6
    floor_size_m: tuple[float, float] = (0.35, 0.7)
    # Floor spacing: this many body grid spacings, at least floor_spacing_m.
    floor_spacing_cells: float = 2.0
    floor_spacing_m: float = 0.005
    # No scan vertex lies closer than this to a vertex of the posed template.
    min_gap_m: float = 0.0002


# Labels of a scan's vertices.
BODY, FLOOR, STRAY = 0, 1, 2


@dataclasses.dataclass
class ModelFrameScan:
    """A scan in the model's frame (meters, z up, feet at z = 0, -y front) before it is written."""

    points: np.ndarray  # (N, 3)
    triangles: np.ndarray | None  # (F, 3), None for a point cloud
    labels: np.ndarray  # (N,) BODY, FLOOR or STRAY
    record: dict  # what was drawn


def _ball_hole(points: np.ndarray, centre: np.ndarray, radius: float) -> np.ndarray:
    return np.linalg.norm(points - centre, axis=1) < radius


def _nearest(points: np.ndarray, target: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    candidates = np.flatnonzero(allowed)
    if len(candidates) == 0:
        candidates = np.arange(len(points))
    return points[candidates[np.argmin(np.linalg.norm(points[candidates] - target, axis=1))]]


def hole_masks(points: np.ndarray, joints: dict[str, np.ndarray], stature_m: float, rng: np.random.Generator,
               config: CorruptionConfig) -> tuple[np.ndarray, list[dict]]:
    """Which body points (N,) fall in a hole, and the holes drawn. joints: the posed joints by name."""
    removed = np.zeros(len(points), dtype=bool)
    holes: list[dict] = []
    if rng.random() < config.sole_probability:
        height = rng.uniform(*config.sole_height_m)
        removed |= points[:, 2] < height
        holes.append({"kind": "soles", "below_z_m": float(height)})
    if rng.random() < config.crown_probability:
        depth = rng.uniform(*config.crown_depth_m)
        top = float(points[:, 2].max())
        removed |= points[:, 2] > top - depth
        holes.append({"kind": "crown", "above_z_m": float(top - depth)})
    for side, inward in (("L", -1.0), ("R", 1.0)):
        if rng.random() < config.armpit_probability:
            shoulder = joints[f"shoulder.{side}"]
            target = shoulder + np.array([0.025 * inward, 0.0, -0.07])
            centre = _nearest(points, target, points[:, 2] < shoulder[2] - 0.03)
            radius = rng.uniform(*config.armpit_radius_m)
            removed |= _ball_hole(points, centre, radius)
            holes.append({"kind": f"armpit.{side}", "centre_m": centre.tolist(), "radius_m": float(radius)})
    if rng.random() < config.crotch_probability:
        hips = (joints["hip.L"] + joints["hip.R"]) / 2.0
        between = (np.abs(points[:, 0] - hips[0]) < 0.03) & (np.abs(points[:, 1] - hips[1]) < 0.08) & \
            (points[:, 2] > 0.25 * stature_m) & (points[:, 2] < hips[2])
        centre = points[np.flatnonzero(between)[np.argmin(points[between, 2])]] if between.any() else hips
        radius = rng.uniform(*config.crotch_radius_m)
        removed |= _ball_hole(points, centre, radius)
        holes.append({"kind": "crotch", "centre_m": np.asarray(centre).tolist(), "radius_m": float(radius)})
    for _ in range(int(rng.integers(config.patches[0], config.patches[1] + 1))):
        centre = points[rng.integers(len(points))]
        radius = rng.uniform(*config.patch_radius_m)
        removed |= _ball_hole(points, centre, radius)
        holes.append({"kind": "patch", "centre_m": centre.tolist(), "radius_m": float(radius)})
    return removed, holes


def keep_points(points: np.ndarray, triangles: np.ndarray, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The points kept and the triangles whose three corners are kept, renumbered; points left in
    no triangle are dropped too."""
    triangles = triangles[keep[triangles].all(1)]
    used = np.zeros(len(points), dtype=bool)
    used[triangles.ravel()] = True
    number = np.cumsum(used) - 1
    return points[used], number[triangles]


def _tiny_triangles(centres: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A small triangle (1-3 mm sides) at each centre: the stray specks a scanner meshes."""
    a = rng.normal(size=(len(centres), 3))
    b = rng.normal(size=(len(centres), 3))
    a *= rng.uniform(0.001, 0.003, (len(centres), 1)) / np.linalg.norm(a, axis=1, keepdims=True)
    b *= rng.uniform(0.001, 0.003, (len(centres), 1)) / np.linalg.norm(b, axis=1, keepdims=True)
    points = np.stack([centres, centres + a, centres + b], 1).reshape(-1, 3)
    return points, np.arange(len(points)).reshape(-1, 3)


def stray_points(body: np.ndarray, normals: np.ndarray, count: int, rng: np.random.Generator,
                 config: CorruptionConfig) -> tuple[np.ndarray, dict]:
    """(count, 3) points off the body: clusters in front of random surface points, and points
    scattered within 2-30 cm of the body."""
    clustered = int(round(count * config.stray_cluster_share))
    clusters = int(rng.integers(config.stray_clusters[0], config.stray_clusters[1] + 1)) if clustered else 0
    out = []
    if clusters:
        sizes = np.diff(np.round(np.linspace(0, clustered, clusters + 1)).astype(int))
        for size in sizes:
            k = rng.integers(len(body))
            centre = body[k] + normals[k] * rng.uniform(0.05, 0.4)
            out.append(centre + rng.normal(0.0, rng.uniform(0.005, 0.03), (size, 3)))
    scattered = count - clustered
    tree = cKDTree(body)
    low, high = body.min(0) - config.stray_gap_m[1], body.max(0) + config.stray_gap_m[1]
    found: list[np.ndarray] = []
    have = 0
    for _ in range(20):
        if have >= scattered:
            break
        trial = rng.uniform(low, high, (max(4 * (scattered - have), 16), 3))
        gap, _ = tree.query(trial, distance_upper_bound=config.stray_gap_m[1])
        trial = trial[(gap > config.stray_gap_m[0]) & (gap < config.stray_gap_m[1])]
        found.append(trial[:scattered - have])
        have += len(found[-1])
    out.extend(found)
    points = np.concatenate(out) if out else np.zeros((0, 3))
    return points, {"count": int(len(points)), "clustered": int(clustered), "clusters": int(clusters),
                    "scattered": int(len(points) - clustered)}


def floor_patch(body: np.ndarray, spacing: float, rng: np.random.Generator,
                config: CorruptionConfig) -> tuple[np.ndarray, np.ndarray, dict]:
    """A disc or square of triangles at z = 0 under the feet, facing up."""
    feet = body[body[:, 2] < 0.05]
    centre = (feet if len(feet) else body)[:, :2].mean(0) + rng.uniform(-0.1, 0.1, 2)
    size = rng.uniform(*config.floor_size_m)
    shape = "disc" if rng.random() < 0.5 else "square"
    step = max(config.floor_spacing_cells * spacing, config.floor_spacing_m)
    n = int(np.ceil(2 * size / step)) + 1
    axis = np.linspace(-size, size, n)
    gx, gy = np.meshgrid(axis, axis, indexing="ij")
    points = np.stack([gx.ravel() + centre[0], gy.ravel() + centre[1], np.zeros(n * n)], 1)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    triangles = np.concatenate([np.stack([a, a + n, a + n + 1], 1), np.stack([a, a + n + 1, a + 1], 1)])
    if shape == "disc":
        inside = np.linalg.norm(points[:, :2] - centre, axis=1) <= size
        points, triangles = keep_points(points, triangles, inside)
    record = {"shape": shape, "centre_m": [float(centre[0]), float(centre[1]), 0.0], "size_m": float(size),
              "spacing_m": float(step), "vertices": int(len(points))}
    return points, triangles, record


def corrupt(body: np.ndarray, triangles: np.ndarray, spacing: float, joints: dict[str, np.ndarray],
            template_vertices: np.ndarray, point_cloud: bool, rng: np.random.Generator,
            config: CorruptionConfig) -> ModelFrameScan:
    """Holes, noise, floor and strays on a contoured posed body; the points in random order."""
    stature_m = float(body[:, 2].max())
    removed, holes = hole_masks(body, joints, stature_m, rng, config)
    normals = vertex_normals(body, triangles)
    body, triangles = keep_points(np.concatenate([body, normals], 1), triangles, ~removed)
    body, normals = body[:, :3], body[:, 3:]
    noise_mm = float(rng.uniform(*config.noise_mm))
    body = body + normals * rng.normal(0.0, noise_mm * 1e-3, (len(body), 1))
    moved = keep_apart(body, template_vertices, config.min_gap_m, rng)
    parts_points, parts_triangles, parts_labels = [body], [triangles], [np.full(len(body), BODY)]
    floor_record = None
    if rng.random() < config.floor_probability:
        floor, floor_triangles, floor_record = floor_patch(body, spacing, rng, config)
        floor[:, 2] += rng.normal(0.0, noise_mm * 1e-3, len(floor))
        floor_record["noise_mm"] = noise_mm
        parts_points.append(floor)
        parts_triangles.append(floor_triangles)
        parts_labels.append(np.full(len(floor), FLOOR))
    stray_count = int(round(config.stray_share * len(body)))
    # A mesh's strays are specks of three vertices each, a point cloud's single points.
    centres, stray_record = stray_points(body, normals, stray_count if point_cloud else stray_count // 3, rng, config)
    if point_cloud:
        strays, stray_triangles = centres, np.zeros((0, 3), dtype=np.int64)
    else:
        strays, stray_triangles = _tiny_triangles(centres, rng)
    stray_record["points"] = int(len(strays))
    stray_record["share_of_body"] = float(len(strays) / max(len(body), 1))
    parts_points.append(strays)
    parts_triangles.append(stray_triangles)
    parts_labels.append(np.full(len(strays), STRAY))
    offsets = np.cumsum([0] + [len(p) for p in parts_points[:-1]])
    points = np.concatenate(parts_points)
    labels = np.concatenate(parts_labels)
    all_triangles = np.concatenate([t + o for t, o in zip(parts_triangles, offsets)])
    order = rng.permutation(len(points))
    position = np.empty_like(order)
    position[order] = np.arange(len(order))
    points, labels = points[order], labels[order]
    all_triangles = position[all_triangles]
    all_triangles = all_triangles[rng.permutation(len(all_triangles))]
    record = {"holes": holes, "noise_mm": noise_mm, "strays": stray_record, "floor": floor_record,
              "moved_off_template_vertices": moved, "body_points": int(len(body)),
              "body_triangles": int(len(triangles))}
    return ModelFrameScan(points, None if point_cloud else all_triangles, labels, record)
