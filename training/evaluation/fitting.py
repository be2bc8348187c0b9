"""Fitting the model to a skin alone (Section 6.1): Adam on the code z, as the paper's viewer does.

The model report's fit figures use this loop, the paper's, batched in torch. The browser goes
further (backtracking where a step overshoots, a falling step, re-placement of the scan between
fits: src/fit/fitLoop.ts, src/fit/scanFit.ts); its mirror over the bundle's own graphs is
training/benchmark/bundle_fit.py, which `python -m training fit-benchmark` runs.

Settings of the paper's viewer: lr 0.075, betas (0.5, 0.5), weight decay 7.5e-5 (added to
the gradient, as torch.optim.Adam does), at most 100 steps; a fit stops when its relative
improvement falls below 0.15 % or its loss rises by more than 10 % over its best, and keeps
its best code. Written out (not torch.optim) so that each sample of a batch stops on its
own (src/fit/fitLoop.ts PAPER_FIT is the same loop).

Two choices the paper leaves open:
- A loss that rises by less than 10 % does not stop the fit (Adam's steps are not monotone);
  only a small *improvement* (0 <= relative < 0.15 %) counts as converged. Stopping on any
  rise would leave the 10 % rule without effect; with it the fit stopped after 2.5 steps.
- Adam runs on the code in sigma units, u = (z - mean) / sigma (the mean and sigma of the
  training codes, as in model.json), so that lr 0.075 is a step of 0.075 sigma in every latent
  whatever scale the network gave it, and weight decay pulls toward the mean body.
"""
from __future__ import annotations

import dataclasses

import torch

from training.model.loss import skin_l1


@dataclasses.dataclass(frozen=True)
class FitConfig:
    lr: float = 0.075
    betas: tuple[float, float] = (0.5, 0.5)
    weight_decay: float = 7.5e-5
    eps: float = 1e-8
    max_steps: int = 100
    min_relative_improvement: float = 0.0015
    max_relative_rise: float = 0.10


def fit_codes(decode_skin, z0: torch.Tensor, target: torch.Tensor, weights: torch.Tensor,
              code_mean: torch.Tensor, code_sigma: torch.Tensor,
              config: FitConfig = FitConfig()) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Fits codes (B, D) from z0 to target skins (B, V, 3) m; weights (B, V); code_mean and
    code_sigma (D,) define the sigma units Adam works in.

    decode_skin: z (B, D) -> skin (B, V, 3). Returns (best codes, best losses (B,) m, steps (B,)).
    """
    mean, sigma = code_mean.to(z0.dtype), code_sigma.to(z0.dtype)
    z = ((z0 - mean) / sigma).detach().clone()  # the code in sigma units
    m, v = torch.zeros_like(z), torch.zeros_like(z)
    best_z, best = z.clone(), torch.full((len(z),), float("inf"))
    previous = torch.full((len(z),), float("inf"))
    active = torch.ones(len(z), dtype=torch.bool)
    steps = torch.zeros(len(z), dtype=torch.int64)
    b1, b2 = config.betas
    for step in range(1, config.max_steps + 1):
        # Only the fits still running are decoded; a stopped one keeps its code and last loss.
        rows = active.nonzero().squeeze(1)
        zg = z[rows].clone().requires_grad_(True)
        running = skin_l1(decode_skin(mean + sigma * zg), target[rows], weights[rows])
        (running_grad,) = torch.autograd.grad(running.sum(), zg)
        loss, grad = previous.clone(), torch.zeros_like(z)
        loss[rows], grad[rows] = running.detach(), running_grad
        improved = loss < best
        best_z[improved], best[improved] = z[improved], loss[improved]
        relative = (previous - loss) / previous
        converged = (relative >= 0) & (relative < config.min_relative_improvement)
        stop = active & (converged | (loss > best * (1 + config.max_relative_rise)))
        stop &= torch.isfinite(previous)
        active &= ~stop
        previous = loss
        if not active.any():
            break
        steps += active.long()
        g = grad + config.weight_decay * z
        m = b1 * m + (1 - b1) * g
        v = b2 * v + (1 - b2) * g * g
        update = config.lr * (m / (1 - b1**step)) / ((v / (1 - b2**step)).sqrt() + config.eps)
        z = torch.where(active[:, None], z - update, z)
    return mean + sigma * best_z, best, steps
