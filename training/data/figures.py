"""PNG figures of the data report (matplotlib, Agg). Meshes are drawn by a small orthographic
painter's renderer: triangles projected, sorted back to front and shaded by a headlight."""
from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

# View name -> (screen x axis, depth axis toward the viewer) in the body frame (z up, -y front).
VIEWS = {"front": (np.array([1.0, 0, 0]), np.array([0, -1.0, 0])),
         "side": (np.array([0, -1.0, 0]), np.array([-1.0, 0, 0])),
         "back": (np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]))}


def draw_mesh(ax, vertices: np.ndarray, faces: np.ndarray, view: str = "front",
              color=(0.85, 0.72, 0.62), alpha: float = 1.0, values: np.ndarray | None = None,
              cmap: str = "magma", vmax: float | None = None, offset: float = 0.0):
    """Draws a triangle mesh seen from `view`; `values` (V,) colours it as a heatmap."""
    right, toward = VIEWS[view]
    screen = np.stack([vertices @ right + offset, vertices[:, 2]], 1)
    depth = (vertices @ toward)[faces].mean(1)
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
    facing = normal @ toward
    keep = facing > 0
    order = np.flatnonzero(keep)[np.argsort(depth[keep])]
    shade = 0.35 + 0.65 * facing[order]
    if values is not None:
        face_values = values[faces[order]].mean(1)
        colormap = plt.get_cmap(cmap)
        rgb = colormap(face_values / (vmax or max(face_values.max(), 1e-9)))[:, :3]
    else:
        rgb = np.broadcast_to(np.asarray(color), (len(order), 3))
    rgba = np.concatenate([rgb * shade[:, None], np.full((len(order), 1), alpha)], 1)
    ax.add_collection(PolyCollection(screen[faces[order]], facecolors=rgba, edgecolors="none"))
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.axis("off")


def template_views(data, path: pathlib.Path) -> None:
    """Template skin (translucent) over the high-res skeleton and the wrap, front and side."""
    t = data.template
    fig, axes = plt.subplots(1, 4, figsize=(16, 9))
    for ax, view in zip(axes[:2], ("front", "side")):
        draw_mesh(ax, t.skeleton.vertices, t.skeleton.faces, view, color=(0.93, 0.9, 0.8))
        draw_mesh(ax, t.skin, data.topology.faces, view, alpha=0.25)
        ax.set_title(f"skin over skeleton, {view}")
    for ax, view in zip(axes[2:], ("front", "side")):
        draw_mesh(ax, t.skeleton.vertices, t.skeleton.faces, view, color=(0.93, 0.9, 0.8))
        draw_mesh(ax, t.wrap, data.topology.faces, view, color=(0.5, 0.6, 0.85), alpha=0.35)
        ax.set_title(f"skeleton wrap over bones, {view}")
    fig.suptitle(f"{data.population.sex} template: skin, wrap and bones (m, z up)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def tissues_on_one_skeleton(data, system, layers, path: pathlib.Path, count: int = 5) -> None:
    """Like the paper's Fig. 5: several soft tissues transferred onto one skeleton."""
    bmi = _bmi(data)
    tissues = np.argsort(bmi)[np.linspace(0, len(bmi) - 1, count).astype(int)]
    skeleton = int(np.argsort(data.skins[..., 2].max(1) - data.skins[..., 2].min(1))[len(bmi) // 2])
    fig, ax = plt.subplots(1, 1, figsize=(3.2 * (count + 1), 8))
    faces = data.topology.faces
    draw_mesh(ax, data.skins[skeleton], faces, "front", color=(0.7, 0.75, 0.85), offset=0.0)
    for column, tissue in enumerate(tissues, start=1):
        skin = system.transfer(layers, skeleton, int(tissue))
        draw_mesh(ax, skin, faces, "front", offset=1.1 * column)
        ax.text(1.1 * column, skin[:, 2].min() - 0.08, f"tissue of #{tissue}\nBMI {bmi[tissue]:.1f}",
                ha="center", fontsize=9)
    ax.text(0, data.skins[skeleton][:, 2].min() - 0.08, f"skeleton #{skeleton}\n(own tissue)",
            ha="center", fontsize=9)
    ax.set_title("soft tissues of five subjects (by BMI) on one skeleton, volumetric transfer")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def population_histograms(data, path: pathlib.Path) -> None:
    skins = data.skins
    stature = skins[..., 2].max(1) - skins[..., 2].min(1)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    axes[0].hist(stature, bins=12, color="#5a7fb5")
    axes[0].set_xlabel("height (m)")
    axes[1].hist(_bmi(data), bins=12, color="#b5805a")
    axes[1].set_xlabel("BMI (kg/m²), volume × 980 kg/m³ / height²")
    for ax in axes:
        ax.set_ylabel("subjects")
    fig.suptitle(f"{data.population.sex}: {len(skins)} subjects, seed {data.population.seed}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def method_error_maps(data, vertex_errors: dict[str, np.ndarray], path: pathlib.Path) -> None:
    """Mean per-vertex distance to anny's ground truth over all N² pairs, per method (mm)."""
    totals = {method: error * 1e3 for method, error in vertex_errors.items()}
    vmax = max(np.percentile(v, 99) for v in totals.values())
    fig, axes = plt.subplots(1, 3, figsize=(13, 8))
    template = data.template.skin
    for ax, (method, error) in zip(axes, totals.items()):
        draw_mesh(ax, template, data.topology.faces, "front", values=error, vmax=vmax)
        ax.set_title(f"{method}: mean {error.mean():.1f} mm")
    mappable = plt.cm.ScalarMappable(cmap="magma", norm=plt.Normalize(0, vmax))
    fig.colorbar(mappable, ax=axes, shrink=0.6, label="distance to anny ground truth (mm)")
    n = len(data.skins)
    fig.suptitle(f"where each transfer errs, all {n * n} pairs ({data.population.sex})")
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _bmi(data) -> np.ndarray:
    from training.data.population import body_mass_index

    return body_mass_index(data.skins)


def joint_motion(data, path: pathlib.Path, count: int = 6) -> None:
    """anny's own rig joints of one skeleton under several soft tissues (the ground truth's
    plausibility): joints that should stay put move with weight."""
    from training.data import body_model

    bmi = _bmi(data)
    tissues = np.argsort(bmi)[np.linspace(0, len(bmi) - 1, count).astype(int)]
    skeleton = np.zeros(count, dtype=int)
    bodies = body_model.rest_bodies(*data.population.combine(skeleton, tissues))
    fig, axes = plt.subplots(1, 2, figsize=(10, 9))
    colors = plt.get_cmap("viridis")(np.linspace(0, 1, count))
    for ax, (view, axis) in zip(axes, (("front", 0), ("side", 1))):
        for heads, color, tissue in zip(bodies.bone_heads, colors, tissues):
            ax.scatter(heads[:, axis] * (-1 if view == "side" else 1), heads[:, 2], s=6, color=color,
                       label=f"tissue of #{tissue}, BMI {bmi[tissue]:.1f}")
        ax.set_aspect("equal")
        ax.set_title(f"rig joints of skeleton #0, {view} (m)")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("anny's joints move with soft tissue alone (knee, neck): part of the ground-truth error")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
