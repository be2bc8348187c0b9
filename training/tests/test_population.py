"""Population sampling on the real anny model (small N)."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from training.data import body_model
from training.data.config import PopulationConfig
from training.data.population import (
    SKELETAL_LOCAL_CHANGES,
    SOFT_LOCAL_CHANGES,
    body_mass_index,
    sample_population,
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


def test_bodies_are_symmetric_and_in_range(female):
    labels = body_model.topology().local_change_labels
    phenotypes, local_changes = female.subjects()
    for index, label in enumerate(labels):
        if label.startswith("l-"):
            np.testing.assert_array_equal(local_changes[:, index],
                                          local_changes[:, labels.index("r-" + label[2:])])
    skins = body_model.rest_bodies(phenotypes, local_changes).skin_vertices
    stature = skins[..., 2].max(1) - skins[..., 2].min(1)
    assert stature.min() > 1.45 and stature.max() < 1.90
    bmi = body_mass_index(skins)
    assert bmi.min() > 15 and bmi.max() < 43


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
