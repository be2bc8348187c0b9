"""Population sampling on the real anny model (small N)."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from training.data import body_model
from training.data.config import PopulationConfig
from training.data.population import (
    ONE_SIDED_CHANGES,
    SKELETAL_LOCAL_CHANGES,
    SOFT_LOCAL_CHANGES,
    body_mass_index,
    sample_population,
    subject_ages,
    with_reference_tissue,
)


@pytest.fixture(scope="module")
def female():
    return sample_population(PopulationConfig(sex="female", subjects=8, seed=5))


def test_population_is_reproducible_from_the_seed(female):
    again = sample_population(PopulationConfig(sex="female", subjects=8, seed=5))
    np.testing.assert_array_equal(female.skeletal_local_changes, again.skeletal_local_changes)
    np.testing.assert_array_equal(female.soft_phenotypes, again.soft_phenotypes)
    other = sample_population(PopulationConfig(sex="female", subjects=8, seed=6))
    assert not np.allclose(female.soft_phenotypes, other.soft_phenotypes)


def test_skeletal_and_soft_parameters_are_disjoint(female):
    skeletal = (np.abs(female.skeletal_local_changes) > 0).any(0)
    soft = (np.abs(female.soft_local_changes) > 0).any(0)
    assert not (skeletal & soft).any()
    assert skeletal.sum() >= len(SKELETAL_LOCAL_CHANGES) and soft.sum() >= len(SOFT_LOCAL_CHANGES)
    assert not ((female.skeletal_phenotypes != 0) & (female.soft_phenotypes != 0)).any()


def test_bodies_span_the_ranges_and_only_one_sided_tissues_differ_left_and_right(female):
    labels = body_model.topology().local_change_labels
    phenotypes, local_changes = female.subjects()
    one_sided = {name for name in ONE_SIDED_CHANGES}
    for index, label in enumerate(labels):
        if label.startswith("l-") and label[2:] not in one_sided:
            np.testing.assert_array_equal(local_changes[:, index],
                                          local_changes[:, labels.index("r-" + label[2:])])
    skins = body_model.rest_bodies(phenotypes, local_changes).skin_vertices
    stature = skins[..., 2].max(1) - skins[..., 2].min(1)
    assert stature.min() > 1.30 and stature.max() < 2.00
    bmi = body_mass_index(skins)
    assert bmi.min() > 9 and bmi.max() < 50
    ages = subject_ages(PopulationConfig(sex="female", subjects=8, seed=5))
    assert ((ages >= 14) & (ages <= 80)).all() and np.ptp(ages) > 10


def test_a_share_of_the_soft_tissues_is_one_sided():
    population = sample_population(PopulationConfig(sex="female", subjects=24, seed=3, one_sided_share=0.5))
    labels = body_model.topology().local_change_labels
    pairs = [(labels.index("l-" + name), labels.index("r-" + name)) for name in ONE_SIDED_CHANGES]
    differs = np.array([any(c[l] != c[r] for l, r in pairs) for c in population.soft_local_changes])
    assert 3 <= differs.sum() <= 21


def test_reference_tissue_removes_every_soft_parameter(female):
    phenotypes, local_changes = female.subjects()
    reference = with_reference_tissue(phenotypes, local_changes)
    skeleton_only = with_reference_tissue(*female.combine(np.arange(8), np.zeros(8, int)))
    np.testing.assert_array_equal(reference[0], skeleton_only[0])
    np.testing.assert_array_equal(reference[1], skeleton_only[1])


def test_rest_skins_are_rest_bodies_skins_to_the_bit_and_leave_autograd_on(female):
    phenotypes, local_changes = female.subjects()
    batches = body_model.rest_skin_batches(phenotypes, local_changes, batch=3)
    first = next(batches)
    assert torch.is_grad_enabled()  # a suspended batch generator does not hold no_grad
    skins = np.concatenate([first, *batches])
    np.testing.assert_array_equal(skins, body_model.rest_bodies(phenotypes, local_changes, batch=3).skin_vertices)
