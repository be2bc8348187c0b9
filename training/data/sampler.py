"""The Cartesian product of skeletons and soft tissues, sampled on the fly (Sections 3.2, 4.2).

A sample X_km is the soft tissue of subject m on the skeleton of subject k: all skin vertices
followed by the wrap vertices outside region E. The N² bodies are never stored: each one is
one back-substitution of the factorized transfer system. Subjects are split so that the
numbers of Cartesian pairs of the splits are in the paper's ratio 8:1:1 (a² : b² : c²); a
subject's skeleton and tissue live in its split only.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from training.data.transfer import Layers, TransferSystem

PAIR_RATIO = (8.0, 1.0, 1.0)


def split_sizes(subjects: int, ratio: tuple[float, float, float] = PAIR_RATIO) -> tuple[int, int, int]:
    """Integer (a, b, c), a + b + c = subjects, each >= 2, whose squares best match `ratio`."""
    if subjects < 6:
        raise ValueError(f"need at least 6 subjects for three splits of two, got {subjects}")
    target = np.asarray(ratio) / np.sum(ratio)
    best, best_error = None, np.inf
    for b in range(2, subjects):
        for c in range(2, subjects - b - 1):
            a = subjects - b - c
            if a < 2:
                continue
            squares = np.array([a, b, c], dtype=float) ** 2
            error = np.abs(squares / squares.sum() - target).sum()
            if error < best_error - 1e-12:
                best, best_error = (a, b, c), error
    return best


def split_subjects(subjects: int, seed: int) -> dict[str, np.ndarray]:
    """Disjoint subject indices for train / validation / test, shuffled from the seed."""
    a, b, c = split_sizes(subjects)
    order = np.random.default_rng(seed).permutation(subjects)
    return {"train": np.sort(order[:a]), "validation": np.sort(order[a:a + b]),
            "test": np.sort(order[a + b:])}


@dataclasses.dataclass
class CartesianSampler:
    """Draws quadruplets (X_km, X_kn, X_lm, X_ln) within one split."""

    system: TransferSystem
    layers: Layers
    subjects: np.ndarray  # indices into layers
    wrap_vertices: np.ndarray  # indices of wrap vertices outside E
    rng: np.random.Generator

    def sample(self, skeleton: int, tissue: int) -> np.ndarray:
        """X (V + W, 3): skin of `tissue` on `skeleton`, then the skeleton's wrap outside E."""
        skin = self.system.transfer(self.layers, skeleton, tissue)
        return np.concatenate([skin, self.layers.wrap[skeleton][self.wrap_vertices]])

    def quadruplet(self) -> tuple[np.ndarray, tuple[int, int, int, int]]:
        """(4, V + W, 3) samples and the subject indices (k, l, m, n), k != l and m != n.

        Rows: X_km, X_kn (same skeleton), X_lm, X_ln; X_km and X_lm share the soft tissue.
        """
        k, l = self.rng.choice(self.subjects, 2, replace=False)
        m, n = self.rng.choice(self.subjects, 2, replace=False)
        pairs = ((k, m), (k, n), (l, m), (l, n))
        return np.stack([self.sample(s, t) for s, t in pairs]), (int(k), int(l), int(m), int(n))

    def batch(self, quadruplets: int) -> np.ndarray:
        """(quadruplets, 4, V + W, 3) float32 batch for training."""
        return np.stack([self.quadruplet()[0] for _ in range(quadruplets)]).astype(np.float32)
