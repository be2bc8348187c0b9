"""The measurement-locality term L_L (model/locality.py) on a toy linear decoder."""
import numpy as np
import pytest
import torch

from training.data.measurements import NAMES
from training.model.locality import LocalityPenalty

ROWS = 6  # a chain of rows 0-1-2-3-4-5; rows 0-2 lie outside every measurement's region
EDGES = np.array([[i, i + 1] for i in range(ROWS - 1)])
OUTSIDE = np.tile(np.r_[np.ones(3), np.zeros(3)], (7, 1))
ENTRIES = np.arange(7)
ARM, LEG = NAMES.index("arm_length"), NAMES.index("leg_length")


class ToyDecoder:
    """X (B, ROWS, 3) = rows on the x axis + Σ_i z_i · response[i]: each input moves rows linearly."""

    def __init__(self, response: np.ndarray):
        self.response = torch.as_tensor(response, dtype=torch.float32)  # (7, ROWS, 3) m per unit
        self.m_std = torch.full((7,), 0.05)
        self.base = torch.stack([torch.arange(ROWS, dtype=torch.float32) * 0.01, torch.zeros(ROWS), torch.zeros(ROWS)], 1)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        return self.base + torch.einsum("bi,irc->brc", z[:, :7], self.response)


def penalty(response: np.ndarray, which: int) -> float:
    anchored = np.array([name == "arm_length" for name in NAMES])
    term = LocalityPenalty(EDGES, OUTSIDE, anchored, ENTRIES, samples=4, change_m=0.02, edge_weight=10.0)

    class OneMeasurement:  # the rng draws only `which`
        def integers(self, high, size):
            return np.full(size, which)

        def choice(self, values, size):
            return np.ones(size)

    return float(term(ToyDecoder(response), torch.zeros(4, 7), OneMeasurement()))


def response_moving(rows: slice, vector=(0.0, 0.0, 0.01)) -> np.ndarray:
    response = np.zeros((7, ROWS, 3))
    response[:, rows] = vector
    return response


def test_a_response_inside_the_region_costs_nothing():
    # rows 4-5 move; the edge 3-4 has both ends' weight 0 (row 3 is the region's edge row)
    assert penalty(response_moving(slice(4, 6)), ARM) == pytest.approx(0.0, abs=1e-6)
    assert penalty(response_moving(slice(4, 6)), LEG) == pytest.approx(0.0, abs=1e-6)


def test_moving_the_outside_of_the_arm_costs_its_displacement():
    # outside rows 0-2 move 0.01 m per unit: 0.02 m / 0.05 m = 0.4 units -> 4 mm for 2 cm -> 2 mm per cm
    assert penalty(response_moving(slice(0, 6)), ARM) == pytest.approx(2.0, rel=1e-5)


def test_a_leg_edit_may_lift_what_lies_outside_but_not_deform_it():
    lifted = penalty(response_moving(slice(0, 6)), LEG)
    assert lifted == pytest.approx(0.0, abs=1e-6)
    stretched = np.zeros((7, ROWS, 3))
    stretched[:, :3, 0] = np.array([0.0, 0.01, 0.02])[:, None].T  # the outside rows spread apart
    assert penalty(stretched, LEG) > 0.1


def test_gradient_reaches_the_decoder_only():
    anchored = np.array([name == "arm_length" for name in NAMES])
    term = LocalityPenalty(EDGES, OUTSIDE, anchored, ENTRIES, samples=4, change_m=0.02, edge_weight=10.0)
    decoder = ToyDecoder(response_moving(slice(0, 6)))
    decoder.response.requires_grad_(True)
    z = torch.zeros(4, 7, requires_grad=True)
    term(decoder, z, np.random.default_rng(0)).backward()
    assert z.grad is None or float(z.grad.abs().sum()) == 0.0
    assert float(decoder.response.grad.abs().sum()) > 0
