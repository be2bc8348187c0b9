"""The skin encoder (beyond the paper): skin (1, V, 3) m -> code z (1, 103).

It starts the browser's fit close to the answer, so that Adam needs few of its 100 steps. It
is fitted after the autoencoder, to predict the autoencoder's codes of the training samples
from their skins alone: PCA of the skin at the hierarchy's level-2 vertices (a few hundred;
fine detail adds nothing to a starting guess and would cost megabytes of download), then
ridge regression from the PCA coefficients to the code. Both steps are linear, so the ONNX
graph is one gather and two small matrix products.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import torch
from torch import nn


@dataclasses.dataclass(frozen=True)
class SkinEncoderConfig:
    level: int = 2  # hierarchy level whose vertices are read (0 = full resolution)
    components: int = 64  # PCA components of the level's skin
    ridge: float = 1e-3  # ridge weight, relative to the mean PCA variance


class SkinEncoder(nn.Module):
    """z = ((skin[keep] - mean) @ basis) @ weights + bias."""

    def __init__(self, keep: np.ndarray, mean: np.ndarray, basis: np.ndarray, weights: np.ndarray,
                 bias: np.ndarray):
        super().__init__()
        f32 = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32)
        self.register_buffer("keep", torch.as_tensor(np.asarray(keep), dtype=torch.int64))
        self.register_buffer("mean", f32(mean))  # (K * 3,)
        self.register_buffer("basis", f32(basis))  # (K * 3, C)
        self.register_buffer("weights", f32(weights))  # (C, 103)
        self.register_buffer("bias", f32(bias))  # (103,)

    def forward(self, skin: torch.Tensor) -> torch.Tensor:
        x = skin.index_select(1, self.keep).reshape(skin.shape[0], -1) - self.mean
        return (x @ self.basis) @ self.weights + self.bias


def level_vertices(keeps: list[np.ndarray], level: int) -> np.ndarray:
    """Full-resolution ids of the vertices kept at ``level`` (keeps: per step, into the finer level)."""
    if level < 1:
        raise ValueError("level must be >= 1 (level 0 is every vertex)")
    ids = np.asarray(keeps[0])
    for keep in keeps[1:level]:
        ids = ids[np.asarray(keep)]
    return ids


def fit_skin_encoder(skins: np.ndarray, codes: np.ndarray, keep: np.ndarray,
                     config: SkinEncoderConfig = SkinEncoderConfig()) -> SkinEncoder:
    """skins (S, V, 3) m and the autoencoder's codes (S, 103) of the same samples."""
    x = skins[:, keep].reshape(len(skins), -1).astype(np.float64)
    mean = x.mean(0)
    _, singular, vt = np.linalg.svd(x - mean, full_matrices=False)
    c = min(config.components, len(vt))
    basis = vt[:c].T  # (K * 3, C)
    coefficients = (x - mean) @ basis
    y_mean = codes.mean(0)
    gram = coefficients.T @ coefficients
    ridge = config.ridge * np.trace(gram) / c
    weights = np.linalg.solve(gram + ridge * np.eye(c), coefficients.T @ (codes - y_mean))
    return SkinEncoder(keep, mean, basis, weights, y_mean)
