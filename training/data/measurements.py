"""The seven measurements the latent code carries (Section 4): definitions as data, one evaluator.

Skeleton lengths are measured on the wrap (the skeleton layer the model outputs):
  a landmark is the centroid of a ring of wrap vertices around a joint; a length is the sum
  of distances between consecutive landmarks of a chain, averaged over the left and right
  chains (torso: one chain from the hip-joint midpoint to the base of the neck).
Skin circumferences are measured like a tape: the horizontal plane at the mean height of the
landmark vertices cuts the allowed triangles (the trunk and thighs, never the arms or region
E; stored as vertex triples); the result is the perimeter of the 2D convex hull of the cut
points.

`define_measurements` derives the definitions once from a template body; the data report
writes them with test vectors as JSON (`measurement_files`), export puts both in the bundle,
and TypeScript evaluates them identically (the shared test vectors).
"""
from __future__ import annotations

import base64

import numpy as np

from training.data.body_model import Topology

LENGTHS = ("torso_length", "arm_length", "leg_length")
CIRCUMFERENCES = ("chest_circumference", "waist_circumference", "abdomen_circumference",
                  "hip_circumference")
NAMES = LENGTHS + CIRCUMFERENCES
ARM_BONES = ("upperarm01", "upperarm02", "lowerarm01", "lowerarm02", "wrist", "finger",
             "metacarpal")
# Ring half-width around a joint plane, meters.
RING_HALF_WIDTH_M = 0.012


def define_measurements(skin: np.ndarray, wrap: np.ndarray, bone_heads: np.ndarray,
                        topology: Topology) -> dict:
    """Measurement definitions (JSON-ready) from a template skin, wrap and rig (meters)."""
    labels = topology.bone_labels
    head = lambda name: bone_heads[labels.index(name)]
    dominant = topology.vertex_bone_indices[
        np.arange(topology.vertex_count), topology.vertex_bone_weights.argmax(1)]
    dominant_label = np.array([labels[d] for d in dominant])
    outside_e = ~topology.e_vertex_mask

    def ring(joint: str, toward: str, bones: tuple[str, ...]) -> list[int]:
        """Wrap vertices near the plane normal to the segment joint -> toward, through the
        joint or, where the joint lies in region E (wrist, ankle), as close to it as the wrap
        outside E allows."""
        segment = head(toward) - head(joint)
        axis = segment / np.linalg.norm(segment)
        allowed = np.isin(dominant_label, bones) & outside_e
        for fraction in np.arange(0.0, 0.5, 0.025):
            origin = head(joint) + fraction * segment
            distance = (wrap - origin) @ axis
            radial = np.linalg.norm(wrap - origin - distance[:, None] * axis, axis=1)
            picked = np.flatnonzero(allowed & (np.abs(distance) < RING_HALF_WIDTH_M) & (radial < 0.12))
            if len(picked) >= 8:
                return picked.tolist()
        raise ValueError(f"no ring of wrap vertices found near {joint}")

    chains = {}
    for side in ("L", "R"):
        s = lambda name, side=side: f"{name}.{side}"
        chains.setdefault("arm_length", []).append([
            ring(s("upperarm01"), s("lowerarm01"), (s("upperarm01"), s("shoulder01"))),
            ring(s("lowerarm01"), s("wrist"), (s("upperarm02"), s("lowerarm01"))),
            ring(s("wrist"), s("lowerarm01"), (s("lowerarm01"), s("lowerarm02"))),
        ])
        chains.setdefault("leg_length", []).append([
            ring(s("upperleg02"), s("lowerleg01"), (s("upperleg01"), s("upperleg02"))),
            ring(s("lowerleg01"), s("foot"), (s("upperleg02"), s("lowerleg01"))),
            ring(s("foot"), s("lowerleg01"), (s("lowerleg01"), s("lowerleg02"))),
        ])
    hips = chains["leg_length"][0][0] + chains["leg_length"][1][0]
    neck = ring("neck01", "neck02", ("neck01", "spine01"))
    chains["torso_length"] = [[hips, neck]]

    trunk_faces = _faces_without(topology, dominant_label, ARM_BONES)
    return {
        "units": "meters",
        "lengths": {name: {"layer": "wrap", "chains": chains[name]} for name in LENGTHS},
        "circumferences": _circumference_definitions(skin, topology, dominant_label, trunk_faces),
        "triangle_sets": {"trunk": topology.faces[trunk_faces].tolist()},
    }


def _faces_without(topology: Topology, dominant_label: np.ndarray, prefixes: tuple[str, ...]) -> np.ndarray:
    excluded = np.array([label.split(".")[0].startswith(prefixes) for label in dominant_label])
    excluded |= topology.e_vertex_mask
    return np.flatnonzero(~excluded[topology.faces].any(1))


