"""Measurement edit directions in code space (beyond the paper): what a measurement slider adds.

Moving a measurement input alone changes the decoded body by less than asked, and not only
where it should (the report's `measurement_error_mm` and `locality_*`): the encoder also keeps
some of each measurement in the learned latents, and the arm-length input carries some of the
body's overall size. An edit direction d_i moves the whole code instead, chosen so that, to
first order:
  - measurement input i moves by one unit of its normalized value, the other six stay;
  - only learned latents of i's own layer move (lengths: skeleton; circumferences: soft
    tissue), so a circumference edit keeps the bones exactly (the wrap is decoded from the
    skeleton code alone);
  - the measured value of i on the decoded body moves by that unit (std_m meters);
  - outside i's region the body changes shape as little as possible: the least change of the
    mesh's edge vectors, each weighted by how little its vertices belong to the region (a leg
    edit may lift the body above the legs, which changes no edge there); for the arm also the
    least displacement outside it, since nothing else need move; plus a small ridge on the
    latents in σ units, so that latents which do nothing visible stay.
The decoder is linearized by central differences at the mean code (where the app starts) and
at a few training codes, and the result is one fixed direction per measurement, the same for
every body (model.json's `measurement_edit_directions`; the app's measurement sliders move
along it). The measured change is asked for on average over those codes. For a circumference
its spread over them counts in the objective too (Σ_k (g_k·v − t)², which on the constraint is
the variance term below), so that the slider's gain varies as little as one direction allows:
without it the gain was 1.4–1.55 at the mean code and 0.6–1.45 at validation codes. The
lengths go without that term: their gain varied little anyway (0.8–1.1), and on the
validation split the term made the arm edit move the legs twice as much (leg / arm 0.073 →
0.144, female).
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from training.data.body_model import ARM_BONES, LEG_BONES, TORSO_BONES, region_membership
from training.data.measurements import CIRCUMFERENCES, LENGTHS, NAMES
from training.geometry.operators import unique_edges

MEASUREMENT_REGION_BONES = {"torso_length": TORSO_BONES, "arm_length": ARM_BONES, "leg_length": LEG_BONES}
ANCHORED = ("arm_length",)  # edits whose outside should not even move


@dataclasses.dataclass(frozen=True)
class EditDirectionConfig:
    codes: int = 12  # training codes the decoder is linearized at (seeded draw), besides the mean code
    gain_weight: float = 1.0  # circumferences: the measured change's spread over those codes, relative to the shape term
    step_sigmas: float = 0.25  # central-difference step, in σ of each latent
    ridge: float = 1e-2  # on the free latents (σ units), relative to the shape term's mean diagonal
    band_m: float = 0.06  # circumferences: the free band's Gaussian half-width around the landmark height
    seed: int = 0


def measurement_entries(layout: dict[str, slice]) -> np.ndarray:
    """Code indices of the 7 measurements in measurements.NAMES order."""
    return np.r_[np.arange(layout["lengths"].start, layout["lengths"].stop),
                 np.arange(layout["circumferences"].start, layout["circumferences"].stop)]


def free_latents(layout: dict[str, slice], size: int, name: str) -> np.ndarray:
    """(size,) bool: the learned latents of the measurement's layer."""
    free = np.zeros(size, bool)
    free[layout["skeleton"] if name in LENGTHS else layout["soft"]] = True
    return free


def outside_weights(name: str, membership: dict[str, np.ndarray], template_skin: np.ndarray,
                    landmark_height_m: float | None, band_m: float) -> np.ndarray:
    """(V,) in [0, 1]: how much a vertex lies outside the measurement's region (1: keep it).

    Lengths: outside the region's bones. Circumferences: outside a horizontal band around the
    landmark on the body without the arms (a hanging hand at hip height is not the hip)."""
    if name in MEASUREMENT_REGION_BONES:
        return 1.0 - membership[name]
    band = np.exp(-((template_skin[:, 2] - landmark_height_m) / band_m) ** 2)
    return 1.0 - band * (1.0 - membership["arm_length"])


