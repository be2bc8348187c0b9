"""Measurement locality, L_L (beyond the paper): a measurement input changes only its region.

The paper shows locality (Fig. 11) as an outcome of the split latent code; nothing in its loss
asks for it, and in our model the arm-length input alone moved the legs by a third of what it
moved the arm (the report's ``locality_leg_to_arm_ratio``): stature drives all three lengths,
so the decoder had learned to read some of the legs from the arm input. L_L asks for the
decoder's response to each measurement input to stay in that measurement's region:

  - each of the first ``samples`` codes of a batch gets one measurement input (drawn per code)
    moved by ±``change_m`` (in its normalized units), and is decoded;
  - outside the measurement's region (edit_directions.outside_weights: the skinning weight
    off its bones, or off a band around a circumference's landmark) the mesh's edge vectors
    should not change: a longer leg may lift the body above it, which changes no edge there;
  - for the arm (edit_directions.ANCHORED) nothing outside should move at all.

The penalty is in millimetres of change per centimetre of input: the weighted mean edge-vector
change times ``edge_weight`` (an edge changes by far less than the body moves), plus for the
arm the weighted mean displacement. Whether
the input still moves its own measurement by the right amount is the consistency term's
job (train.consistency_loss); together they ask the input alone to behave like the app's
edit direction.
"""
from __future__ import annotations

import numpy as np
import torch

from training.data.measurements import NAMES
from training.model.edit_directions import ANCHORED, measurement_entries, measurement_outside_weights, row_edges


class LocalityPenalty:
    """L_L of a batch: callable(model, z (B, 103), rng) -> mm per cm (scalar).

    edges: (E, 2) rows of X; outside: (7, R) per measurement (measurements.NAMES order) how
    much each row lies outside its region; anchored: (7,) bool, whose outside rows must not
    move at all; entries: (7,) the measurement inputs' code indices; model: anything with
    ``m_std`` (7,) and ``decode``."""

    def __init__(self, edges: np.ndarray, outside: np.ndarray, anchored: np.ndarray, entries: np.ndarray,
                 samples: int, change_m: float, edge_weight: float):
        self.edges = torch.as_tensor(edges)
        self.edge_weights = torch.as_tensor(0.5 * (outside[:, edges[:, 0]] + outside[:, edges[:, 1]]), dtype=torch.float32)
        self.row_weights = torch.as_tensor(outside * anchored[:, None], dtype=torch.float32)  # 0 but anchored
        self.entries = torch.as_tensor(entries)
        self.samples = samples
        self.change_m = change_m
        self.edge_weight = edge_weight

    @classmethod
    def for_data(cls, data, layout: dict[str, slice], samples: int, change_m: float, band_m: float,
                 edge_weight: float) -> "LocalityPenalty":
        """On a data set's template and anny's topology (dataset.TrainingData)."""
        from training.data import body_model

        topology = body_model.topology()
        edges, row_vertex = row_edges(topology.faces, data.vertex_count, data.wrap_vertices)
        outside = measurement_outside_weights(data, band_m)
        rows = np.stack([outside[name][row_vertex] for name in NAMES])  # (7, R)
        anchored = np.array([name in ANCHORED for name in NAMES])
        return cls(edges, rows, anchored, measurement_entries(layout), samples, change_m, edge_weight)

    def __call__(self, model, z: torch.Tensor, rng: np.random.Generator) -> torch.Tensor:
        """The codes' change is the decoder's alone: the codes are detached and decoded again
        beside their moved copies (through the batch's own decoding the encoder would learn to
        move codes toward their moved copies)."""
        k = min(self.samples, len(z))
        which = torch.as_tensor(rng.integers(len(NAMES), size=k))
        sign = torch.as_tensor(rng.choice([-1.0, 1.0], size=k), dtype=z.dtype)
        base = z[:k].detach()
        moved = base.clone()
        moved[torch.arange(k), self.entries[which]] += sign * self.change_m / model.m_std[which]
        decoded = model.decode(torch.cat([base, moved]))
        change = decoded[k:] - decoded[:k]  # (k, R, 3) m
        edge_change = (change[:, self.edges[:, 0]] - change[:, self.edges[:, 1]]).norm(dim=-1)  # (k, E)
        w_edge = self.edge_weights[which]
        penalty = self.edge_weight * (w_edge * edge_change).sum(1) / w_edge.sum(1)
        w_row = self.row_weights[which]
        anchored = w_row.sum(1) > 0
        if anchored.any():
            moved_rows = (w_row * change.norm(dim=-1)).sum(1) / w_row.sum(1).clamp_min(1e-12)
            penalty = penalty + torch.where(anchored, moved_rows, torch.zeros_like(moved_rows))
        return penalty.mean() * 1e3 / (self.change_m * 1e2)
