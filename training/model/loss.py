"""Training loss (Section 4.2): L = L_R + β L_Q (Eq. 5).

L_R: mean L1 reconstruction error over all four samples of every quadruplet, in millimetres
(``reconstruction="mm"``, the default) or in normalized coordinates (|X_hat - X| / std per
vertex coordinate, ``"normalized"``). The paper does not print its L1 units; they set how β
weighs the two terms. With 16 quadruplets the cross-correlation of 48 latents has an
off-diagonal floor of about 1/16 per entry squared even for independent latents
(λ Σ C_ij² ≈ 0.033 · 2256 / 16 ≈ 4.6 per matrix), so in normalized units (≈ 0.1 when trained)
the Barlow term would outweigh the reconstruction a hundredfold; in millimetres the two are
of one order, which is how we read the paper's β of 0.42–0.52.

L_M (beyond the paper, weight γ): the squared cross-correlations, over the whole batch, of the
injected lengths with the learned skeleton latents and of the injected circumferences with the
learned soft-tissue latents. Nothing else stops the encoder from copying a measurement into
z^B or z^S, and a decoder that reads the copy ignores the slider; decorrelated latents leave
the measurement inputs as the only carriers of the measurements.
L_Q: the sum of four Barlow Twins terms (Eq. 3) on the learned latents of the quadruplet
rows (X_km, X_kn, X_lm, X_ln) sharing a skeleton (B parts) or a soft tissue (S parts):
(z_km^B, z_kn^B), (z_lm^B, z_ln^B), (z_km^S, z_lm^S), (z_kn^S, z_ln^S).
C (Eq. 4): by default (``barlow_correlation="standardized"``) the cross-correlation of the
batch-standardized latents, each column minus its batch mean and divided by its batch std,
as the original Barlow Twins does; C_ij = (1/BS) Σ_b a_bi b_bj of those. The paper prints C of
the latents themselves and says it does not batch-normalize them (``"raw"``; ``python -m
training build --barlow-correlation raw``). A build with it (same data, steps and
seeds) came out worse on every figure that moved, female / male: autoencoder 4.33 / 4.50 vs
4.08 / 4.10 mm, fit 3.32 / 3.57 vs 3.08 / 3.05 mm, measurement error 11.8 / 15.4 vs 8.8 / 10.0 mm
(docs/notes/record.md, "Barlow Twins C"). So the default deviates, on purpose.
"""
from __future__ import annotations

import dataclasses

import torch

from training.data.measurements import LENGTHS
from training.model.network import ModelConfig

# Quadruplet rows (data.sampler.CartesianSampler.quadruplet): 0 = km, 1 = kn, 2 = lm, 3 = ln.
SKELETON_PAIRS = ((0, 1), (2, 3))  # k shared, l shared
SOFT_PAIRS = ((0, 2), (1, 3))  # m shared, n shared
STD_EPS = 1e-5  # keeps a constant latent column finite (its C entries are then 0)


@dataclasses.dataclass(frozen=True)
class LossConfig:
    # Paper: 0.52 female, 0.42 male. 0.47 left the test split's Barlow diagonal at 0.896 /
    # 0.905 (female / male) against the 0.9 aimed for; hence the range's top.
    beta: float = 0.52
    lam: float = 0.033  # paper: 0.023 female, 0.043 male (off-diagonal weight λ)
    reconstruction: str = "mm"  # "mm" or "normalized" (see the module docstring)
    # Weight γ of L_M = Σ C(lengths, B)² + Σ C(circumferences, S)² (beyond the paper; see above).
    measurement_decorrelation: float = 1.0
    barlow_correlation: str = "standardized"  # Eq. 4: "standardized" or "raw" (as printed; see above)

    def __post_init__(self):
        if self.barlow_correlation not in ("raw", "standardized"):
            raise ValueError(f"unknown Barlow correlation {self.barlow_correlation!r}")


def standardize(z: torch.Tensor) -> torch.Tensor:
    """(BS, D) -> each column minus its batch mean, divided by its (biased) batch std."""
    centred = z - z.mean(0, keepdim=True)
    return centred / (centred.pow(2).mean(0, keepdim=True) + STD_EPS**2).sqrt()


def cross_correlation(a: torch.Tensor, b: torch.Tensor, standardized: bool = True) -> torch.Tensor:
    """C (D, D) of two batches (BS, D) of embeddings: of the columns standardized over the batch
    (a correlation), or raw, Eq. 4 as printed: C_ij = (1/BS) Σ_b a_bi b_bj."""
    if standardized:
        a, b = standardize(a), standardize(b)
    return a.T @ b / a.shape[0]


