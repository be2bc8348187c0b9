"""Barlow Twins statistics of a model's codes (the report's ``barlow_*``), and what a split allows.

The four cross-correlation matrices of Eq. (4) are taken on random quadruplets of one split's
code grid (skeleton k or l, tissue a or b), as in training but with a bigger batch.

How small the off-diagonal can get depends on the split, not only on the model. If the
skeleton part were exactly invariant (z_ka^B = z_kb^B = f(k)), C would be the correlation
matrix R of f over the quadruplets. The codes of n distinct subjects, centred, span at most
r = n - 1 dimensions, so R (d x d, unit diagonal, positive semi-definite) has rank at most r
and ||R||_F² = Σ λ² ≥ (Σ λ)² / r = d² / r. Its off-diagonal entries then have
rms ≥ sqrt((d / r - 1) / (d - 1)) whenever d > r. The same holds for the soft part and tissues.
The test split holds 21 subjects per sex, so 48 latents cannot get below 0.173 there: the
target of ≤ 0.1 is out of reach of any encoder on this split (it needs n ≥ 34), while on the
59 training subjects the floor is 0.

The floor is what a code fitted to the split itself could show. A code that is decorrelated
over the whole population, as a trained encoder at best is, shows the sample correlation of
independent variables over n subjects instead, E[r²] = 1/(n - 1) per entry:
``offdiagonal_rms_independent`` draws such codes through the same quadruplets and statistic,
0.23 at the test split's 21 subjects and still 0.11 at 100.
"""
from __future__ import annotations

import math

import numpy as np
import torch

from training.model.loss import SKELETON_PAIRS, SOFT_PAIRS, cross_correlation


def offdiagonal_rms_floor(latents: int, subjects: int) -> float:
    """The least off-diagonal rms of an exactly invariant part's C over `subjects` distinct
    subjects (see the module docstring); 0 when the subjects span the latents."""
    rank = max(subjects - 1, 1)
    if latents <= rank:
        return 0.0
    return math.sqrt((latents / rank - 1.0) / (latents - 1.0))


def offdiagonal_rms_independent(latents: int, subjects: int, quadruplets: int, seed: int = 0,
                                draws: int = 8) -> float:
    """Mean off-diagonal rms of C for exactly invariant codes whose latents are independent
    standard normals over the population, measured as the report measures a model's codes:
    a (subjects x subjects) grid, `quadruplets` random quadruplets, standardized C (Eq. 4)."""
    rng = np.random.default_rng(seed)
    layout = {"skeleton": slice(0, latents), "soft": slice(latents, 2 * latents)}
    values = []
    for _ in range(draws):
        skeleton, soft = rng.standard_normal((2, subjects, latents))
        grid = np.concatenate([np.repeat(skeleton[:, None], subjects, 1),
                               np.repeat(soft[None], subjects, 0)], -1)
        values.append(barlow_statistics(random_quadruplets(grid, quadruplets, rng), layout, True)["offdiag_rms"])
    return float(np.mean(values))


def random_quadruplets(code_grid: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """(count, 4, D) codes (km, kn, lm, ln) from a (skeletons, tissues, D) grid, k != l, m != n."""
    skeletons, tissues = code_grid.shape[:2]
    k, l = np.array([rng.choice(skeletons, 2, replace=False) for _ in range(count)]).T
    a, b = np.array([rng.choice(tissues, 2, replace=False) for _ in range(count)]).T
    return np.stack([code_grid[k, a], code_grid[k, b], code_grid[l, a], code_grid[l, b]], 1)


def barlow_statistics(quadruplets: np.ndarray, layout: dict[str, slice], standardized: bool) -> dict:
    """diag_mean, offdiag_rms and the per-matrix diagonal means of the four C (Eq. 4)."""
    diagonals, off = [], []
    for part, pairs in ((layout["skeleton"], SKELETON_PAIRS), (layout["soft"], SOFT_PAIRS)):
        for i, j in pairs:
            c = cross_correlation(torch.from_numpy(quadruplets[:, i, part]),
                                  torch.from_numpy(quadruplets[:, j, part]), standardized).numpy()
            diagonals.append(np.diag(c))
            off.append(c[~np.eye(len(c), dtype=bool)])
    return {"diag_mean": float(np.mean(diagonals)), "offdiag_rms": float(np.sqrt(np.mean(np.square(off)))),
            "diag_mean_per_matrix": [float(d.mean()) for d in diagonals]}
