"""The layered data on the real anny model, small N: separation, identity, layer order."""
from __future__ import annotations

import numpy as np
import pytest

from training.data.config import PopulationConfig
from training.data.layered_data import build_layered_data, skeleton_layer
from training.data.transfer import TransferSystem
from training.geometry import checks, tets


@pytest.fixture(scope="module")
def data():
    return build_layered_data(PopulationConfig(sex="male", subjects=6, seed=11))


def test_wrap_depends_on_the_skeleton_only(data):
    population = data.population
    same_skeleton = population.combine(np.full(6, 2), np.arange(6))
    wraps = skeleton_layer(data.template, *same_skeleton).wraps
    # Equal to float precision (anny's batched products round differently per batch row).
    assert np.abs(wraps - wraps[0]).max() < 1e-9
    np.testing.assert_allclose(wraps[2], data.wraps[2], rtol=0, atol=1e-9)
    other = skeleton_layer(data.template, *population.combine(np.array([3]), np.array([2]))).wraps
    assert np.abs(other[0] - wraps[0]).max() > 1e-3


def test_bodies_stand_on_the_ground_by_their_skeleton(data):
    """The reference body of each skeleton has its lowest point at z = 0; the subject's own
    skin gets the same lift, so its soles stay within a few centimetres of the ground."""
    layer = data.layer
    np.testing.assert_allclose(layer.reference_skins[:, :, 2].min(1), 0.0, atol=1e-9)
    assert np.abs(data.skins[:, :, 2].min(1)).max() < 0.03
    assert np.allclose(layer.ground_offsets[:, :2], 0.0) and (layer.ground_offsets[:, 2] > 0.5).all()


def test_identity_transfer_reproduces_each_subject(data):
    faces, e_mask = data.topology.faces, data.topology.e_vertex_mask
    system = TransferSystem(data.skins.mean(0), data.wraps.mean(0), faces, e_mask)
    layers = system.layers(data.skins, data.wraps)
    for i in range(len(data.skins)):
        assert np.abs(system.transfer(layers, i, i) - data.skins[i]).max() < 1e-4


def test_layers_are_ordered_bones_wrap_skin(data):
    faces, e_mask = data.topology.faces, data.topology.e_vertex_mask
    template = data.template
    wrap_depth = checks.signed_distance(template.wrap[~e_mask], template.skin, faces)
    assert wrap_depth.max() < 0  # the wrap lies inside the skin
    bones = checks.signed_distance(template.skeleton.vertices, template.wrap, faces)
    assert np.mean(bones < 0) > 0.99  # the wrap envelops the bones
    for i in range(len(data.skins)):
        assert checks.signed_distance(data.wraps[i][~e_mask], data.skins[i], faces).max() < 0


def test_wrap_is_free_of_self_intersections_and_keeps_the_tissue(data):
    """Issue 2: outside E the wrap does not cross itself and lies >= 2 mm under every
    subject's own skin (the innermost skin it is built under must not fold: see inner_skin)."""
    faces, e_mask = data.topology.faces, data.topology.e_vertex_mask
    for wrap, skin in zip(data.wraps, data.skins):
        pairs = checks.self_intersecting_face_pairs(wrap, faces)
        assert len(pairs) == 0 or e_mask[faces[pairs]].all(-1).all(-1).all()
        assert checks.signed_distance(wrap[~e_mask], skin, faces).max() < -0.002


def test_untangling_removes_inversions_and_moves_only_the_interior(data):
    """Issue 2: straight fibers fold where anny's skin slides over the wrap; there the
    interior levels are untangled, and the skin and wrap, which are the data, stay as they
    are. The split is chosen on the mean of the carried wraps (TransferSystem's split_wrap,
    as the data report and the dataset do). Counts for these 6 male bodies, N = 40 and the
    male N = 100 training data are in docs/notes/data.md."""
    faces, e_mask = data.topology.faces, data.topology.e_vertex_mask
    system = TransferSystem(data.skins.mean(0), data.wraps.mean(0), faces, e_mask,
                            split_wrap=data.carried_wraps.mean(0))
    vertex_count = data.topology.vertex_count
    inverted = lambda points: int((tets.tet_signed_volumes(points, system.tets) <= 0).sum())
    straight_total = untangled_total = 0
    for body, (skin, wrap) in enumerate(((data.template.skin, data.template.wrap),
                                         *zip(data.skins, data.wraps))):
        points = system.points(skin, wrap)
        straight = inverted(tets.stack_layers(skin, wrap, system.tissue_layers))
        untangled = inverted(points)
        assert untangled <= straight
        if body == 0:
            assert untangled == 0  # the template
        straight_total += straight
        untangled_total += untangled
        np.testing.assert_array_equal(points[:vertex_count], skin)
        np.testing.assert_array_equal(points[-vertex_count:], wrap)
    assert straight_total > 0 and untangled_total <= straight_total / 5
