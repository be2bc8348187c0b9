"""Example scans for the browser's "try an example" (public/examples/).

Each is a held-out test subject's own skin (its skeleton and its tissue, never seen in
training) in the template topology, with 1 mm Gaussian noise per coordinate, written as a
scanner would: one OBJ in meters, one binary PLY in meters, one OBJ in millimeters.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from training.data.dataset import DataConfig, TrainingData

NOISE_M = 1e-3
EXAMPLES = (("female-a.obj", "female", "m", 0), ("male-b.ply", "male", "m", 1),
            ("female-c-mm.obj", "female", "mm", 2))


def write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray, comment: str) -> None:
    lines = [f"# {comment}"] + [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def write_binary_ply(path: Path, vertices: np.ndarray, faces: np.ndarray, comment: str) -> None:
    header = ("ply\nformat binary_little_endian 1.0\n"
              f"comment {comment}\nelement vertex {len(vertices)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    face_records = np.zeros(len(faces), dtype=[("n", "u1"), ("ids", "<i4", (3,))])
    face_records["n"], face_records["ids"] = 3, faces
    path.write_bytes(header.encode("ascii") + np.ascontiguousarray(vertices, "<f4").tobytes()
                     + face_records.tobytes())


def write_examples(out: Path, subjects: int, seed: int = 0) -> list[dict]:
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    listing, data = [], {}
    for name, sex, units, pick in EXAMPLES:
        if sex not in data:
            data[sex] = TrainingData(DataConfig(sex=sex, subjects=subjects))
        d = data[sex]
        subject = int(d.splits["test"][pick])
        skin = d.skins[subject] + rng.normal(0.0, NOISE_M, d.skins[subject].shape)
        scale = 1000.0 if units == "mm" else 1.0
        comment = f"TailorMe example: {sex} test subject {subject} of {subjects}, 1 mm noise, units {units}"
        faces = d.topology.faces
        if name.endswith(".obj"):
            write_obj(out / name, skin * scale, faces, comment)
        else:
            write_binary_ply(out / name, skin * scale, faces, comment)
        listing.append({"file": name, "sex": sex, "units": units, "test_subject": subject,
                        "noise_mm": NOISE_M * 1e3, "vertices": int(len(skin))})
    (out / "examples.json").write_text(json.dumps({"examples": listing, "seed": seed}, indent=1) + "\n")
    return listing
