"""Measurement edit directions (training/model/edit_directions.py) on small linear decoders."""
import numpy as np

from training.data.measurements import NAMES
from training.model.edit_directions import edit_directions, outside_weights, row_edges, solve_direction


def test_solve_direction_meets_its_constraint_and_is_the_constrained_minimum():
    rng = np.random.default_rng(0)
    a = rng.standard_normal((30, 6))
    shape = a.T @ a
    gradient = rng.standard_normal(6)
    free = np.array([True, True, True, False, False, True])
    fixed = np.array([0, 0, 0, 2.0, 0, 0])
    v = solve_direction(shape, gradient, free, fixed, target=1.5, ridge=1e-3)
    np.testing.assert_allclose(gradient @ v, 1.5, atol=1e-9)
    np.testing.assert_array_equal(v[~free], fixed[~free])
    mu = 1e-3 * np.mean(np.diag(shape)[free])
    cost = lambda u: u @ shape @ u + mu * np.sum(u[free] ** 2)
    # Any other feasible point (v plus a step along the constraint's null space) costs more.
    f = np.flatnonzero(free)
    for _ in range(20):
        step = np.zeros(6)
        step[f] = rng.standard_normal(len(f))
        step[f] -= (step[f] @ gradient[f]) / (gradient[f] @ gradient[f]) * gradient[f]
        assert cost(v + 0.01 * step) > cost(v)


def _linear_body(rng):
    """Rows 0-3 the 'arm', rows 4-7 elsewhere, in a chain of edges; a 103-latent code whose
    layout is the model's (0:48 skeleton, 48:51 lengths, 51:99 soft, 99:103 circumferences)."""
    layout = {"skeleton": slice(0, 48), "lengths": slice(48, 51), "soft": slice(51, 99),
              "circumferences": slice(99, 103)}
    rows, d = 8, 103
    basis = rng.standard_normal((rows, 3, d)) * 0.01
    arm_input = 48 + NAMES.index("arm_length")
    basis[:, :, arm_input] = 0.0
    basis[:4, 2, arm_input] = np.linspace(0.0, 0.03, 4)  # stretches the arm...
    basis[4:, 0, arm_input] = np.linspace(0.0, 0.02, 4)  # ...and also bends the rest
    basis[4:, 0, 0] = -np.linspace(0.0, 0.02, 4)  # skeleton latent 0 undoes that bend
    basis[:, :, 51:99] *= 0.0  # soft latents do nothing to the arm here
    decode = lambda z: np.einsum("rcd,bd->brc", basis, z)
    arm_length = lambda x: x[3, 2] - x[0, 2]
    measure = lambda x: np.array([arm_length(x) if n == "arm_length" else x[5, 0] for n in NAMES])
    edges = np.stack([np.arange(rows - 1), np.arange(1, rows)], 1)
    return layout, decode, measure, edges


def test_an_arm_direction_stretches_the_arm_cancels_the_rest_and_keeps_the_soft_tissue():
    rng = np.random.default_rng(1)
    layout, decode, measure, edges = _linear_body(rng)
    codes = rng.standard_normal((200, 103))
    m_std = np.full(7, 0.02)
    outside = {name: np.r_[np.zeros(4), np.ones(4)] for name in NAMES}
    directions = edit_directions(decode, measure, codes, layout, m_std, edges, np.arange(8), outside)
    arm = NAMES.index("arm_length")
    d = directions[arm]
    assert d[48 + arm] == 1.0 and np.all(d[[48, 50, 99, 100, 101, 102]] == 0.0)
    assert np.all(d[51:99] == 0.0)  # a length edit leaves the soft-tissue latents
    moved = decode(d[None])[0]
    np.testing.assert_allclose(measure(moved)[arm], 0.02, rtol=1e-6)  # exactly one std_m
    input_alone = decode(np.eye(103)[48 + arm][None])[0]
    assert np.abs(np.diff(moved[4:, 0])).max() < 0.1 * np.abs(np.diff(input_alone[4:, 0])).max()


def test_row_edges_join_skin_rows_and_wrap_rows_outside_e_only():
    faces = np.array([[0, 1, 2], [1, 2, 3]])
    edges, row_vertex = row_edges(faces, 4, np.array([1, 2, 3]))
    assert {tuple(e) for e in edges[:5]} == {(0, 1), (0, 2), (1, 2), (1, 3), (2, 3)}
    assert {tuple(e) for e in edges[5:]} == {(4, 5), (4, 6), (5, 6)}  # vertex 0 is in E
    np.testing.assert_array_equal(row_vertex, [0, 1, 2, 3, 1, 2, 3])


def test_circumference_weights_free_a_band_at_the_landmark_but_not_the_arms():
    skin = np.array([[0, 0, 1.0], [0, 0, 1.2], [0, 0, 1.0]])
    membership = {"arm_length": np.array([0.0, 0.0, 1.0])}
    w = outside_weights("waist_circumference", membership, skin, 1.0, 0.06)
    np.testing.assert_allclose(w, [0.0, 1.0, 1.0], atol=1e-4)
