"""Tet mesh and operator properties on generated meshes."""
from __future__ import annotations

import collections

import numpy as np

from training.geometry import checks, operators, tets


def test_prism_tets_are_positive_and_conforming(sphere_layers):
    skin, wrap, faces, _ = sphere_layers
    tet = tets.prism_tets(faces, len(skin))
    points = tets.stack_layers(skin, wrap)
    assert (tets.tet_signed_volumes(points, tet) > 0).all()
    # Conforming: every tet face is shared by two tets, except the skin and wrap triangles.
    counter = collections.Counter()
    for t in tet:
        for drop in range(4):
            counter[tuple(sorted(np.delete(t, drop)))] += 1
    boundary = [face for face, count in counter.items() if count == 1]
    assert all(count <= 2 for count in counter.values())
    assert len(boundary) == 2 * len(faces)
    # The tets fill the shell: their volume is the volume between the two spheres.
    shell = 4 / 3 * np.pi * (1 - 0.6**3)
    assert abs(tets.tet_signed_volumes(points, tet).sum() - shell) / shell < 0.02


def _conforming(tet: np.ndarray, face_count: int) -> bool:
    """Every tet face is shared by two tets, except the skin and wrap triangles."""
    counter = collections.Counter()
    for t in tet:
        for drop in range(4):
            counter[tuple(sorted(np.delete(t, drop)))] += 1
    boundary = [face for face, count in counter.items() if count == 1]
    return all(count <= 2 for count in counter.values()) and len(boundary) == 2 * face_count


def test_split_chosen_on_rest_points_inverts_fewer_tets_where_the_skin_slides(sphere_layers):
    skin, _, faces, _ = sphere_layers
    wrap = 0.95 * skin  # a thin shell, as the tissue of a lean body
    # Twist the skin about z: the tissue shears tangentially, and the index rule inverts tets.
    angle = 0.3 * np.sin(3 * skin[:, 2])[:, None]
    c, s = np.cos(angle), np.sin(angle)
    twisted = np.concatenate([c * skin[:, :1] - s * skin[:, 1:2], s * skin[:, :1] + c * skin[:, 1:2],
                              skin[:, 2:]], 1)
    points = tets.stack_layers(twisted, wrap)
    plain = tets.prism_tets(faces, len(skin))
    chosen = tets.prism_tets(faces, len(skin), points)
    inverted = lambda t: int((tets.tet_signed_volumes(points, t) <= 0).sum())
    assert inverted(plain) > 0
    assert inverted(chosen) < inverted(plain)
    assert _conforming(chosen, len(faces))
    # Same prisms, same total volume: only the diagonals moved.
    np.testing.assert_allclose(tets.tet_signed_volumes(points, chosen).sum(),
                               tets.tet_signed_volumes(points, plain).sum(), rtol=1e-9)


def test_gradient_matrix_is_exact_on_linear_functions(sphere_layers):
    skin, wrap, faces, _ = sphere_layers
    points = tets.stack_layers(skin, wrap)
    tet = tets.prism_tets(faces, len(skin))
    gradient, volumes = operators.gradient_matrix(points, tet)
    coefficients = np.array([0.3, -1.2, 2.0])
    values = points @ coefficients + 0.7
    per_tet = (gradient @ values).reshape(-1, 3)
    np.testing.assert_allclose(per_tet, np.broadcast_to(coefficients, per_tet.shape), atol=1e-9)
    assert (volumes > 0).all()


def test_self_intersection_finds_a_pierced_mesh(sphere_layers):
    skin, _, faces, _ = sphere_layers
    assert len(checks.self_intersecting_face_pairs(skin, faces)) == 0
    dented = skin.copy()
    top = np.argmax(skin[:, 2])
    dented[top] = [0, 0, -1.5]  # pull one vertex through the far side
    assert len(checks.self_intersecting_face_pairs(dented, faces)) > 0


def test_signed_distance_sign_and_value(sphere_layers):
    skin, _, faces, _ = sphere_layers
    points = np.array([[0, 0, 0.0], [0, 0, 2.0], [0.5, 0, 0]])
    distance = checks.signed_distance(points, skin, faces)
    assert distance[0] < 0 and distance[2] < 0 and distance[1] > 0
    np.testing.assert_allclose(distance, [-1.0, 1.0, -0.5], atol=0.02)


