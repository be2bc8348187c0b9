"""The start step (beyond the paper): Gauss-Newton steps that take the skin encoder's guess
closer to the skin before the paper's Adam fit begins.

Why: the paper's first Adam step moves every one of the 103 latents by lr = 0.075 sigma at once
(with betas (0.5, 0.5) the first step is lr times the gradient's sign). From the skin encoder's
guess, about 3.4 mm from a test skin (Eq. 10), that step overshoots; the loss rises by more
than 10 % and the fit keeps the guess. The start decides the result.

The step is the decoder's linearization at the mean code, prefactorized once:
    u_S' = u_S + K (skin[keep] - g(z)[keep]),   K = (J_S^T J_S + r I)^-1 J_S^T,
with u the code in sigma units (as the fit uses), S the latents the step moves, J_S = d
g_skin[keep] / d u_S at the mean code, and r = ridge times the mean diagonal of J_S^T J_S.

S is the 48 learned soft-tissue latents. The skeleton stays the skin encoder's, which was
refined against skin and skeleton wrap together, and the soft tissue explains what the skin
still misses. Moving every latent fits the skin closer but lets the skeleton absorb the
residual the autoencoder cannot represent (validation split, female, 3 steps: skin 2.69 vs
2.83 mm, skeleton wrap 5.21 vs 3.10 mm, Eq. 10). The four circumference inputs stay the
encoder's too: they are what the sliders show in centimeters, and a step over them fitted the
skin about as well (2.86 vs 2.89 mm on 60 female test pairs, a one-off check) but moved them
away from the scan's own circumferences (waist 2.8 -> 4.3 cm, abdomen 2.2 -> 4.0 cm mean
absolute difference).

K has sigma folded in, so the graph is one gather, a subtraction and two matrix products (the
second places the |S| entries into the code): the skin vertices kept at hierarchy level 3 (209
of them) keep it at about 0.13 MB of the bundle. Each step needs one decode of the current
code, which the browser runs with decoder.onnx, so the step's graph holds no decoder.
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
import torch
from torch import nn

from training.model.network import ModelConfig, latent_layout, sparse_products
from training.model.skin_encoder import level_vertices


@dataclasses.dataclass(frozen=True)
class StartStepConfig:
    level: int = 3  # the hierarchy level whose skin vertices the step reads
    # Ridge relative to the mean diagonal of J_S^T J_S. Picked on the validation split (female
    # and male, from 0.03, 0.1, 0.3; with the circumferences in S), not on the test split.
    ridge: float = 0.1
    # Validation split, ridge 0.1, soft latents with the circumferences: skin 3.03 / 2.87 / 2.83
    # mm (female) and 2.94 / 2.80 / 2.77 mm (male) after 1 / 2 / 3 steps, from 3.64 / 3.62 mm.
    steps: int = 3


class StartStep(nn.Module):
    """z' = z + (gain @ (skin[keep] - decoded[keep]) flattened) placed at the moved latents;
    decoded may hold more rows than the skin (the decoder's skin-then-wrap output), since only
    skin rows are gathered."""

    def __init__(self, keep: np.ndarray, gain: np.ndarray, moved: np.ndarray):
        super().__init__()
        moved = np.asarray(moved, bool)
        placement = np.zeros((int(moved.sum()), len(moved)), np.float32)
        placement[np.arange(len(placement)), np.flatnonzero(moved)] = 1.0
        self.register_buffer("keep", torch.as_tensor(np.asarray(keep), dtype=torch.int64))
        self.register_buffer("gain", torch.as_tensor(np.asarray(gain), dtype=torch.float32))  # (|S|, 3K)
        self.register_buffer("placement", torch.from_numpy(placement))  # (|S|, D)

    def forward(self, skin: torch.Tensor, decoded: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        residual = (skin.index_select(1, self.keep) - decoded.index_select(1, self.keep)).reshape(skin.shape[0], -1)
        return z + (residual @ self.gain.T) @ self.placement


def learned_soft_latents(config: ModelConfig) -> np.ndarray:
    """(D,) bool: the learned soft-tissue latents (not the injected circumferences)."""
    moved = np.zeros(config.latent_size, bool)
    moved[dict(latent_layout(config))["soft"]] = True
    return moved


def gauss_newton_start_step(decode_skin: Callable[[torch.Tensor], torch.Tensor], code_mean: np.ndarray,
                            code_sigma: np.ndarray, keep: np.ndarray, moved: np.ndarray,
                            config: StartStepConfig = StartStepConfig()) -> StartStep:
    """The step for a decoder; decode_skin: z (B, D) -> skin (B, V, 3) m. code_mean and
    code_sigma (D,) are the training codes' (the fit's sigma units); moved (D,) bool: the
    latents the step changes (``learned_soft_latents`` for the bundle's)."""
    mean = torch.as_tensor(code_mean, dtype=torch.float32)
    sigma = torch.as_tensor(code_sigma, dtype=torch.float32)
    ids = torch.as_tensor(np.asarray(keep), dtype=torch.int64)

    def kept_skin(units: torch.Tensor) -> torch.Tensor:
        return decode_skin((mean + sigma * units)[None])[0].index_select(0, ids).reshape(-1)

    columns = torch.from_numpy(np.flatnonzero(np.asarray(moved, bool)))
    jacobian = torch.func.jacfwd(kept_skin)(torch.zeros_like(mean)).detach().double()[:, columns]  # (3K, |S|)
    normal = jacobian.T @ jacobian
    ridge = config.ridge * torch.trace(normal) / len(normal)
    gain = torch.linalg.solve(normal + ridge * torch.eye(len(normal), dtype=normal.dtype), jacobian.T)
    return StartStep(keep, (sigma.double()[columns, None] * gain).float().numpy(), moved)


def bundle_start_step(model, codes: np.ndarray, config: StartStepConfig = StartStepConfig()) -> StartStep:
    """The bundle's step for a trained model: its skin decoder, the training codes (S, D) for the
    sigma units, the level-``config.level`` skin vertices, the learned soft latents. Evaluation
    and export both build it here, so the report measures the graph the browser runs."""
    skin_rows = model.split
    keep = level_vertices([p.keep.numpy() for p in model.skin.pools], config.level)
    with sparse_products(model, False):  # the Jacobian is torch.func.jacfwd's
        return gauss_newton_start_step(lambda z: model.decode(z)[:, :skin_rows], codes.mean(0), codes.std(0),
                                       keep, learned_soft_latents(model.config), config)


def refine_start(step: StartStep, decode_skin: Callable[[torch.Tensor], torch.Tensor], skins: torch.Tensor,
                 z: torch.Tensor, steps: int, chunk: int = 49) -> torch.Tensor:
    """``steps`` start steps from codes z (B, D) toward skins (B, V, 3) m, in chunks; per row, the
    code of least skin L1 among z and each step's, as the browser's FitModel.start keeps it (a
    learned step may overshoot on a skin unlike the training ones, and the start must never be
    worse than the encoder's code)."""
    out = []
    with torch.no_grad():
        for i in range(0, len(z), chunk):
            zi, si = z[i:i + chunk], skins[i:i + chunk]
            best, best_loss = zi, torch.full((len(zi),), float("inf"))
            for done in range(steps + 1):
                decoded = decode_skin(zi)
                loss = (decoded[:, :si.shape[1]] - si).abs().mean((1, 2))
                better = loss < best_loss
                best, best_loss = torch.where(better[:, None], zi, best), torch.where(better, loss, best_loss)
                if done < steps:
                    zi = step(si, decoded, zi)
            out.append(best)
    return torch.cat(out) if out else z
