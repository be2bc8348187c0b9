"""The trained model's codes of its training pairs: what the skin encoder, the start step, the
edit directions and the bundle's latent statistics are fitted on or computed from."""
from __future__ import annotations

import numpy as np
import torch

from training.data.dataset import TrainingData


def training_layers(data: TrainingData) -> np.ndarray:
    """X (S, V + W, 3) m of every training pair, in the order of ``training_codes``."""
    xs, _ = data.pair_table("train")
    return xs.reshape(-1, *xs.shape[2:])


def training_codes(model, data: TrainingData, chunk: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """(codes (S, 103), skins (S, V, 3)) of every training pair [skeleton, tissue]."""
    xs, ms = data.pair_table("train")
    x = xs.reshape(-1, *xs.shape[2:])
    m = ms.reshape(-1, ms.shape[-1])
    codes = []
    with torch.no_grad():
        for start in range(0, len(x), chunk):
            xb = torch.from_numpy(x[start:start + chunk])
            mb = torch.from_numpy(m[start:start + chunk])
            codes.append(model.assemble(model.encode(xb), mb).numpy())
    return np.concatenate(codes).astype(np.float64), x[:, :data.vertex_count]
