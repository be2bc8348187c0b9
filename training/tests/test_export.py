"""Export graphs and their checks, the RBF warp, skin encoder, fitting and PCA baseline, on
the tiny synthetic spheres of test_model (no anny, no trained model needed)."""
from __future__ import annotations

import dataclasses

import numpy as np
import onnx
import pytest
import torch

from training.evaluation.fitting import FitConfig, fit_codes
from training.evaluation.pca_baseline import fit_pca_regression
from training.export import decoder_graph, graphs
from training.export.bundle_files import code_correlation_json, mirror_pairs, rbf_json
from training.export.rbf import build_rbf_system, farthest_points
from training.model.network import use_sparse_products, uses_sparse_products
from training.model.skin_encoder import SkinEncoderConfig, fit_skin_encoder, level_vertices, refine_skin_encoder, skin_encoder_for
from training.model.spiral import use_slot_major_layout
from training.model.train import build_model
from training.tests.test_model import TINY, _model, one_thread, setup  # noqa: F401  (fixtures)


def _browser_decoder(setup, sphere_layers, blendshape_level: int = 0):
    """blendshape_level 0: no measurement blendshapes; else their fields' hierarchy level."""
    skin, wrap, _, e_mask = sphere_layers
    if not blendshape_level:
        return graphs.BrowserDecoder(_model(setup), skin, wrap, e_mask).eval()
    torch.manual_seed(0)
    model = build_model(dataclasses.replace(TINY, measurement_blendshapes=True, blendshape_level=blendshape_level),
                        *setup)
    with torch.no_grad():
        model.skin_blendshapes.normal_(std=0.01)
        model.wrap_blendshapes.normal_(std=0.01)
    return graphs.BrowserDecoder(model, skin, wrap, e_mask).eval()


def test_browser_decoder_layout(setup, sphere_layers):
    skin, wrap, _, e_mask = sphere_layers
    decoder = _browser_decoder(setup, sphere_layers)
    z = torch.randn(2, TINY.latent_size)
    with torch.no_grad():
        out = decoder(z).numpy()
        x = decoder.model.decode(z).numpy()
    v = len(skin)
    assert out.shape == (2, 2 * v, 3)
    np.testing.assert_allclose(out[:, :v], x[:, :v], atol=1e-7)
    np.testing.assert_allclose(out[:, v:][:, ~e_mask], x[:, v:], atol=1e-7)  # decoded wrap rows
    offset = (wrap - skin)[e_mask]  # inside E the wrap follows the skin at the template offset
    np.testing.assert_allclose(out[:, v:][:, e_mask], x[:, :v][:, e_mask] + offset, atol=1e-6)


def test_wrap_ignores_the_soft_tissue_code(setup):
    model = _model(setup)
    assert model.config.wrap_from_skeleton_only
    z = torch.randn(1, TINY.latent_size)
    soft = z.clone()
    soft[:, TINY.skeleton_latents + 3:] += 5.0
    with torch.no_grad():
        a, b = model.decode(z), model.decode(soft)
    split = model.split
    assert torch.equal(a[:, split:], b[:, split:]) and not torch.allclose(a[:, :split], b[:, :split])


def test_slot_major_layout_is_the_same_function(setup):
    model = _model(setup)
    z = torch.randn(3, TINY.latent_size, requires_grad=True)
    target = torch.randn(3, model.split + (model.decode(z).shape[1] - model.split), 3)
    outputs, gradients = [], []
    for slot_major, by_matmul in ((False, False), (True, False), (True, True)):
        use_slot_major_layout(model, slot_major, by_matmul)
        x = model.decode(z)
        (gradient,) = torch.autograd.grad((x - target).abs().sum(), z)
        outputs.append(x.detach())
        gradients.append(gradient)
    for layout in (1, 2):
        torch.testing.assert_close(outputs[layout], outputs[0], atol=1e-6, rtol=1e-5)
        torch.testing.assert_close(gradients[layout], gradients[0], atol=1e-5, rtol=1e-4)


