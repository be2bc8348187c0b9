"""The innermost skin of a skeleton and the wrap pushed in under it, on generated spheres."""
from __future__ import annotations

import numpy as np

from training.anatomy import envelope, wrap
from training.geometry import checks, operators


def test_innermost_skin_reaches_as_deep_as_the_deepest_variant(sphere_layers):
    skin, _, faces, _ = sphere_layers
    laplacian = operators.uniform_laplacian(faces, len(skin))
    dent = np.exp(-np.sum((skin - [1.0, 0.0, 0.0]) ** 2, 1) / 0.05)  # one body is thin at +x
    variants = np.stack([1.02 * skin, skin * (1.0 - 0.1 * dent)[:, None], 1.01 * skin])
    # In two batches, the first of two bodies: the deepest of each batch, then of all.
    innermost, directions = envelope.innermost_skin(skin, faces, [variants[:2], variants[2:]], 1.25, 0.05, laplacian)
    reach = np.einsum("vi,vi->v", skin - innermost, directions)
    at_x = np.argmax(skin[:, 0])
    assert reach[at_x] >= 1.25 * 0.1 * dent[at_x] - 1e-9  # measured, times the safety
    assert reach.min() >= 0.0 and reach[np.argmin(skin[:, 0])] < 1e-6  # nothing moves where no body is thinner


def test_push_moves_the_wrap_only_where_it_lacks_the_minimum_tissue(sphere_layers):
    skin, inner_wrap, faces, e_mask = sphere_layers
    laplacian = operators.uniform_laplacian(faces, len(skin))
    directions = operators.vertex_normals(skin, faces)
    carried = 0.98 * skin  # 2 cm under the skin everywhere, 1.5 cm asked for
    innermost = skin.copy()
    deep = skin[:, 0] > 0.9  # here a thin body reaches to 1 cm over the wrap
    innermost[deep] = 0.99 * skin[deep]
    push = wrap.push_under_innermost_skin(carried, innermost, directions, faces, laplacian, e_mask, 0.015, 0.5, 0.15)
    depth = np.einsum("vi,vi->v", innermost - (carried - push[:, None] * directions), directions)
    assert (depth[~e_mask] >= 0.015 - 1e-9).all()
    assert np.allclose(push[deep], 0.005, atol=0.002)
    assert push[skin[:, 0] < 0].max() < 1e-5  # the smoothing leaves micrometres on the far side
    assert (push[e_mask] == 0).all()


def test_pressed_bones_lie_under_the_wrap_by_the_margin(sphere_layers):
    skin, wrap_vertices, faces, _ = sphere_layers
    bones = 0.5 * skin
    bones[skin[:, 0] > 0.9] *= 1.3  # a bone head through the wrap (0.65 > 0.6)
    pressed = wrap.press_bones_under(bones, wrap_vertices, faces, 0.01)
    assert (checks.signed_distance(pressed, wrap_vertices, faces) <= -0.01 + 1e-3).all()
    untouched = skin[:, 0] < 0.5
    np.testing.assert_array_equal(pressed[untouched], bones[untouched])
