"""Measurement edit directions in code space (beyond the paper).

The encoder also stores some of a measurement in the learned latents (the arm length in
z^B, for instance), so moving the measurement input alone changes the decoded body by less
than asked. An edit direction moves the whole code the way the training codes move with that
measurement while the other six stay fixed: the least-squares regression of every code entry
on the seven injected measurements, z ≈ c + A m. Row i of A is the direction for measurement
i, per unit of its normalized value; along it the measurement entry itself moves by exactly 1
and the other six measurement entries by exactly 0 (the regression of m on m is the identity).
"""
from __future__ import annotations

import numpy as np


def measurement_entries(layout: dict[str, slice]) -> np.ndarray:
    """Code indices of the 7 measurements in measurements.NAMES order."""
    return np.r_[np.arange(layout["lengths"].start, layout["lengths"].stop),
                 np.arange(layout["circumferences"].start, layout["circumferences"].stop)]


def edit_directions(codes: np.ndarray, entries: np.ndarray) -> np.ndarray:
    """(7, D) directions from training codes (S, D); entries: the measurement columns."""
    m = codes[:, entries]
    design = np.hstack([np.ones((len(codes), 1)), m])
    solution, *_ = np.linalg.lstsq(design, codes, rcond=None)
    directions = solution[1:]
    directions[:, entries] = np.eye(len(entries))  # exact, not up to rounding
    return directions