def test_decoder_graph_parts(setup, sphere_layers, tmp_path):
    """decoder.onnx's parts: 0 is the browser decoder; 1 its skin rows; 2 its wrap rows once
    the skin's E rows are added, to the bit, as the page assembles them."""
    _, _, _, e_mask = sphere_layers
    decoder = _browser_decoder(setup, sphere_layers, blendshape_level=1)
    use_slot_major_layout(decoder.model)
    z = torch.randn(1, TINY.latent_size)
    path = tmp_path / "decoder.onnx"
    assert decoder_graph.export_decoder_graph(decoder, z, path) > 0
    z2 = torch.randn(1, TINY.latent_size).numpy()
    both, skin, wrap = (decoder_graph.decode_part(path, z2, part) for part in ("both", "skin", "wrap"))
    v = decoder.vertex_count
    with torch.no_grad():
        np.testing.assert_allclose(both, decoder(torch.from_numpy(z2)).numpy(), atol=1e-5)
    assert skin.shape == wrap.shape == (1, v, 3)
    np.testing.assert_array_equal(skin, both[:, :v])
    np.testing.assert_array_equal(wrap[:, ~e_mask], both[:, v:][:, ~e_mask])
    wrap[:, e_mask] += skin[:, e_mask]
    np.testing.assert_array_equal(wrap, both[:, v:])
    graph = onnx.load(str(path)).graph
    assert [n.op_type for n in graph.node].count("If") == 3
    contents = {t.raw_data for t in graph.initializer if len(t.raw_data) > 64}
    assert len(contents) == sum(len(t.raw_data) > 64 for t in graph.initializer)  # one copy of x_mean, x_std


@pytest.mark.parametrize("blendshape_level", [0, 1, 2], ids=["plain", "blendshapes-level-1", "blendshapes-level-2"])
def test_onnx_decoder_and_gradient_match_torch(setup, sphere_layers, tmp_path, blendshape_level):
    decoder = _browser_decoder(setup, sphere_layers, blendshape_level)
    use_slot_major_layout(decoder.model)  # as the export does
    z = torch.randn(1, TINY.latent_size)
    path = graphs.export_onnx(decoder, (z,), tmp_path / "decoder.onnx", ["z"], ["vertices"])
    assert graphs.narrow_index_constants(path) > 0
    nodes = onnx.load(str(path)).graph.node
    assert any(n.op_type == "Expand" for n in nodes)  # the pools' weights: expanded at load, not stored
    assert not any(n.metadata_props for n in nodes)  # no stack traces naming the checkout
    with torch.no_grad():
        np.testing.assert_allclose(graphs.onnx_outputs(path, {"z": z.numpy()})[0], decoder(z).numpy(), atol=1e-5)

    loss = graphs.SkinFitLoss(decoder.model)
    v = decoder.model.split
    target = torch.randn(1, v, 3) * 0.1
    weights = torch.rand(1, v)
    traced = graphs.loss_and_gradient_module(loss, z, target, weights)
    path = graphs.export_onnx(traced, (z, target, weights), tmp_path / "fit.onnx",
                              ["z", "target_skin", "weights"], ["loss", "gradient"])
    # The gradient's ScatterND indices (int64 only) are stored as int16 and widened by a Cast.
    assert graphs.narrow_index_constants(path) > 0
    assert any(n.op_type == "Cast" and n.input[0].endswith("_int16") for n in onnx.load(str(path)).graph.node)
    z2 = torch.randn(1, TINY.latent_size)  # a different point than the traced one
    got_loss, got_grad = graphs.onnx_outputs(path, {"z": z2.numpy(), "target_skin": target.numpy(),
                                                    "weights": weights.numpy()})
    zg = z2.clone().requires_grad_(True)
    value = loss(zg, target, weights)
    (grad,) = torch.autograd.grad(value.sum(), zg)
    np.testing.assert_allclose(got_loss, value.detach().numpy(), rtol=1e-5)
    np.testing.assert_allclose(got_grad, grad.numpy(), atol=1e-4 * float(grad.abs().max()))


def test_rbf_warp_interpolates_the_centers(sphere_layers):
    skin, wrap, _, _ = sphere_layers
    system = build_rbf_system(wrap, centers=80)
    assert len(set(system.center_ids.tolist())) == 80
    target = wrap * np.array([1.1, 0.9, 1.2]) + 0.05  # an affine move is reproduced everywhere
    moved = system.warp(wrap, target)
    np.testing.assert_allclose(moved, target, atol=1e-9)
    bent = wrap + 0.02 * np.sin(3 * wrap)
    np.testing.assert_allclose(system.warp(wrap[system.center_ids], bent)[:, :], bent[system.center_ids], atol=1e-9)
    assert farthest_points(wrap, 5)[0] == 0


