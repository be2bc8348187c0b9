"""The skin encoder (beyond the paper): skin (1, V, 3) m -> code z (1, 103).

It starts the browser's fit close to the answer, so that Adam needs few of its 100 steps. It
is fitted after the autoencoder, to predict the autoencoder's codes of the training samples
from their skins alone: PCA of the skin at the hierarchy's level-2 vertices (a few hundred;
fine detail adds nothing to a starting guess and would cost megabytes of download), then
ridge regression from the PCA coefficients to the code. Both steps are linear, so the ONNX
graph is one gather and two small matrix products.

The ridge fit learns the autoencoder's *encoder* codes, and those are not the codes that fit a
new skin best: on the female test split they decode to 4.2 mm (Eq. 10; a one-off check) where
an lr-0.02 fit reached 2.3 mm (docs/notes/model.md). So the ridge weights are then refined through the frozen decoder on the L1
distance of the decoded sample to the training sample, skin and skeleton wrap
(``refine_skin_encoder``; amortized fitting). The graph stays the same; only its weights and
bias change. The refinement costs minutes, so ``skin_encoder_for`` caches it, keyed by the
model's weights, the training data and the config; evaluation and export then use the very
same encoder.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
from pathlib import Path
from typing import Callable

import numpy as np
import torch
from torch import nn

from training.model.network import sparse_products

CACHE_DIR = Path(os.environ.get("TAILORME_CACHE", Path.home() / ".cache" / "tailorme")) / "skin-encoder"


@dataclasses.dataclass(frozen=True)
class SkinEncoderConfig:
    level: int = 2  # hierarchy level whose vertices are read (0 = full resolution)
    components: int = 64  # PCA components of the level's skin
    ridge: float = 1e-3  # ridge weight, relative to the mean PCA variance
    # Refinement through the frozen decoder (0 steps: the ridge fit alone).
    # 1,500: with the decoder's sparse products a step is several times cheaper than with
    # gathers (750 took 13 min a sex with them).
    refine_steps: int = 1500
    refine_batch: int = 32
    # Refine against both layers (the decoded skin and skeleton wrap against the training
    # sample's). Against the skin alone the fits came out as good (female 3.07 vs 3.08 mm) but
    # the skeleton inferred from them was 0.9 mm worse (3.96 vs 3.02 mm; reports of 66fa6f6).
    refine_with_wrap: bool = True
    refine_lr: float = 0.01  # Adam lr relative to the mean magnitude of each refined tensor;
    # constant for the first half of the steps, then falling linearly to a tenth (the batch
    # noise otherwise leaves the test error swinging by ±0.1 mm from one step to the next)
    seed: int = 0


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


def refine_skin_encoder(encoder: SkinEncoder, decode: Callable[[torch.Tensor], torch.Tensor],
                        skins: np.ndarray, config: SkinEncoderConfig = SkinEncoderConfig(),
                        targets: np.ndarray | None = None, log_every: int = 100) -> tuple[SkinEncoder, list[float]]:
    """Adam on the encoder's weights and bias (basis and mean fixed) against the mean L1
    distance of decode(encoder(skin)) to the sample's targets (S, R, 3) m (default: the skins
    (S, V, 3) themselves), over random batches of training samples. decode: z (B, 103) ->
    (B, R, 3) m; its parameters are not touched. Returns the refined encoder and the batch
    losses (m)."""
    weights = encoder.weights.detach().clone().requires_grad_(True)
    bias = encoder.bias.detach().clone().requires_grad_(True)
    optimizer = torch.optim.Adam([
        {"params": [weights], "lr": config.refine_lr * float(weights.detach().abs().mean())},
        {"params": [bias], "lr": config.refine_lr * float(bias.detach().abs().mean().clamp_min(1e-6))}])
    rng = np.random.default_rng(config.seed)
    all_skins = torch.from_numpy(np.asarray(skins, np.float32))
    all_targets = all_skins if targets is None else torch.from_numpy(np.asarray(targets, np.float32))
    with torch.no_grad():
        coefficients = (all_skins.index_select(1, encoder.keep).reshape(len(all_skins), -1)
                        - encoder.mean) @ encoder.basis
    half = config.refine_steps // 2
    schedule = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda done: 1.0 if done < half else 1.0 - 0.9 * (done - half) / max(1, config.refine_steps - half))
    losses = []
    for step in range(1, config.refine_steps + 1):
        rows = torch.from_numpy(rng.choice(len(all_skins), min(config.refine_batch, len(all_skins)), replace=False))
        loss = (decode(coefficients[rows] @ weights + bias) - all_targets[rows]).abs().mean()
        grads = torch.autograd.grad(loss, [weights, bias])
        for tensor, grad in zip((weights, bias), grads):
            tensor.grad = grad
        optimizer.step()
        schedule.step()
        losses.append(float(loss.detach()))
        if log_every and step % log_every == 0:
            recent = np.mean(losses[-log_every:]) * 1e3
            print(f"skin encoder refinement {step}/{config.refine_steps}: L1 {recent:.3f} mm", file=sys.stderr, flush=True)
    refined = SkinEncoder(encoder.keep, encoder.mean, encoder.basis, weights.detach(), bias.detach())
    return refined, losses


def _cache_key(model: nn.Module, arrays: tuple[np.ndarray, ...], config: SkinEncoderConfig) -> str:
    digest = hashlib.sha256(json.dumps(dataclasses.asdict(config), sort_keys=True).encode())
    for name, tensor in sorted(model.state_dict().items()):
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    for array in arrays:
        digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()[:20]


def skin_encoder_for(model, skins: np.ndarray, codes: np.ndarray, config: SkinEncoderConfig = SkinEncoderConfig(),
                     layers: np.ndarray | None = None, cache_dir: Path | None = CACHE_DIR) -> tuple[SkinEncoder, dict]:
    """The bundle's skin encoder for a trained model: ridge fit on the training pairs' skins
    (S, V, 3) and codes (S, 103), then refined through the model's decoder against the skins or,
    with ``config.refine_with_wrap``, against both layers, ``layers`` (S, rows, 3): the pairs'
    X, skin then wrap outside E. Cached in cache_dir (None: no cache). Returns the encoder and a
    summary (ridge and refined training loss)."""
    with_wrap = config.refine_with_wrap and config.refine_steps > 0
    if with_wrap and layers is None:
        raise ValueError("refine_with_wrap needs the training pairs' layers")
    key = _cache_key(model, (skins, codes) + ((layers,) if with_wrap else ()), config)
    path = cache_dir / f"skin-encoder-{key}.pt" if cache_dir is not None else None
    keep = level_vertices([p.keep.numpy() for p in model.skin.pools], config.level)
    if path is not None and path.exists():
        saved = torch.load(path, map_location="cpu", weights_only=True)
        encoder = SkinEncoder(keep, saved["mean"], saved["basis"], saved["weights"], saved["bias"])
        return encoder, json.loads(saved["summary"])
    encoder = fit_skin_encoder(skins, codes, keep, config)
    summary: dict = {"config": dataclasses.asdict(config)}
    if config.refine_steps:
        vertex_count = skins.shape[1]
        decode = model.decode if with_wrap else lambda z: model.decode(z)[:, :vertex_count]
        with sparse_products(model):  # faster in torch eager; off again before export's graphs
            encoder, losses = refine_skin_encoder(encoder, decode, skins, config, layers if with_wrap else None)
        tail = max(1, min(100, len(losses)))
        summary.update({"refine_first_loss_mm": losses[0] * 1e3,
                        "refine_last_loss_mm": float(np.mean(losses[-tail:])) * 1e3})
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"mean": encoder.mean, "basis": encoder.basis, "weights": encoder.weights,
                    "bias": encoder.bias, "summary": json.dumps(summary)}, path)
    return encoder, summary