def _circumference_definitions(skin: np.ndarray, topology: Topology, dominant_label: np.ndarray,
                               trunk_faces: np.ndarray) -> dict:
    """Landmark vertices on the template: chest at the most anterior point of the chest band,
    waist at the narrowest trunk section between ribs and pelvis, hip at the most posterior
    point of the buttocks, abdomen halfway between waist and hip."""
    trunk_vertices = np.unique(topology.faces[trunk_faces])
    midline = trunk_vertices[np.abs(skin[trunk_vertices, 0]) < 0.01]
    front = midline[skin[midline, 1] < skin[trunk_vertices, 1].mean()]
    z = skin[:, 2]
    torso = np.isin(dominant_label, ("spine01", "spine02", "spine03", "spine04", "spine05",
                                      "root", "pelvis.L", "pelvis.R", "clavicle.L", "clavicle.R"))
    torso_z = z[torso]
    low, high = np.percentile(torso_z, 2), np.percentile(torso_z, 98)
    span = high - low

    def most(vertices: np.ndarray, key: np.ndarray, band: tuple[float, float]) -> int:
        inside = vertices[(z[vertices] > low + band[0] * span) & (z[vertices] < low + band[1] * span)]
        return int(inside[np.argmax(key[inside])])

    # Breasts or pectorals lie off the midline: search the whole trunk front for the chest.
    chest = most(trunk_vertices, -skin[:, 1], (0.60, 0.85))
    hip = most(trunk_vertices, skin[:, 1], (0.0, 0.35))
    heights = np.linspace(z[hip] + 0.05, z[chest] - 0.08, 40)
    widths = [_section_hull_perimeter(skin, topology.faces[trunk_faces], h) for h in heights]
    waist_height = heights[int(np.argmin(widths))]
    waist = int(front[np.argmin(np.abs(z[front] - waist_height))])
    abdomen_height = 0.5 * (z[waist] + z[hip])
    abdomen = int(front[np.argmin(np.abs(z[front] - abdomen_height))])
    return {name: {"layer": "skin", "landmarks": [vertex], "triangles": "trunk"}
            for name, vertex in zip(CIRCUMFERENCES, (chest, waist, abdomen, hip))}


def indexed_definitions(definitions: dict) -> dict:
    """The definitions with their vertex lists as index arrays, for measuring many bodies:
    ``measure`` reads either, and converting the trunk's triangle list on every call was a
    fifth of its time."""
    return {**definitions,
            "lengths": {name: {**d, "chains": [[np.asarray(ring) for ring in chain] for chain in d["chains"]]}
                        for name, d in definitions["lengths"].items()},
            "triangle_sets": {name: np.asarray(t) for name, t in definitions["triangle_sets"].items()}}


def measure(skin: np.ndarray, wrap: np.ndarray, definitions: dict) -> dict[str, float]:
    """All seven measurements of one body, meters. skin and wrap are full (V, 3) arrays;
    definitions as written, or ``indexed_definitions`` of them."""
    values = {}
    for name, definition in definitions["lengths"].items():
        layer = wrap if definition["layer"] == "wrap" else skin
        values[name] = float(np.mean([_chain_length(layer, chain) for chain in definition["chains"]]))
    for name, definition in definitions["circumferences"].items():
        height = float(skin[definition["landmarks"], 2].mean())
        triangles = np.asarray(definitions["triangle_sets"][definition["triangles"]])
        values[name] = _section_hull_perimeter(skin, triangles, height)
    return values


def _chain_length(points: np.ndarray, chain: list[list[int]]) -> float:
    centers = np.array([points[ring].mean(0) for ring in chain])
    return float(np.linalg.norm(np.diff(centers, axis=0), axis=1).sum())


def horizontal_section(points: np.ndarray, faces: np.ndarray, height: float) -> np.ndarray:
    """(K, 2) xy points where the faces' edges cross the plane z = height."""
    a = points[faces]  # (F, 3, 3)
    b = points[np.roll(faces, -1, axis=1)]
    za, zb = a[..., 2] - height, b[..., 2] - height
    crossing = (za < 0) != (zb < 0)
    t = za[crossing] / (za[crossing] - zb[crossing])
    return (a[crossing] + t[:, None] * (b[crossing] - a[crossing]))[:, :2]


def convex_hull_perimeter(points: np.ndarray) -> float:
    """Perimeter of the 2D convex hull (Andrew's monotone chain), same units as points."""
    if len(points) < 2:
        return 0.0
    order = np.lexsort((points[:, 1], points[:, 0]))
    # Python floats: the same IEEE doubles as numpy's scalars, at a tenth of their cost a turn.
    p = [tuple(q) for q in points[order].tolist()]

    def half(sequence: list[tuple[float, float]]) -> list[tuple[float, float]]:
        hull: list[tuple[float, float]] = []
        for q in sequence:
            while len(hull) >= 2 and _cross(hull[-2], hull[-1], q) <= 0:
                hull.pop()
            hull.append(q)
        return hull

    lower, upper = half(p), half(p[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    return float(np.linalg.norm(hull - np.roll(hull, -1, axis=0), axis=1).sum())


def _cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _section_hull_perimeter(points: np.ndarray, faces: np.ndarray, height: float) -> float:
    return convex_hull_perimeter(horizontal_section(points, faces, height))


def measurement_files(definitions: dict, cases: dict[str, tuple[np.ndarray, np.ndarray]]
                      ) -> tuple[dict, dict]:
    """(definitions file, test-vector file) for the bundle.

    cases: name -> (skin (V, 3), wrap (V, 3)). Vertices are stored as float32 and the expected
    values are measured on the float32-rounded vertices, so any implementation that reads
    the same bytes must reproduce them to round-off.
    """
    vectors = {"units": "meters", "cases": []}
    for name, (skin, wrap) in cases.items():
        skin32, wrap32 = skin.astype(np.float32), wrap.astype(np.float32)
        expected = measure(skin32.astype(np.float64), wrap32.astype(np.float64), definitions)
        vectors["cases"].append({"name": name, "vertex_count": len(skin),
                                 "skin_f32_base64": encode_f32(skin32),
                                 "wrap_f32_base64": encode_f32(wrap32), "expected": expected})
    return {"names": list(NAMES), **definitions}, vectors


def encode_f32(array: np.ndarray) -> str:
    """Little-endian float32 bytes as base64 (how the test vectors' vertices travel in JSON)."""
    return base64.b64encode(np.ascontiguousarray(array, dtype="<f4").tobytes()).decode("ascii")


def decode_f32(text: str, shape: tuple[int, ...]) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype="<f4").reshape(shape)
