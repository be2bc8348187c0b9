"""The template's bones and wrap are continuous in the template skin: a skin moved by 1e-9 m
(float noise, as between two machines' builds of anny's bodies) moves them by far less than a
micrometre. Before, a ray through a midline edge, a tie among pushed fingertip vertices and a
fixed lift over poking bones moved vertebrae by 2 mm, a fingertip bone by 7 mm and the wrap by
1 mm (README, "The data step")."""
from __future__ import annotations

import numpy as np
import pytest

from training import body_model, layered_data, population
from training.anatomy import skeleton as skeleton_module
from training.anatomy import wrap as wrap_module
from training.config import PopulationConfig, WrapConfig

NOISE_M = 1e-9


@pytest.mark.parametrize("sex", ["male"])  # the sex whose build had all three cases
def test_bones_and_wrap_follow_float_noise_continuously(sex):
    config = PopulationConfig(sex=sex, subjects=100, seed=0)
    topology = body_model.topology()
    phenotypes, local_changes = population.template_parameters(config)
    body = body_model.rest_bodies(phenotypes, local_changes)
    inner = layered_data.inner_skin(config, WrapConfig(), body.skin_vertices[0], phenotypes)
    heads = body.bone_heads[0]

    def layers(skin):
        bones = skeleton_module.build_skeleton(skin, topology.faces, heads, topology.bone_labels,
                                               topology.bone_parents, sex)
        wrap = wrap_module.build_wrap(skin, topology.faces, bones.vertices, bones.faces, topology.e_vertex_mask)
        return bones.vertices, wrap

    bones, wrap = layers(inner)
    noisy_bones, noisy_wrap = layers(inner + NOISE_M * np.random.default_rng(0).standard_normal(inner.shape))
    assert np.linalg.norm(noisy_bones - bones, axis=1).max() < 1e-6
    assert np.linalg.norm(noisy_wrap - wrap, axis=1).max() < 1e-6
