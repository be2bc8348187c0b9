"""Head stitching's factorized system on an icosphere whose E is a top cap and a bottom cap."""
from __future__ import annotations

import base64

import numpy as np
import pytest
import trimesh

from training.export.head_stitch import (
    head_mask,
    head_stitch_json,
    head_stitch_system,
    minimum_degree_order,
    region_unknowns,
    restricted_laplacian,
    solve,
    vertex_neighbours,
)


@pytest.fixture(scope="module")
def capped_sphere():
    sphere = trimesh.creation.icosphere(subdivisions=3)
    skin = np.asarray(sphere.vertices, np.float64)
    faces = np.asarray(sphere.faces, np.int64)
    e_mask = (skin[:, 2] > 0.7) | (skin[:, 2] < -0.8)  # the "head" and a "foot"
    return skin, faces, e_mask


def _dense(rows):
    a = np.zeros((len(rows), len(rows)))
    for k, row in enumerate(rows):
        for j, value in row.items():
            a[k, j] = value
    return a


def test_the_head_is_the_top_component_and_the_band_follows_it(capped_sphere):
    skin, faces, e_mask = capped_sphere
    neighbours = vertex_neighbours(faces, len(skin))
    head = head_mask(neighbours, e_mask, skin)
    np.testing.assert_array_equal(head, skin[:, 2] > 0.7)
    unknowns = region_unknowns(neighbours, head, band_hops=2)
    count = int(head.sum())
    np.testing.assert_array_equal(unknowns[:count], np.flatnonzero(head))
    band = unknowns[count:]
    assert len(band) > 0 and np.all(np.diff(band) > 0) and not head[band].any()
    # Every band vertex is within two rings of the head, and the ring just outside is not.
    one_ring = {int(w) for v in np.flatnonzero(head) for w in neighbours[v]}
    two_ring = one_ring | {int(w) for v in one_ring for w in neighbours[v]}
    assert set(band.tolist()) == two_ring - set(np.flatnonzero(head).tolist())


def test_minimum_degree_is_an_order_of_all_unknowns(capped_sphere):
    skin, faces, e_mask = capped_sphere
    neighbours = vertex_neighbours(faces, len(skin))
    rows = restricted_laplacian(neighbours, region_unknowns(neighbours, head_mask(neighbours, e_mask, skin)))
    order = minimum_degree_order(rows)
    np.testing.assert_array_equal(np.sort(order), np.arange(len(rows)))


def test_the_factor_is_the_cholesky_factor_of_the_restricted_laplacian(capped_sphere):
    skin, faces, e_mask = capped_sphere
    system = head_stitch_system(faces, e_mask, skin)
    neighbours = vertex_neighbours(faces, len(skin))
    a = _dense(restricted_laplacian(neighbours, system.unknowns))
    # Degree on the diagonal (the whole mesh's), symmetric, and diagonally dominant at the border.
    np.testing.assert_array_equal(np.diag(a), [len(neighbours[v]) for v in system.unknowns])
    np.testing.assert_array_equal(a, a.T)
    m = len(system.unknowns)
    lower = np.zeros((m, m))
    for col in range(m):
        span = slice(system.column_starts[col], system.column_starts[col + 1])
        assert system.rows[span][0] == col and np.all(system.rows[span][1:] > col)  # diagonal first
        lower[system.rows[span], col] = system.values[span]
    permuted = a[np.ix_(system.order, system.order)]
    np.testing.assert_allclose(lower @ lower.T, permuted, atol=1e-12)
    rhs = np.random.default_rng(1).normal(size=m)
    np.testing.assert_allclose(solve(system, rhs), np.linalg.solve(a, rhs), atol=1e-12)
    assert system.nonzeros < m * (m + 1) // 2  # sparse, not the dense triangle


def test_the_bundle_file_round_trips_and_its_test_vector_solves(capped_sphere):
    skin, faces, e_mask = capped_sphere
    system = head_stitch_system(faces, e_mask, skin)
    payload = head_stitch_json(system)
    read = lambda key, dtype: np.frombuffer(base64.b64decode(payload[key]), dtype)
    np.testing.assert_array_equal(read("unknowns_i32_base64", "<i4"), system.unknowns)
    np.testing.assert_array_equal(read("rows_u16_base64", "<u2"), system.rows)
    assert payload["head_count"] == int((skin[:, 2] > 0.7).sum())
    assert payload["nonzeros"] == len(read("values_f32_base64", "<f4"))
    rhs = np.frombuffer(base64.b64decode(payload["test"]["rhs_f64_base64"]))
    expected = np.frombuffer(base64.b64decode(payload["test"]["solution_f64_base64"]))
    a = _dense(restricted_laplacian(vertex_neighbours(faces, len(skin)), system.unknowns))
    np.testing.assert_allclose(a @ expected, rhs, atol=1e-12)