def solve_direction(shape: np.ndarray, gradient: np.ndarray, free: np.ndarray, fixed: np.ndarray,
                    target: float, ridge: float) -> np.ndarray:
    """The direction v (σ units) minimizing vᵀ shape v + μ |v_free|² with gradient · v = target.

    shape: (D, D) symmetric positive semi-definite; gradient: (D,) of the measured value per σ
    unit; free: (D,) bool; fixed: (D,) the values of the other entries (zero but the input's
    own); μ = ridge × the mean diagonal of shape over the free latents. Closed form of the
    equality-constrained quadratic (Lagrange): v_F = H⁻¹(α g_F − c), H = S_FF + μI, c = S_Fx v_x;
    if the free latents cannot move the measured value at all, α = 0 (the least change)."""
    f = np.flatnonzero(free)
    x = np.flatnonzero(~free)
    mu = ridge * float(np.mean(np.diag(shape)[f])) or ridge
    h = shape[np.ix_(f, f)] + mu * np.eye(len(f))
    c = shape[np.ix_(f, x)] @ fixed[x]
    g = gradient[f]
    h_inv_c, h_inv_g = np.linalg.solve(h, c), np.linalg.solve(h, g)
    reach = g @ h_inv_g
    # Free latents that cannot move the measured value leave it to the input (no constraint).
    alpha = (target - gradient[x] @ fixed[x] + g @ h_inv_c) / reach if reach > 1e-12 * (g @ g + 1e-300) else 0.0
    v = fixed.astype(np.float64).copy()
    v[f] = alpha * h_inv_g - h_inv_c
    return v


