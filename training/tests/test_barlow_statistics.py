"""The Barlow statistics of the report and the off-diagonal floor a split allows."""
import numpy as np
import pytest
import torch

from training.evaluation.barlow import barlow_statistics, offdiagonal_rms_floor, offdiagonal_rms_independent, random_quadruplets
from training.model.loss import cross_correlation


def test_floor_is_zero_when_the_subjects_span_the_latents():
    assert offdiagonal_rms_floor(48, 49) == 0.0
    assert offdiagonal_rms_floor(48, 59) == 0.0


def test_floor_of_the_test_split():
    assert offdiagonal_rms_floor(48, 21) == pytest.approx(np.sqrt((48 / 20 - 1) / 47))
    assert 0.17 < offdiagonal_rms_floor(48, 21) < 0.18


@pytest.mark.parametrize("subjects", [5, 21, 40])
def test_no_invariant_code_of_few_subjects_gets_below_the_floor(subjects):
    """Codes of `subjects` distinct skeletons, each repeated (exact invariance), even whitened
    as far as they go, keep an off-diagonal rms at or above the floor."""
    rng = np.random.default_rng(subjects)
    per_subject = rng.normal(size=(subjects, 48))
    centred = per_subject - per_subject.mean(0)
    u, _, vt = np.linalg.svd(centred, full_matrices=False)
    for codes in (per_subject, u @ vt):  # raw, and with every singular value equal
        samples = torch.from_numpy(np.repeat(codes, 7, axis=0))
        c = cross_correlation(samples, samples).numpy()
        off = c[~np.eye(48, dtype=bool)]
        assert np.sqrt(np.mean(off**2)) >= offdiagonal_rms_floor(48, subjects) - 1e-9


def test_statistics_of_an_invariant_whitened_code_grid():
    """A grid whose skeleton part depends on the skeleton alone and soft part on the tissue
    alone, both whitened over many subjects: diagonal 1, off-diagonal near the sampling noise."""
    rng = np.random.default_rng(0)
    n, d = 200, 4
    skeleton, soft = rng.normal(size=(n, d)), rng.normal(size=(n, d))
    grid = np.concatenate([np.repeat(skeleton[:, None], n, 1), np.repeat(soft[None], n, 0)], -1)
    quads = random_quadruplets(grid, 2000, rng)
    assert quads.shape == (2000, 4, 2 * d)
    stats = barlow_statistics(quads, {"skeleton": slice(0, d), "soft": slice(d, 2 * d)}, standardized=True)
    assert stats["diag_mean"] == pytest.approx(1.0)
    assert stats["offdiag_rms"] < 0.1


def test_independent_latents_sit_above_the_floor_and_fall_with_the_subjects():
    """Population-independent latents over n subjects: about sqrt(1/(n-1)) per entry, never
    below the floor of a code fitted to those subjects, and lower with more subjects."""
    few = offdiagonal_rms_independent(48, 21, 512, seed=1, draws=2)
    many = offdiagonal_rms_independent(48, 100, 512, seed=1, draws=2)
    assert offdiagonal_rms_floor(48, 21) < few
    assert few == pytest.approx(np.sqrt(1 / 20), rel=0.1)
    assert many < few
    assert many > 0.1  # 100 test subjects are still not enough for an off-diagonal of 0.1
