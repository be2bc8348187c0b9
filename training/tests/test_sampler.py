"""Splits and quadruplets of the Cartesian sampler."""
from __future__ import annotations

import numpy as np
import pytest

from training.data.sampler import CartesianSampler, split_sizes, split_subjects
from training.data.transfer import TransferSystem
from training.tests.conftest import deformed


@pytest.mark.parametrize("n", [6, 10, 40, 100])
def test_split_sizes_follow_the_pair_rule(n):
    a, b, c = split_sizes(n)
    assert a + b + c == n and min(a, b, c) >= 2
    pairs = np.array([a, b, c]) ** 2
    share = pairs / pairs.sum()
    if n >= 40:
        assert abs(share[0] - 0.8) < 0.03 and abs(share[1] - 0.1) < 0.03 and abs(share[2] - 0.1) < 0.03
        assert 0.8 <= pairs[0] / (8 * pairs[1]) <= 1.25


def test_splits_are_disjoint_and_reproducible():
    first, second = split_subjects(40, seed=3), split_subjects(40, seed=3)
    every = np.concatenate(list(first.values()))
    assert sorted(every.tolist()) == list(range(40))
    for name in first:
        np.testing.assert_array_equal(first[name], second[name])


def test_quadruplets_share_skeleton_and_tissue(sphere_layers):
    skin, wrap, faces, e_mask = sphere_layers
    scales = [(1.0, 1.0, 1.0), (0.9, 1.1, 1.2), (1.1, 0.95, 0.9), (1.05, 1.05, 1.0)]
    wraps = np.stack([deformed(wrap, s) for s in scales])
    skins = np.stack([deformed(skin, s, bulge=0.1 * k) for k, s in enumerate(scales)])
    system = TransferSystem(skins.mean(0), wraps.mean(0), faces, e_mask)
    layers = system.layers(skins, wraps)
    wrap_vertices = np.flatnonzero(~e_mask)
    sampler = CartesianSampler(system, layers, np.arange(4), wrap_vertices, np.random.default_rng(0))
    samples, (k, l, m, n) = sampler.quadruplet()
    assert samples.shape == (4, len(skin) + len(wrap_vertices), 3)
    assert k != l and m != n
    v = len(skin)
    # Same skeleton -> same wrap part; different skeleton -> different wrap part.
    np.testing.assert_array_equal(samples[0, v:], samples[1, v:])
    np.testing.assert_array_equal(samples[2, v:], samples[3, v:])
    assert not np.allclose(samples[0, v:], samples[2, v:])
    assert sampler.batch(2).shape == (2, 4, len(skin) + len(wrap_vertices), 3)