def row_edges(faces: np.ndarray, vertex_count: int, wrap_vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edges between rows of X (skin V rows, then the wrap rows outside E) and each row's vertex id."""
    skin = unique_edges(faces)
    row_of_wrap = np.full(vertex_count, -1, np.int64)
    row_of_wrap[wrap_vertices] = vertex_count + np.arange(len(wrap_vertices))
    wrap = row_of_wrap[skin]
    wrap = wrap[(wrap >= 0).all(1)]
    return np.concatenate([skin, wrap]), np.concatenate([np.arange(vertex_count), wrap_vertices])


def linearize(decode: Callable[[np.ndarray], np.ndarray], measure: Callable[[np.ndarray], np.ndarray],
              code: np.ndarray, sigma: np.ndarray, step_sigmas: float) -> tuple[np.ndarray, np.ndarray]:
    """(J (R, 3, D) m per σ unit, G (7, D) m per σ unit) at one code, by central differences."""
    d = len(code)
    steps = np.eye(d) * (step_sigmas * sigma)
    codes = np.concatenate([code + steps, code - steps])
    x = decode(codes)  # (2D, R, 3)
    m = np.stack([measure(sample) for sample in x])  # (2D, 7)
    scale = 1.0 / (2.0 * step_sigmas)
    return np.moveaxis((x[:d] - x[d:]) * scale, 0, -1), ((m[:d] - m[d:]) * scale).T


def edit_directions(decode: Callable[[np.ndarray], np.ndarray], measure: Callable[[np.ndarray], np.ndarray],
                    codes: np.ndarray, layout: dict[str, slice], m_std: np.ndarray, edges: np.ndarray,
                    row_vertex: np.ndarray, outside: dict[str, np.ndarray],
                    config: EditDirectionConfig = EditDirectionConfig()) -> np.ndarray:
    """(7, D) directions in code units per unit of each normalized measurement.

    decode: (B, D) codes -> (B, R, 3) rows of X in m; measure: (R, 3) -> (7,) m;
    codes: the training codes (S, D); m_std: (7,) m; edges: (E, 2) rows of X;
    row_vertex: (R,) the vertex of each row; outside: per measurement name, (V,) weights."""
    sigma = codes.std(0)
    sigma = np.where(sigma > 0, sigma, 1.0)
    rng = np.random.default_rng(config.seed)
    at = np.vstack([codes.mean(0, keepdims=True),
                    codes[rng.choice(len(codes), size=min(config.codes, len(codes)), replace=False)]])
    d = codes.shape[1]
    shapes = {name: np.zeros((d, d)) for name in NAMES}
    gradients = []
    for code in at:
        jacobian, g = linearize(decode, measure, code, sigma, config.step_sigmas)
        gradients.append(g)
        edge_change = (jacobian[edges[:, 0]] - jacobian[edges[:, 1]]).reshape(-1, d)
        for name in NAMES:
            w_row = outside[name][row_vertex]
            w_edge = np.repeat(0.5 * (w_row[edges[:, 0]] + w_row[edges[:, 1]]), 3)[:, None]
            weighted = w_edge * edge_change
            shapes[name] += weighted.T @ weighted / len(edges) / len(at)
            if name in ANCHORED:
                moved = (np.repeat(w_row, 3)[:, None] * jacobian.reshape(-1, d))
                shapes[name] += moved.T @ moved / len(row_vertex) / len(at)
    entries = measurement_entries(layout)
    gradients = np.array(gradients)  # (codes, 7, D)
    directions = np.zeros((7, d))
    for i, name in enumerate(NAMES):
        fixed = np.zeros(d)
        fixed[entries[i]] = 1.0 / sigma[entries[i]]  # the input moves by one code unit
        free = free_latents(layout, d, name)
        mean_gradient = gradients[:, i].mean(0)
        spread = gradients[:, i] - mean_gradient
        gain_spread = spread.T @ spread / len(at)
        f = np.flatnonzero(free)
        scale = np.trace(shapes[name][np.ix_(f, f)]) / max(np.trace(gain_spread[np.ix_(f, f)]), 1e-30)
        weight = config.gain_weight if name in CIRCUMFERENCES else 0.0
        v = solve_direction(shapes[name] + weight * scale * gain_spread, mean_gradient, free, fixed,
                            float(m_std[i]), config.ridge)
        directions[i] = v * sigma
    directions[:, entries] = np.eye(len(entries))  # exact, not up to rounding
    return directions


def measurement_outside_weights(data, band_m: float) -> dict[str, np.ndarray]:
    """Per measurement name, (V,) outside_weights on a data set's template (dataset.TrainingData)."""
    from training.data import body_model

    topology = body_model.topology()
    membership = {name: region_membership(topology.vertex_bone_indices, topology.vertex_bone_weights,
                                          topology.bone_labels, bones) for name, bones in MEASUREMENT_REGION_BONES.items()}
    skin = data.template_skin
    outside = {}
    for name in NAMES:
        height = None
        if name in CIRCUMFERENCES:
            height = float(skin[data.definitions["circumferences"][name]["landmarks"], 2].mean())
        outside[name] = outside_weights(name, membership, skin, height, band_m)
    return outside


def model_edit_directions(model, data, codes: np.ndarray, config: EditDirectionConfig = EditDirectionConfig()
                          ) -> np.ndarray:
    """edit_directions of a trained model (network.TailorMeAutoencoder) on its training data."""
    import torch

    from training.data import body_model
    from training.model.network import latent_layout

    topology = body_model.topology()
    layout = dict(latent_layout(model.config))
    outside = measurement_outside_weights(data, config.band_m)
    edges, row_vertex = row_edges(topology.faces, data.vertex_count, data.wrap_vertices)

    def decode(z: np.ndarray, chunk: int = 52) -> np.ndarray:
        with torch.no_grad():
            return np.concatenate([model.decode(torch.from_numpy(z[i:i + chunk].astype(np.float32))).numpy()
                                   for i in range(0, len(z), chunk)]).astype(np.float64)

    return edit_directions(decode, lambda x: data.measure(x), codes, layout, model.m_std.numpy().astype(np.float64),
                           edges, row_vertex, outside, config)
