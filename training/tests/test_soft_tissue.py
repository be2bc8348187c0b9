"""The skin lifted over its wrap and the tissue stretched along its fibers, on generated spheres."""
from __future__ import annotations

import numpy as np

from training.anatomy import soft_tissue
from training.data.config import PopulationConfig
from training.data.population import tissue_scales
from training.geometry import operators


def test_the_skin_is_lifted_only_where_it_comes_closer_to_the_wrap_than_the_floor(sphere_layers):
    skin, _, faces, e_mask = sphere_layers
    laplacian = operators.uniform_laplacian(faces, len(skin))
    wrap = 0.9 * skin  # 10 cm of tissue
    thin = skin[:, 0] > 0.8
    wrap[thin] = 1.01 * skin[thin]  # here the skin lies 1 cm inside its wrap
    lifted = soft_tissue.lift_skin_over_wrap(skin, wrap, faces, laplacian, e_mask, 0.02, 0.05)
    assert soft_tissue.skin_deficit(lifted, wrap, faces, 0.02)[~e_mask].max() <= 2e-3
    moved = np.linalg.norm(lifted - skin, axis=1)
    assert moved[thin].min() > 0.02
    assert moved[skin[:, 0] < 0.0].max() < 1e-3  # the smoothing leaves under a millimetre on the far side


def test_a_skin_already_over_the_floor_is_returned_unchanged(sphere_layers):
    skin, wrap, faces, e_mask = sphere_layers
    laplacian = operators.uniform_laplacian(faces, len(skin))
    np.testing.assert_array_equal(soft_tissue.lift_skin_over_wrap(skin, wrap, faces, laplacian, e_mask, 0.02, 0.05), skin)


def test_thickening_stretches_the_tissue_along_its_fibers(sphere_layers):
    skin, wrap, faces, _ = sphere_layers
    laplacian = operators.uniform_laplacian(faces, len(skin))
    scaled = soft_tissue.thicken_tissue(np.stack([skin, skin, skin]), np.stack([wrap, wrap, wrap]),
                                        np.array([1.0, 1.5, 0.5]), faces, laplacian, 0.5)
    np.testing.assert_array_equal(scaled[0], skin)
    np.testing.assert_allclose(np.linalg.norm(scaled[1], axis=1), 0.6 + 1.5 * 0.4)  # convex: no limit
    np.testing.assert_allclose(np.linalg.norm(scaled[2], axis=1), 0.6 + 0.5 * 0.4)


def test_stretched_fibers_that_converge_outward_are_held_short_of_crossing(sphere_layers):
    skin, _, faces, _ = sphere_layers
    laplacian = operators.uniform_laplacian(faces, len(skin))
    # Fibers pointing inward toward the centre: every neighbouring pair meets 1 m out.
    wrap = 1.2 * skin
    scaled = soft_tissue.thicken_tissue(skin[None], wrap[None], np.array([10.0]), faces, laplacian, 0.5)[0]
    extension = np.linalg.norm(scaled - skin, axis=1)
    assert extension.max() <= 0.5 * 1.0 + 1e-6 and extension.min() > 0.3


def test_tissue_scales_stretch_only_the_heavy_end_up_to_its_target():
    config = PopulationConfig(sex="female")
    low, top = config.tissue_bmi_range()
    start, end = config.scaled_bmi_range()
    bmi = np.linspace(low, top, 50)
    scales = tissue_scales(bmi, config)
    np.testing.assert_array_equal(scales[bmi <= start], 1.0)
    assert (np.diff(scales[bmi > start]) > 0).all()
    reached = bmi[-1] * (1 + config.tissue_volume_fraction * (scales[-1] - 1))
    np.testing.assert_allclose(reached, end)
    assert config.thinned_bmi_range() is None


def test_the_thinnest_male_tissues_are_thinned_down_to_their_floor():
    config = PopulationConfig(sex="male")
    low, _ = config.tissue_bmi_range()
    floor, below = config.thinned_bmi_range()
    bmi = np.linspace(low, 30.0, 60)
    scales = tissue_scales(bmi, config)
    assert (scales[bmi < below] < 1).all() and (scales[(bmi >= below) & (bmi < 30)] == 1).all()
    reached = bmi[0] * (1 + config.thin_tissue_volume_fraction * (scales[0] - 1))
    np.testing.assert_allclose(reached, floor)
