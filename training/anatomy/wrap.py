"""The skeleton wrap: the skin's triangulation shrink-wrapped onto the bones (paper Fig. 3).

Built once per sex on the template's innermost skin (see `layered_data.inner_skin`). Every
skin vertex moves inward along its normal, diffused over a few millimetres so that the offset
does not fold under small convex features (nipples), by a tissue depth: its distance to the
nearest bone minus a small margin, so the wrap hugs the bones without entering them (the ball
of that radius around the skin vertex holds no bone). Where the nearest bone is far (the
abdomen between ribcage and pelvis, the flanks, the neck) the depth is not followed down to
the spine: it is bridged by harmonic interpolation from the surrounding depths, which spans
the abdomen like a sheet between ribcage and pelvis. The depth is then smoothed and limited:
  - never closer to the bones than the margin,
  - at most half the local focal distance of the normals (|e|² / (e · Δn) over the edges),
    so neighbouring offset points cannot pass each other (no folds),
  - at least the minimum tissue under the skin,
  - in region E (head, hands, feet: not part of the skeleton layer) a thin shell only.
Last, the wrap positions are relaxed (Taubin), which removes sliver triangles (see _relax).

Carried to a subject's skeleton (layered_data.skeleton_layer), the wrap is pushed in under that
skeleton's own innermost skin where the carry left it too close (`push_under_innermost_skin`).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from training.geometry import checks, operators


@dataclasses.dataclass(frozen=True)
class WrapConfig:
    # Gap between the bones and the wrap, meters: the wrap envelops the bones, not touches them.
    bone_margin_m: float = 0.0015
    # Tissue the wrap keeps under the innermost skin of its skeleton, meters (at least 2 mm).
    min_tissue_m: float = 0.004
    # Laplacian smoothing steps of the depth field (each clamped to the limits).
    smoothing_iterations: int = 30
    # Length (m) over which the skin normals are diffused: the directions of the wrap's offset.
    normal_smoothing_m: float = 0.006
    # Taubin relaxation steps of the wrap positions after the depth offset.
    relax_iterations: int = 60
    # Rounds that lift the wrap over bones still outside it (3 mm per round at most).
    enclose_rounds: int = 10
    # Depth at most this fraction of the distance at which neighbouring normals cross.
    focal_fraction: float = 0.5
    # Wrap depth inside region E (not part of the skeleton layer; shown as a thin shell), m.
    e_shell_m: float = 0.003
    # Soft tissues sampled (own seed) to find how far inward the skin can move per vertex.
    envelope_tissues: int = 160
    envelope_seed: int = 12345
    # Tissues of the same draw (its first `envelope_tissues` are the template's) worn by each
    # subject's skeleton to find its own innermost skin, which its carried wrap is pushed
    # under (layered_data.skeleton_layer). Larger than the template's: one anny batch of
    # these costs ~1 s a skeleton, while the template's bones are built around its envelope
    # (a wider one, 1,600 tissues, fails the skeleton build).
    skeleton_envelope_tissues: int = 320
    # The envelope's tissues (the template's and each skeleton's) are those of that draw whose
    # BMI on the template (at anny's 980 kg/m^3) is at least this. The thinnest tissues of the
    # population (to BMI 12.5, regional fat at anny's -1) pull the innermost skin, at 1.25x,
    # inside the male hip joints, where the pelvis's rays then miss; worn by each skeleton they
    # push its wrap so deep that it folds (2,234 self-intersecting face pairs on the female
    # N = 40). The skin of a thinner body is lifted over its wrap instead (soft_tissue.py).
    envelope_min_bmi: float = 17.0
    # Each skeleton's envelope also leaves out the tissues whose limb fat is under this, the
    # former population's floor: regional fat at anny's -1 thins a limb so far that, worn by
    # a young female skeleton, it pushed the upper arm's wrap into the chest's (376
    # self-intersecting face pairs on 14 of the female N = 40). On the template the same cut
    # moves the male bones: its wrap then folded (297 pairs), so the template keeps them.
    envelope_min_regional_fat: float = -0.5
    # Tissue a subject's skin keeps over its wrap, meters: where anny's skin comes closer it is
    # lifted (soft_tissue.lift_skin_over_wrap); bodies of BMI 17 and more keep 3.9 mm or more
    # (the former population's data report) and are left as anny makes them.
    skin_floor_m: float = 0.0035
    # That push goes at most this fraction of the way to the wrap's opposite wall, a limit
    # eroded and smoothed over the mesh (cut vertex by vertex, 0.25 left 4 self-intersecting
    # face pairs on the male N = 40 and 0.15 none but 58 inverted tets; smoothed, 0.1 and 0.2
    # leave none of either on both sexes, 0.15 16 pairs on one female; docs/notes/data.md).
    opposite_wall_fraction: float = 0.2
    # The sample misses the most extreme tissues: the inward reach is widened by this factor.
    envelope_safety: float = 1.25
    # Length (m) over which the skin normals are diffused for the innermost skin: its inward
    # reach is a per-vertex maximum over bodies, up to 4 cm at the male armpit, so its
    # directions must be smooth at that scale or the innermost skin folds through itself.
    envelope_normal_smoothing_m: float = 0.05
    # Beyond this bone distance (m) the depth is bridged, not followed to the far bone: the
    # abdomen between ribs and pelvis, where the nearest bone is the spine.
    bridge_distance_m: float = 0.06


def build_wrap(skin: np.ndarray, faces: np.ndarray, bone_vertices: np.ndarray,
               bone_faces: np.ndarray, e_vertex_mask: np.ndarray,
               config: WrapConfig = WrapConfig()) -> np.ndarray:
    """Wrap vertices (V, 3) for a skin (V, 3) around a bone mesh (vertices (P, 3), faces)."""
    laplacian = operators.uniform_laplacian(faces, len(skin))
    normals = operators.diffused_vertex_normals(skin, faces, config.normal_smoothing_m)
    bone_distance, _ = cKDTree(bone_vertices).query(skin)
    # Along the inward normal the wrap stops at the first bone, so no bone is left outside it.
    ray = checks.ray_hit_distance(skin, -normals, bone_vertices, bone_faces, 1.0)
    limit = np.minimum(np.minimum(bone_distance, ray) - config.bone_margin_m,
                       config.focal_fraction * focal_distance(skin, normals, faces))
    limit[e_vertex_mask] = np.minimum(limit[e_vertex_mask], config.e_shell_m)
    depth = bone_distance - config.bone_margin_m
    bridged = bone_distance > config.bridge_distance_m
    depth[bridged] = _harmonic_fill(laplacian, depth, bridged)
    for _ in range(config.smoothing_iterations):
        depth = np.minimum(depth - 0.5 * (laplacian @ depth), limit)
    depth = np.maximum(depth, np.minimum(config.min_tissue_m, limit))
    wrap = skin - depth[:, None] * normals
    wrap = _relax(wrap, skin, normals, laplacian, bone_vertices, config, ~e_vertex_mask)
    return _enclose_bones(wrap, skin, normals, faces, bone_vertices, config, ~e_vertex_mask)


def push_under_innermost_skin(wrap: np.ndarray, innermost: np.ndarray, directions: np.ndarray,
                              faces: np.ndarray, laplacian: sp.csr_matrix, e_vertex_mask: np.ndarray,
                              min_tissue_m: float, focal_fraction: float,
                              opposite_wall_fraction: float) -> np.ndarray:
    """Per vertex (V,), how far to move the wrap along -directions so that it lies at least
    `min_tissue_m` under the innermost skin (outside E; in E nothing moves).

    The per-bone affine carry keeps the wrap where the template's reference body had it
    relative to the skin, but anny's soft tissues do not move a body's skin by the same amount
    on every skeleton: on some skeletons a lean tissue reaches deeper than on the template
    (at N = 100 male, up to 1 mm through the carried wrap at the upper back). The deficit is
    widened over a few rings and smoothed, so the wrap moves as a sheet, not vertex by vertex.
    The depth is the lesser of the one along the vertex's direction and the distance to the
    nearest point of the innermost skin: where two parts of the body nearly touch (the upper
    arm against the chest of a lean body) the wrap of one comes close to the skin of the other.
    """
    depth = np.minimum(np.einsum("vi,vi->v", innermost - wrap, directions),
                       -checks.signed_distance(wrap, innermost, faces))
    deficit = np.where(e_vertex_mask, 0.0, np.maximum(0.0, min_tissue_m - depth))
    push = operators.ring_filter(deficit, laplacian, 10, "max")  # widened over ten rings
    push = operators.ring_filter(push, laplacian, 10, "max", bound=deficit)  # smoothed, never below it
    push[e_vertex_mask] = 0.0
    # Never deeper than neighbouring directions allow without crossing (as in build_wrap).
    push = np.minimum(push, focal_fraction * focal_distance(wrap, directions, faces))
    # Nor than a fraction of the way to the wrap's opposite wall (the other side of a limb's
    # tube, which the push moves in too: without it the male N = 40 upper arms crossed, 58
    # pairs). That distance jumps from vertex to vertex, and a push cut by it vertex by vertex
    # creases the wrap (58 inverted tets on one male upper arm): the limit is eroded over a few
    # rings and smoothed under itself first, so the cut push stays a sheet.
    opposite = checks.ray_hit_distance(wrap - 1e-4 * directions, -directions, wrap, faces, 1.0)
    eroded = operators.ring_filter(opposite_wall_fraction * opposite, laplacian, 5, "min")
    limit = operators.ring_filter(eroded, laplacian, 10, "min", bound=eroded)  # smoothed under itself
    return np.minimum(push, limit)


def press_bones_under(bone_vertices: np.ndarray, wrap: np.ndarray, faces: np.ndarray,
                      margin_m: float) -> np.ndarray:
    """Bone vertices (P, 3) that the wrap would leave within `margin_m` of it (or outside)
    moved in along the wrap's normal to that depth.

    Used on a subject's carried bones after its wrap was pushed in: where a lean tissue on
    this skeleton brings the skin close to a bone (the humerus heads under the shoulder), the
    bone surface is flattened by the push rather than the wrap lifted back over it (lifting it
    in bumps turned prisms over: 25 -> 85 inverted tets on 6 male bodies)."""
    face_normals = operators.triangle_frames(wrap, faces)[..., 2]
    moved = bone_vertices.copy()
    for _ in range(3):  # a vertex pressed off one sheet of the wrap may come near another
        signs, closest, face = checks.closest_points(moved, wrap, faces)
        depth = signs * np.linalg.norm(moved - closest, axis=1)
        pressed = (depth > -margin_m) & (face >= 0)
        if not pressed.any():
            break
        moved[pressed] = closest[pressed] - margin_m * face_normals[face[pressed]]
    return moved


def _enclose_bones(wrap: np.ndarray, skin: np.ndarray, normals: np.ndarray, faces: np.ndarray,
                   bone_vertices: np.ndarray, config: WrapConfig, movable: np.ndarray) -> np.ndarray:
    """Where a bone still pokes out of the wrap (thin bones between the rays: first rib,
    clavicle), the wrap is lifted toward the skin until it is enclosed. The lift is a smooth
    field (diffused over the mesh), so the wrap bulges over the bone instead of spiking."""
    laplacian = operators.uniform_laplacian(faces, len(wrap))
    for _ in range(config.enclose_rounds):
        outside = checks.signed_distance(bone_vertices, wrap, faces) > -config.bone_margin_m
        if not outside.any():
            break
        _, near = cKDTree(wrap).query(bone_vertices[outside], k=4)
        lift = np.zeros(len(wrap))
        lift[near.ravel()] = 0.003
        for _ in range(6):
            lift = np.maximum(lift, lift - 0.5 * (laplacian @ lift))
        tissue = np.einsum("ij,ij->i", skin - wrap, normals)
        step = np.where(movable, np.minimum(lift, 0.5 * tissue), 0.0)
        wrap = wrap + step[:, None] * normals
    return wrap


def _relax(wrap: np.ndarray, skin: np.ndarray, normals: np.ndarray, laplacian: sp.csr_matrix,
           bone_points: np.ndarray, config: WrapConfig, movable: np.ndarray) -> np.ndarray:
    """Taubin smoothing of the wrap positions (no shrinkage). Offsetting along converging
    normals alone leaves sliver wrap triangles and follows the skin's small features (nipples,
    navel, folds); thin slivers turn into inverted prism tets as soon as the tissue slides a
    little. A step is refused for a vertex it would bring closer to the bones than the
    margin. Smoothing lifts the wrap in concave folds; a last step pushes such vertices back
    to the minimum tissue along the skin normal where the bones leave room."""
    tree = cKDTree(bone_points)
    for _ in range(config.relax_iterations):
        for factor in (0.5, -0.53):
            moved = wrap - factor * (laplacian @ wrap)
            distance, _ = tree.query(moved)
            ok = movable & (distance >= config.bone_margin_m)
            wrap = np.where(ok[:, None], moved, wrap)
    tissue = np.einsum("ij,ij->i", skin - wrap, normals)
    pushed = wrap + np.minimum(tissue - config.min_tissue_m, 0.0)[:, None] * normals
    distance, _ = tree.query(pushed)
    return np.where((movable & (distance >= config.bone_margin_m))[:, None], pushed, wrap)


def focal_distance(skin: np.ndarray, normals: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Per vertex, the smallest inward offset at which an incident edge would flip."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    u, v = edges[:, 0], edges[:, 1]
    e = skin[u] - skin[v]
    converging = np.einsum("ij,ij->i", e, normals[u] - normals[v])
    focal = np.where(converging > 0, np.einsum("ij,ij->i", e, e) / np.maximum(converging, 1e-15), np.inf)
    out = np.full(len(skin), np.inf)
    np.minimum.at(out, u, focal)
    np.minimum.at(out, v, focal)
    return out


def _harmonic_fill(laplacian: sp.csr_matrix, values: np.ndarray, unknown: np.ndarray) -> np.ndarray:
    """Values at `unknown` vertices solving L x = 0 with the known ones as boundary."""
    known = ~unknown
    lhs = laplacian[unknown][:, unknown].tocsc()
    rhs = -laplacian[unknown][:, known] @ values[known]
    return spla.spsolve(lhs, rhs)
