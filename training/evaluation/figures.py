"""Figures of the model report: the per-vertex error heatmap (the paper's Fig. 9)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def error_heatmap(skin: np.ndarray, wrap: np.ndarray, wrap_vertices: np.ndarray, faces: np.ndarray,
                  per_row_mm: np.ndarray, path: Path, title: str) -> Path:
    """Front and back views of the mean per-vertex error on the skin and on the wrap."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    v = len(skin)
    skin_error = per_row_mm[:v]
    wrap_error = np.full(v, np.nan)
    wrap_error[wrap_vertices] = per_row_mm[v:]
    outside = np.isin(faces, wrap_vertices).all(1)
    vmax = float(np.nanpercentile(per_row_mm, 99))
    fig, axes = plt.subplots(1, 4, figsize=(12, 6))
    panels = [(skin, faces, skin_error, "skin, front", 1), (skin, faces, skin_error, "skin, back", -1),
              (wrap, faces[outside], wrap_error, "wrap, front", 1), (wrap, faces[outside], wrap_error, "wrap, back", -1)]
    for ax, (points, tris, values, name, side) in zip(axes, panels):
        # Painter's order: faces sorted far to near along the view direction (-y is the front).
        depth = points[tris].mean(1)[:, 1] * side
        order = np.argsort(-depth)
        tri = Triangulation(points[:, 0] * side, points[:, 2], tris[order])
        face_values = np.nan_to_num(values[tris[order]].mean(1))
        image = ax.tripcolor(tri, facecolors=face_values, cmap="inferno", vmin=0, vmax=vmax)
        ax.set_title(name)
        ax.set_aspect("equal")
        ax.axis("off")
    fig.colorbar(image, ax=axes, shrink=0.6, label="mean error over the test split (mm)")
    fig.suptitle(f"Autoencoder reconstruction error per vertex, {title}")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