def barlow_twins(a: torch.Tensor, b: torch.Tensor, lam: float, standardized: bool = True
                 ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Eq. 3: (Σ_i (1 - C_ii)² + λ Σ_{i≠j} C_ij², on-diagonal part, off-diagonal sum)."""
    c = cross_correlation(a, b, standardized)
    diagonal = torch.diagonal(c)
    on = (1 - diagonal).pow(2).sum()
    off = c.pow(2).sum() - diagonal.pow(2).sum()
    return on + lam * off, on, off


def quadruplet_loss(x_hat: torch.Tensor, x: torch.Tensor, x_std: torch.Tensor, z: torch.Tensor,
                    model_config: ModelConfig, config: LossConfig = LossConfig()
                    ) -> tuple[torch.Tensor, dict[str, float]]:
    """Eq. 5 for a batch of quadruplets.

    x_hat, x: (4q, N, 3) meters, rows grouped by quadruplet (km, kn, lm, ln, km, ...);
    x_std: (N, 3) meters; z: (4q, >= 96) latents whose first entries follow the code layout
    [B (skeleton_latents) | lengths | S (soft_latents) | ...] or z96 = [B | S].
    Returns the total (scalar tensor) and the parts as floats: reconstruction (L1 in
    ``config.reconstruction`` units), mae_mm (mean vertex-coordinate error, mm), barlow_skeleton, barlow_soft (each the sum
    of two Eq. 3 terms), on_diagonal, off_diagonal (sums over the four matrices), total.
    """
    if x.shape[0] % 4:
        raise ValueError(f"batch {x.shape[0]} is not a multiple of 4 (quadruplets)")
    error = (x_hat - x).abs()
    if config.reconstruction == "mm":
        reconstruction = error.mean() * 1e3
    elif config.reconstruction == "normalized":
        reconstruction = (error / x_std).mean()
    else:
        raise ValueError(f"unknown reconstruction unit {config.reconstruction!r}")
    nb, ns = model_config.skeleton_latents, model_config.soft_latents
    if z.shape[1] == model_config.learned_latents:  # z96
        start = nb
    elif z.shape[1] == model_config.latent_size:  # z103: skip the injected lengths
        start = nb + len(LENGTHS)
    else:
        raise ValueError(f"latent width {z.shape[1]} is neither 96 nor 103-like")
    skeleton, soft = z[:, :nb], z[:, start:start + ns]
    quads = lambda t: t.reshape(-1, 4, t.shape[1])
    skeleton, soft = quads(skeleton), quads(soft)
    standardized = config.barlow_correlation == "standardized"
    terms = {"skeleton": [], "soft": []}
    on_total = off_total = 0.0
    for name, part, pairs in (("skeleton", skeleton, SKELETON_PAIRS), ("soft", soft, SOFT_PAIRS)):
        for i, j in pairs:
            term, on, off = barlow_twins(part[:, i], part[:, j], config.lam, standardized)
            terms[name].append(term)
            on_total, off_total = on_total + on.detach(), off_total + off.detach()
    barlow_skeleton, barlow_soft = sum(terms["skeleton"]), sum(terms["soft"])
    total = reconstruction + config.beta * (barlow_skeleton + barlow_soft)
    decorrelation = torch.zeros(())
    if z.shape[1] == model_config.latent_size and config.measurement_decorrelation:
        lengths = z[:, nb:nb + len(LENGTHS)]
        circumferences = z[:, nb + len(LENGTHS) + ns:]
        decorrelation = (cross_correlation(lengths, z[:, :nb]).pow(2).sum()
                         + cross_correlation(circumferences, z[:, start:start + ns]).pow(2).sum())
        total = total + config.measurement_decorrelation * decorrelation
    parts = {"total": float(total.detach()), "reconstruction": float(reconstruction.detach()),
             "mae_mm": float(error.detach().mean()) * 1e3,
             "barlow_skeleton": float(barlow_skeleton.detach()),
             "barlow_soft": float(barlow_soft.detach()),
             "on_diagonal": float(on_total), "off_diagonal": float(off_total),
             "measurement_decorrelation": float(decorrelation.detach())}
    return total, parts


def skin_l1(skin: torch.Tensor, target: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
    """The scan fit's objective (the browser's fit.onnx, evaluation's fits): weighted mean L1 (m)
    per sample: skin, target (B, V, 3), weights (B, V) -> (B,)."""
    per_vertex = (skin - target).abs().sum(-1)
    return (per_vertex * weights).sum(-1) / (3 * weights.sum(-1).clamp_min(1e-12))