def test_triangle_frames_are_orthonormal(sphere_layers):
    skin, _, faces, _ = sphere_layers
    frames = operators.triangle_frames(skin, faces)
    identity = np.swapaxes(frames, -1, -2) @ frames
    np.testing.assert_allclose(identity, np.broadcast_to(np.eye(3), identity.shape), atol=1e-9)
    assert (np.linalg.det(frames) > 0).all()


def test_cotan_laplacian_is_symmetric_with_zero_rows_and_areas_sum(sphere_layers):
    skin, _, faces, _ = sphere_layers
    laplacian, areas = operators.cotan_laplacian(skin, faces)
    np.testing.assert_allclose(abs(laplacian - laplacian.T).max(), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.asarray(laplacian.sum(1)).ravel(), 0.0, atol=1e-12)
    a, b, c = (skin[faces[:, k]] for k in range(3))
    total = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    np.testing.assert_allclose(areas.sum(), total, rtol=1e-12)


def test_diffused_normals_ignore_features_below_their_scale(sphere_layers):
    """A bump much smaller than the diffusion length barely turns the diffused normals
    (an offset along them does not fold under it); on the plain sphere they stay radial."""
    skin, _, faces, _ = sphere_layers
    smooth = operators.diffused_vertex_normals(skin, faces, 0.3)
    assert np.einsum("ij,ij->i", smooth, skin / np.linalg.norm(skin, axis=1, keepdims=True)).min() > 0.999
    bumped = skin.copy()
    top = np.argmax(skin[:, 2])
    bumped[top] *= 1.3  # a nipple-like spike on one vertex
    ring = np.unique(faces[(faces == top).any(1)])
    ring = ring[ring != top]
    radial = skin[ring] / np.linalg.norm(skin[ring], axis=1, keepdims=True)
    raw = np.einsum("ij,ij->i", operators.vertex_normals(bumped, faces)[ring], radial)
    diffused = np.einsum("ij,ij->i", operators.diffused_vertex_normals(bumped, faces, 0.3)[ring], radial)
    # Raw normals around the spike tilt by tens of degrees, diffused ones by a few.
    assert raw.min() < 0.9 and 1 - diffused.min() < 0.25 * (1 - raw.min())


def test_best_split_finds_a_positive_split_of_a_sheared_prism_and_none_of_a_flipped_one():
    faces = np.array([[0, 1, 2]])
    wrap = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    sheared = wrap + [0.3, 0.0, 0.5]
    sheared[1] += [0.4, 0.0, 0.0]
    flipped = wrap[[0, 2, 1]] + [0.0, 0.0, 0.5]  # the skin triangle wound the other way round
    for layers in (1, 2):
        best = lambda skin, layers=layers: tets.best_split_smallest_volumes(faces, 3, tets.stack_layers(skin, wrap, layers), layers)
        assert best(sheared)[0] > 0
        assert best(flipped)[0] <= 0


def _twisted_prism(degrees: float, height: float = 0.02):
    """One wrap triangle (edges 1 cm) and its skin triangle turned by `degrees` about the
    vertical through the centroid and lifted by `height`, cut into two stacked prisms."""
    faces = np.array([[0, 1, 2]])
    wrap = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.01, 0.0]])
    centre = wrap.mean(0)
    angle = np.radians(degrees)
    turn = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    skin = (wrap - centre) @ turn.T + centre + [0.0, 0.0, height]
    tet = tets.prism_tets(faces, 3, layers=2)
    points = tets.stack_layers(skin, wrap, 2)
    interior = np.zeros(9, bool)
    interior[3:6] = True
    bounds = 0.02 * tets.nominal_tet_volumes(points, faces[np.zeros(len(tet), int)], 3, 2)
    return points, tet, interior, bounds


def test_untangle_interior_lifts_every_tet_of_a_twisted_prism_and_moves_only_the_interior():
    points, tet, interior, bounds = _twisted_prism(-120)
    assert (tets.tet_signed_volumes(points, tet) <= 0).any()  # straight fibers invert here
    untangled = tets.untangle_interior(points, tet, interior, bounds)
    # Lifted onto the bound, up to the rounding of two ways of taking a determinant.
    assert (tets.tet_signed_volumes(untangled, tet) >= bounds * (1 - 1e-9)).all()
    np.testing.assert_array_equal(untangled[~interior], points[~interior])


def test_untangle_interior_leaves_a_sound_mesh_as_it_is():
    points, tet, interior, bounds = _twisted_prism(-30)
    assert (tets.tet_signed_volumes(points, tet) >= bounds).all()
    np.testing.assert_array_equal(tets.untangle_interior(points, tet, interior, bounds), points)