def test_rbf_json_carries_the_whole_template_wrap(sphere_layers):
    import base64

    skin, wrap, _, _ = sphere_layers
    system = build_rbf_system(wrap, centers=40)
    payload = rbf_json(system, wrap, wrap, skin[:50] * 0.5, test_count=10)
    stored = np.frombuffer(base64.b64decode(payload["template_wrap_f32_base64"]), "<f4").reshape(-1, 3)
    assert payload["wrap_vertex_count"] == len(wrap)
    np.testing.assert_array_equal(stored, wrap.astype(np.float32))
    # The centers are rows of that wrap, so the browser's residual vanishes at them.
    np.testing.assert_array_equal(stored[system.center_ids], system.centers.astype(np.float32))


def test_code_correlation_is_the_training_codes_packed_lower_triangle():
    import base64

    rng = np.random.default_rng(3)
    mixing = rng.standard_normal((6, 6)) * np.array([1.0, 0.5, 0.1, 2.0, 0.3, 1.0])
    codes = rng.standard_normal((500, 6)) @ mixing + 4.0
    payload = code_correlation_json(codes)
    lower = np.frombuffer(base64.b64decode(payload["lower_f32_base64"]), "<f4")
    assert payload["size"] == 6 and len(lower) == 21
    expected = np.corrcoef(codes, rowvar=False)
    for i in range(6):
        for j in range(i + 1):
            assert lower[i * (i + 1) // 2 + j] == pytest.approx(expected[i, j], abs=1e-6)
    assert all(lower[i * (i + 1) // 2 + i] == pytest.approx(1.0) for i in range(6))


def test_skin_encoder_recovers_linear_codes(sphere_layers):
    skin = sphere_layers[0]
    rng = np.random.default_rng(0)
    codes = rng.standard_normal((40, 5))
    directions = rng.standard_normal((5, *skin.shape)) * 0.01
    skins = skin + np.einsum("sc,cvd->svd", codes, directions)
    keep = np.arange(0, len(skin), 3)
    encoder = fit_skin_encoder(skins, codes, keep)
    with torch.no_grad():
        got = encoder(torch.from_numpy(skins.astype(np.float32))).numpy()
    np.testing.assert_allclose(got, codes, atol=0.02)
    assert level_vertices([np.array([0, 2, 4, 6]), np.array([1, 3])], 2).tolist() == [2, 6]


def test_skin_encoder_refinement_lowers_the_decoded_skin_error(sphere_layers):
    """The ridge learns codes that decode badly (here: shrunk and shifted codes); refined
    through the decoder, the same linear graph predicts codes whose skins fit."""
    skin = sphere_layers[0]
    rng = np.random.default_rng(2)
    truth = rng.standard_normal((60, 4))
    basis = torch.from_numpy(rng.standard_normal((4, *skin.shape)).astype(np.float32)) * 0.01
    decode = lambda z: torch.from_numpy(skin.astype(np.float32)) + torch.einsum("bc,cvd->bvd", z, basis)
    skins = decode(torch.from_numpy(truth.astype(np.float32))).numpy()
    keep = np.arange(0, len(skin), 2)
    ridge = fit_skin_encoder(skins, 0.4 * truth + 0.3, keep, SkinEncoderConfig(components=8))
    config = SkinEncoderConfig(components=8, refine_steps=300, refine_batch=16, refine_lr=0.05)
    refined, losses = refine_skin_encoder(ridge, decode, skins, config, log_every=0)
    target = torch.from_numpy(skins)
    with torch.no_grad():
        before = (decode(ridge(target)) - target).abs().mean()
        after = (decode(refined(target)) - target).abs().mean()
    assert len(losses) == 300 and after < 0.2 * before
    assert torch.equal(refined.basis, ridge.basis) and torch.equal(refined.keep, ridge.keep)


def test_skin_encoder_for_caches_by_model_and_data(setup, sphere_layers, tmp_path):
    model = _model(setup)
    rng = np.random.default_rng(3)
    skins = sphere_layers[0] * (1 + 0.05 * rng.standard_normal((10, 1, 1)))
    codes = rng.standard_normal((10, TINY.latent_size))
    layers = np.concatenate([skins, 0.6 * skins[:, ~sphere_layers[3]]], 1)  # X: skin, wrap outside E
    config = SkinEncoderConfig(components=4, refine_steps=2, refine_batch=4)
    with pytest.raises(ValueError, match="layers"):
        skin_encoder_for(model, skins, codes, config, cache_dir=tmp_path)
    first, summary = skin_encoder_for(model, skins, codes, config, layers, cache_dir=tmp_path)
    assert len(list(tmp_path.iterdir())) == 1 and summary["config"]["refine_steps"] == 2
    assert not uses_sparse_products(model)  # the refinement's sparse products are switched back off
    use_sparse_products(model)
    skin_encoder_for(model, skins, codes, config, layers * 1.02, cache_dir=None)
    assert uses_sparse_products(model)  # ... and left on where the caller had them (evaluate)
    use_sparse_products(model, False)
    again, summary_again = skin_encoder_for(model, skins, codes, config, layers, cache_dir=tmp_path)
    assert torch.equal(first.weights, again.weights) and summary_again == summary
    skin_encoder_for(model, skins, codes, config, layers * 1.01, cache_dir=tmp_path)  # other data, other entry
    assert len(list(tmp_path.iterdir())) == 2


def test_fit_codes_reaches_a_known_code():
    rng = np.random.default_rng(1)
    basis = torch.from_numpy(rng.standard_normal((4, 30, 3)).astype(np.float32)) * 0.01
    decode = lambda z: torch.einsum("bc,cvd->bvd", z, basis)
    truth = torch.tensor([[0.5, -1.0, 0.3, 0.8], [1.0, 0.2, -0.4, 0.0]])
    target = decode(truth)
    start = torch.zeros_like(truth)
    z, loss, steps = fit_codes(decode, start, target, torch.ones(2, 30), torch.zeros(4), torch.full((4,), 0.5))
    start_loss = graphs.skin_l1(decode(start), target, torch.ones(2, 30))
    assert (loss < 0.1 * start_loss).all() and (steps <= FitConfig().max_steps).all()
    np.testing.assert_allclose(graphs.skin_l1(decode(z), target, torch.ones(2, 30)), loss, rtol=1e-5)


def test_a_small_rise_does_not_stop_the_fit():
    """Adam is not monotone: the loss here rises 7 % at step 3 and then falls further; only a
    small improvement counts as converged, so the fit goes on past the rise."""
    basis = torch.zeros(2, 1, 3)
    basis[0, 0, 0], basis[1, 0, 1] = 0.015, 0.01
    decode = lambda z: torch.einsum("bc,cvd->bvd", z, basis)
    target = decode(torch.tensor([[0.95, 5.0]]))
    _, loss, steps = fit_codes(decode, torch.zeros(1, 2), target, torch.ones(1, 1), torch.zeros(2), torch.ones(2),
                               FitConfig(lr=0.9))
    assert steps.item() > 3 and loss.item() < 0.5 * graphs.skin_l1(decode(torch.zeros(1, 2)), target, torch.ones(1, 1)).item()


def test_pca_regression_is_linear_in_the_measurements():
    rng = np.random.default_rng(2)
    m = rng.standard_normal((50, 7))
    shapes = rng.standard_normal((7, 90))
    x = m @ shapes + 0.001 * rng.standard_normal((50, 90))
    pca = fit_pca_regression(x, m, components=10)
    change = np.eye(7)[1] * 0.5
    np.testing.assert_allclose(pca.displacement(change), 0.5 * shapes[1], atol=0.01)


def test_mirror_pairs_on_a_symmetric_mesh(sphere_layers):
    skin = sphere_layers[0]
    pairs = mirror_pairs(skin)
    assert len(pairs) > 0 and (pairs[:, 0] < pairs[:, 1]).all()
    np.testing.assert_allclose(skin[pairs[:, 0]] * [-1, 1, 1], skin[pairs[:, 1]], atol=2e-3)


def test_mean_absolute_error_is_the_papers_eq_10():
    """Eq. (10) averages |dx|, |dy|, |dz|; a (3, 4, 0) mm offset is 7/3 mm there and 5 mm Euclidean."""
    from training.evaluation.report import euclidean_error_mm, mean_absolute_error_mm
    a = np.zeros((2, 4, 3))
    b = a + np.array([0.003, -0.004, 0.0])
    np.testing.assert_allclose(mean_absolute_error_mm(a, b), [7 / 3, 7 / 3])
    np.testing.assert_allclose(euclidean_error_mm(a, b), [5.0, 5.0])
