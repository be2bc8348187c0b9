"""Small writers of the raw-scan formats the browser reads (src/scan/raw/): Wavefront OBJ, PLY
(binary little endian and ASCII), binary STL and GLB. Positions are float32 in the file's units;
triangles are 0-based (N, 3) arrays, None for a point cloud.

What each writes, matched to its reader:
- OBJ: `v x y z` lines, then `f a b c` lines (1-based); a point cloud has no `f` lines.
- PLY: a `vertex` element of float x, y, z and, for a mesh, a `face` element whose
  `vertex_indices` is a list of uchar count and int indices.
- STL: the 80-byte header (not starting with "solid", so it is not taken for ASCII), the
  triangle count, 50 bytes per triangle (normal, three corners, a zero attribute); STL has no
  shared vertices (the reader welds identical corners) and no point clouds.
- GLB: glTF 2.0, one JSON chunk and one BIN chunk; one mesh of one primitive, POSITION (float
  VEC3 with its min and max) and, for a mesh, uint32 indices in mode 4 (triangles), else mode 0
  (points); the node may carry a translation, which the reader applies.
"""
from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

FORMATS = ("obj", "ply-binary", "ply-ascii", "stl-binary", "glb")
EXTENSIONS = {"obj": "obj", "ply-binary": "ply", "ply-ascii": "ply", "stl-binary": "stl", "glb": "glb"}
MESH_ONLY = ("stl-binary",)


def _rows(values: np.ndarray, prefix: str, pattern: str) -> str:
    if len(values) == 0:
        return ""
    line = prefix + pattern + "\n"
    return (line * len(values)) % tuple(values.ravel().tolist())


def write_obj(path: Path, points: np.ndarray, triangles: np.ndarray | None) -> None:
    text = ["# raw body scan\n", _rows(points.astype(np.float32).astype(np.float64), "v ", "%.7g %.7g %.7g")]
    if triangles is not None:
        text.append(_rows(triangles.astype(np.int64) + 1, "f ", "%d %d %d"))
    Path(path).write_text("".join(text))


def _ply_header(kind: str, points: np.ndarray, triangles: np.ndarray | None) -> str:
    lines = ["ply", f"format {kind} 1.0", "comment raw body scan", f"element vertex {len(points)}",
             "property float x", "property float y", "property float z"]
    if triangles is not None:
        lines += [f"element face {len(triangles)}", "property list uchar int vertex_indices"]
    return "\n".join(lines + ["end_header"]) + "\n"


def write_ply_binary(path: Path, points: np.ndarray, triangles: np.ndarray | None) -> None:
    with open(path, "wb") as out:
        out.write(_ply_header("binary_little_endian", points, triangles).encode("ascii"))
        out.write(np.ascontiguousarray(points, dtype="<f4").tobytes())
        if triangles is not None:
            rows = np.empty(len(triangles), dtype=[("n", "u1"), ("corners", "<i4", (3,))])
            rows["n"] = 3
            rows["corners"] = triangles
            out.write(rows.tobytes())


def write_ply_ascii(path: Path, points: np.ndarray, triangles: np.ndarray | None) -> None:
    text = [_ply_header("ascii", points, triangles), _rows(points.astype(np.float32).astype(np.float64), "", "%.7g %.7g %.7g")]
    if triangles is not None:
        text.append(_rows(triangles.astype(np.int64), "3 ", "%d %d %d"))
    Path(path).write_text("".join(text))


def write_stl_binary(path: Path, points: np.ndarray, triangles: np.ndarray) -> None:
    if triangles is None or len(triangles) == 0:
        raise ValueError("STL holds triangles only: a point cloud cannot be written as STL")
    corners = points.astype(np.float32)[triangles]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.where(length > 0, normal / np.where(length > 0, length, 1), 0)
    rows = np.zeros(len(triangles), dtype=[("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])
    rows["normal"], rows["corners"] = normal, corners
    header = b"binary STL, raw body scan".ljust(80, b" ")
    with open(path, "wb") as out:
        out.write(header + struct.pack("<I", len(triangles)))
        out.write(rows.tobytes())


def glb_bytes(points: np.ndarray, triangles: np.ndarray | None, translation: np.ndarray | None = None) -> bytes:
    positions = np.ascontiguousarray(points, dtype="<f4")
    blobs = [positions.tobytes()]
    accessors = [{"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3",
                  "min": positions.min(0).tolist(), "max": positions.max(0).tolist()}]
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(blobs[0]), "target": 34962}]
    primitive: dict = {"attributes": {"POSITION": 0}, "mode": 0}
    if triangles is not None:
        blobs.append(np.ascontiguousarray(triangles, dtype="<u4").tobytes())
        views.append({"buffer": 0, "byteOffset": len(blobs[0]), "byteLength": len(blobs[1]), "target": 34963})
        accessors.append({"bufferView": 1, "componentType": 5125, "count": int(triangles.size), "type": "SCALAR"})
        primitive = {"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}
    node: dict = {"mesh": 0}
    if translation is not None:
        node["translation"] = [float(v) for v in translation]
    binary = b"".join(blobs)
    binary += b"\0" * (-len(binary) % 4)
    document = {"asset": {"version": "2.0", "generator": "tailorme scan benchmark"}, "scene": 0,
                "scenes": [{"nodes": [0]}], "nodes": [node], "meshes": [{"primitives": [primitive]}],
                "accessors": accessors, "bufferViews": views, "buffers": [{"byteLength": len(binary)}]}
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return b"".join([struct.pack("<4sII", b"glTF", 2, total), struct.pack("<I4s", len(text), b"JSON"), text,
                     struct.pack("<I4s", len(binary), b"BIN\0"), binary])


def write_glb(path: Path, points: np.ndarray, triangles: np.ndarray | None, translation: np.ndarray | None = None) -> None:
    Path(path).write_bytes(glb_bytes(points, triangles, translation))


def write_scan(path: Path, file_format: str, points: np.ndarray, triangles: np.ndarray | None,
               node_translation: np.ndarray | None = None) -> None:
    """Writes one scan; node_translation (GLB only) is kept out of the positions, in the node."""
    if file_format == "obj":
        write_obj(path, points, triangles)
    elif file_format == "ply-binary":
        write_ply_binary(path, points, triangles)
    elif file_format == "ply-ascii":
        write_ply_ascii(path, points, triangles)
    elif file_format == "stl-binary":
        write_stl_binary(path, points, triangles)
    elif file_format == "glb":
        write_glb(path, points, triangles, node_translation)
    else:
        raise ValueError(f"unknown scan format {file_format!r}; one of {', '.join(FORMATS)}")
