"""Small generated two-layer meshes whose answers are known (no anny needed)."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh


@pytest.fixture(scope="session")
def sphere_layers():
    """Skin: unit icosphere (642 vertices); wrap: the same at radius 0.6; E: the top cap."""
    sphere = trimesh.creation.icosphere(subdivisions=3)
    skin = np.asarray(sphere.vertices, dtype=np.float64)
    faces = np.asarray(sphere.faces, dtype=np.int64)
    e_mask = skin[:, 2] > 0.85
    return skin, 0.6 * skin, faces, e_mask


def deformed(points: np.ndarray, scale: tuple[float, float, float], bulge: float = 0.0) -> np.ndarray:
    """An anisotropic scaling plus a smooth bulge along +x (a 'belly')."""
    out = points * np.asarray(scale)
    out[:, 0] += bulge * np.maximum(points[:, 0], 0) ** 2
    return out
