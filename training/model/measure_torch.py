"""The seven measurements of measurements.py as a differentiable torch function of X.

Used by the measurement-consistency term of training (train.py): decode a code whose
measurement inputs were moved by δ, measure the decoded body, ask for m + δ. Same
definitions as the NumPy evaluator (rings and chains on the wrap; tape = convex hull of the
horizontal trunk section at the landmark's height); the choice of which edges cross the plane
and which cut points form the hull is made without gradient (it is piecewise constant), the
cut points and perimeter carry it.
"""
from __future__ import annotations

import numpy as np
import torch
from scipy.spatial import ConvexHull, QhullError

from training.data.measurements import CIRCUMFERENCES, LENGTHS
from training.geometry.operators import unique_edges


class DifferentiableMeasurements:
    """x (B, V + W, 3) m, rows skin then wrap outside E -> (B, 7) m, order measurements.NAMES."""

    def __init__(self, definitions: dict, vertex_count: int, wrap_vertices: np.ndarray):
        row_of_wrap = np.full(vertex_count, -1, np.int64)
        row_of_wrap[wrap_vertices] = vertex_count + np.arange(len(wrap_vertices))
        self.lengths = []
        for name in LENGTHS:
            chains = []
            for chain in definitions["lengths"][name]["chains"]:
                rows = [row_of_wrap[np.asarray(ring)] for ring in chain]
                if any((r < 0).any() for r in rows):
                    raise ValueError(f"{name}: a ring vertex lies in region E")
                chains.append([torch.as_tensor(r) for r in rows])
            self.lengths.append(chains)
        self.circumferences = []
        for name in CIRCUMFERENCES:
            definition = definitions["circumferences"][name]
            faces = np.asarray(definitions["triangle_sets"][definition["triangles"]])
            edges = unique_edges(faces)
            self.circumferences.append((torch.as_tensor(definition["landmarks"]), torch.as_tensor(edges)))

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        columns = []
        for chains in self.lengths:
            per_chain = []
            for chain in chains:
                centers = torch.stack([x[:, ring].mean(1) for ring in chain], 1)  # (B, K, 3)
                per_chain.append((centers[:, 1:] - centers[:, :-1]).norm(dim=-1).sum(1))
            columns.append(torch.stack(per_chain, 1).mean(1))
        detached = x.detach().cpu().numpy()
        for landmarks, edges in self.circumferences:
            height = x[:, landmarks, 2].mean(1)  # (B,)
            h = detached[:, landmarks.numpy(), 2].mean(1)
            e = edges.numpy()
            za, zb = detached[:, e[:, 0], 2] - h[:, None], detached[:, e[:, 1], 2] - h[:, None]
            crossing = (za < 0) != (zb < 0)  # (B, E), chosen without gradient
            perimeters = []
            for s in range(x.shape[0]):
                cut = torch.as_tensor(e[crossing[s]])
                a, b = x[s, cut[:, 0]], x[s, cut[:, 1]]
                t = (a[:, 2] - height[s]) / (a[:, 2] - b[:, 2])
                points = (a + t[:, None] * (b - a))[:, :2]
                perimeters.append(_hull_perimeter(points))
            columns.append(torch.stack(perimeters))
        return torch.stack(columns, 1)


def _hull_perimeter(points: torch.Tensor) -> torch.Tensor:
    if len(points) < 3:
        return points.sum() * 0
    try:
        order = ConvexHull(points.detach().cpu().double().numpy()).vertices  # counter-clockwise
    except QhullError:
        return points.sum() * 0
    hull = points[torch.as_tensor(order)]
    return (hull - hull.roll(-1, 0)).norm(dim=-1).sum()
