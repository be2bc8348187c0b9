"""The fit's start step (training/model/start_step.py) on small synthetic decoders and a tiny model."""
from __future__ import annotations

import numpy as np
import torch

from training.export import graphs
from training.model.network import ModelConfig, latent_layout, use_sparse_products, uses_sparse_products
from training.model.start_step import (
    StartStepConfig,
    bundle_start_step,
    gauss_newton_start_step,
    learned_soft_latents,
    refine_start,
)
from training.tests.test_model import _model, one_thread, setup  # noqa: F401  (fixtures)

VERTICES, CODE = 60, 5
ALL = np.ones(CODE, bool)


def _linear_decoder(seed: int = 0):
    rng = np.random.default_rng(seed)
    base = torch.from_numpy(rng.standard_normal((VERTICES, 3)).astype(np.float32))
    basis = torch.from_numpy(rng.standard_normal((CODE, VERTICES, 3)).astype(np.float32)) * 0.01
    return lambda z: base + torch.einsum("bc,cvd->bvd", z, basis)


def test_one_step_solves_a_linear_decoder_from_its_kept_vertices():
    decode = _linear_decoder()
    mean, sigma = np.full(CODE, 0.3), np.linspace(0.5, 2.0, CODE)
    keep = np.arange(0, VERTICES, 4)  # 15 vertices, 45 rows for 5 unknowns
    step = gauss_newton_start_step(decode, mean, sigma, keep, ALL, StartStepConfig(ridge=1e-9))
    truth = torch.tensor([[0.1, -1.2, 2.0, 0.4, -0.7]])
    start = torch.zeros(1, CODE)
    skin = decode(truth)
    # The decoded input may carry wrap rows after the skin; only kept skin rows are read.
    decoded = torch.cat([decode(start), torch.full((1, VERTICES, 3), 9.0)], 1)
    with torch.no_grad():
        got = step(skin, decoded, start)
    np.testing.assert_allclose(got.numpy(), truth.numpy(), atol=1e-4)
    assert step.gain.shape == (CODE, 3 * len(keep))


def test_steps_bring_a_curved_decoder_closer_and_the_ridge_holds_them_back():
    linear = _linear_decoder(1)
    decode = lambda z: linear(z) + 0.004 * torch.sin(2 * z).sum(1)[:, None, None]
    mean, sigma = np.zeros(CODE), np.ones(CODE)
    keep = np.arange(VERTICES)
    truth = torch.tensor([[0.8, -0.5, 0.3, 1.0, -0.9]])
    skin = decode(truth)
    errors = []
    for steps in range(4):
        z = refine_start(gauss_newton_start_step(decode, mean, sigma, keep, ALL, StartStepConfig(ridge=1e-6)),
                         decode, skin, torch.zeros(1, CODE), steps)
        errors.append(float((decode(z) - skin).abs().mean()))
    assert errors[1] < 0.5 * errors[0] and errors[3] < errors[1]
    stiff = gauss_newton_start_step(decode, mean, sigma, keep, ALL, StartStepConfig(ridge=100.0))
    moved = refine_start(stiff, decode, skin, torch.zeros(1, CODE), 1)
    assert float(moved.abs().max()) < 0.1 * float(truth.abs().max())


def test_the_start_keeps_each_rows_best_code_when_a_step_overshoots():
    decode = _linear_decoder(3)
    truth = torch.tensor([[0.8, -0.5, 0.3, 1.0, -0.9], [0.2, 0.1, -0.4, 0.6, 0.5]])
    skin = decode(truth)
    # A step that halves the way to the truth, then overshoots far past it.
    moves = iter([0.5, 4.0, 4.0])
    overshooting = lambda target, decoded, z: z + next(moves) * (truth - z)
    z = refine_start(overshooting, decode, skin, torch.zeros(2, CODE), 3)
    np.testing.assert_allclose(z.numpy(), 0.5 * truth.numpy(), atol=1e-6)
    away = lambda target, decoded, z: z + 3.0
    np.testing.assert_array_equal(refine_start(away, decode, skin, truth.clone(), 2).numpy(), truth.numpy())


def test_start_step_onnx_matches_torch(tmp_path):
    decode = _linear_decoder(2)
    moved = np.array([False, True, True, False, True])
    step = gauss_newton_start_step(decode, np.zeros(CODE), np.ones(CODE), np.arange(0, VERTICES, 3), moved).eval()
    z = torch.randn(1, CODE)
    skin, decoded = decode(torch.randn(1, CODE)), torch.cat([decode(z), decode(z)], 1)
    with torch.no_grad():
        ref = step(skin, decoded, z).numpy()
    path = tmp_path / "start_step.onnx"
    graphs.export_onnx(step, (skin, decoded, z), path, ["skin", "vertices", "z"], ["z_next"])
    got = graphs.onnx_outputs(path, {"skin": skin.numpy(), "vertices": decoded.numpy(), "z": z.numpy()})[0]
    np.testing.assert_allclose(got, ref, atol=1e-5)
    np.testing.assert_array_equal(got[0, ~moved], z.numpy()[0, ~moved])  # unmoved latents pass through


def test_a_step_of_the_soft_latents_solves_them_with_the_skeleton_held():
    decode = _linear_decoder(3)
    moved = np.array([False, False, True, True, True])
    step = gauss_newton_start_step(decode, np.zeros(CODE), np.ones(CODE), np.arange(VERTICES), moved,
                                   StartStepConfig(ridge=1e-9))
    truth = torch.tensor([[0.5, -0.4, 1.1, -0.6, 0.9]])
    start = truth.clone()
    start[0, 2:] = 0.0  # skeleton right, soft tissue unknown
    with torch.no_grad():
        got = step(decode(truth), decode(start), start)
    np.testing.assert_allclose(got.numpy(), truth.numpy(), atol=1e-4)
    assert step.gain.shape == (3, 3 * VERTICES)


def test_the_bundle_step_moves_the_learned_soft_latents_only():
    config = ModelConfig()
    layout = dict(latent_layout(config))
    moved = learned_soft_latents(config)
    assert len(moved) == config.latent_size and moved.sum() == config.soft_latents
    assert moved[layout["soft"]].all()
    for part in ("skeleton", "lengths", "circumferences"):
        assert not moved[layout[part]].any()


def test_bundle_start_step_of_a_trained_model_moves_its_soft_latents(setup):
    model = _model(setup)
    rng = np.random.default_rng(4)
    codes = rng.standard_normal((30, model.config.latent_size))
    step = bundle_start_step(model, codes, StartStepConfig(level=1))
    assert step.gain.shape == (model.config.soft_latents, 3 * len(step.keep))
    assert int(step.keep.max()) < model.split  # skin vertices only
    z = torch.from_numpy(codes[:2].astype(np.float32))
    with torch.no_grad():
        decoded = model.decode(z)
        moved = step(decoded[:, :model.split] + 0.001, decoded, z)
    changed = (moved - z).abs().amax(0) > 0
    assert torch.equal(changed, torch.from_numpy(learned_soft_latents(model.config)))


def test_bundle_start_step_works_on_a_model_with_sparse_products_and_leaves_them_on(setup):
    """evaluate runs its model with sparse products; the start step's jacfwd needs the gathers."""
    model = _model(setup)
    codes = np.random.default_rng(4).standard_normal((30, model.config.latent_size))
    want = bundle_start_step(model, codes, StartStepConfig(level=1))
    use_sparse_products(model)
    got = bundle_start_step(model, codes, StartStepConfig(level=1))
    assert uses_sparse_products(model)
    np.testing.assert_array_equal(got.gain, want.gain)

