"""Mesh hierarchy (decimation, pooling, spirals) and SpiralNet++ layers on the anny topology."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from training.model import hierarchy, spiral

TEMPLATE_PHENOTYPE = np.array([[1.0, 0.792, 0.5, 0.5, 0.5, 0.5]])


@pytest.fixture(scope="module")
def anny_template():
    from training.data import body_model

    topo = body_model.topology()
    skin = body_model.rest_bodies(TEMPLATE_PHENOTYPE, np.zeros((1, 254))).skin_vertices[0]
    return skin, topo.faces, topo.e_vertex_mask


@pytest.fixture(scope="module")
def built(anny_template, tmp_path_factory):
    """(hierarchy, cache dir, unused, per-component level positions)."""
    skin, faces, mask = anny_template
    cache = tmp_path_factory.mktemp("hierarchy-cache")
    hier = hierarchy.load_or_build_hierarchy(cache, skin, faces, mask)
    seconds = None
    positions = {}
    for name, base in (("skin", skin), ("wrap", skin[hier.wrap_to_skin])):
        levels = [base]
        for keep in getattr(hier, name).keep:
            levels.append(levels[-1][keep])
        positions[name] = levels
    return hier, cache, seconds, positions


def _edges(faces: np.ndarray) -> np.ndarray:
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0, return_counts=True)


def _components(faces: np.ndarray, n: int) -> int:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    e, _ = _edges(faces)
    return connected_components(coo_matrix((np.ones(len(e)), e.T), shape=(n, n)), directed=False)[0]


def _neighbours(faces: np.ndarray, n: int) -> list[set[int]]:
    out: list[set[int]] = [set() for _ in range(n)]
    for a, b in _edges(faces)[0].tolist():
        out[a].add(b)
        out[b].add(a)
    return out


COMPONENTS = ("skin", "wrap")


def test_wrap_map(built, anny_template):
    hier, _, _, _ = built
    mask = anny_template[2]
    np.testing.assert_array_equal(hier.wrap_to_skin, np.flatnonzero(~mask))
    assert hier.skin.vertex_counts[0] == len(mask) and hier.wrap.vertex_counts[0] == (~mask).sum()


@pytest.mark.parametrize("name", COMPONENTS)
def test_levels_shrink_by_about_four(built, name):
    comp = built[0].__getattribute__(name)
    assert comp.levels == 4 and len(comp.vertex_counts) == 5
    for fine, coarse in zip(comp.vertex_counts[:-1], comp.vertex_counts[1:]):
        assert 3 <= fine / coarse <= 5


@pytest.mark.parametrize("name", COMPONENTS)
def test_coarse_meshes_are_valid(built, name):
    comp = getattr(built[0], name)
    for faces, n in zip(comp.faces, comp.vertex_counts):
        assert faces.dtype == np.int64 and faces.min() >= 0 and faces.max() < n
        assert len(np.unique(faces)) == n  # no unused vertices
        srt = np.sort(faces, axis=1)
        assert (srt[:, 0] != srt[:, 1]).all() and (srt[:, 1] != srt[:, 2]).all()
        assert len(np.unique(srt, axis=0)) == len(faces)
        _, counts = _edges(faces)
        assert counts.max() <= 2  # edge-manifold
        assert _components(faces, n) == 1
        if name == "skin":  # closed genus 0 at every level
            assert (counts == 2).all() and n - len(counts) + len(faces) == 2


@pytest.mark.parametrize("name", COMPONENTS)
def test_pooling_operators(built, name):
    comp = getattr(built[0], name)
    levels = built[3][name]
    for level in range(comp.levels):
        keep, idx, w = comp.keep[level], comp.up_idx[level], comp.up_weight[level]
        fine, coarse = comp.vertex_counts[level], comp.vertex_counts[level + 1]
        assert keep.dtype == np.int64 and keep.shape == (coarse,)
        assert len(np.unique(keep)) == coarse and keep.min() >= 0 and keep.max() < fine
        assert idx.shape == w.shape == (fine, 3) and idx.dtype == np.int64 and w.dtype == np.float32
        assert idx.min() >= 0 and idx.max() < coarse
        assert (w >= 0).all() and np.allclose(w.sum(1), 1, atol=1e-6)
        # upsample(downsample(f)) reproduces a linear function of position.
        direction = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
        f = torch.from_numpy(levels[level] @ direction).float()[None, :, None]
        back = spiral.upsample(spiral.downsample(f, torch.from_numpy(keep)), torch.from_numpy(idx),
                               torch.from_numpy(w))
        rel = ((back - f).square().mean().sqrt() / f.std()).item()
        assert rel < (0.01 if level == 0 else 0.1), (level, rel)
        np.testing.assert_allclose(back[0, keep, 0].numpy(), f[0, keep, 0].numpy(), atol=1e-6)


@pytest.mark.parametrize("name", COMPONENTS)
def test_spirals(built, name):
    comp = getattr(built[0], name)
    for faces, n, spir in zip(comp.faces, comp.vertex_counts, comp.spirals):
        assert spir.shape == (n, 9) and spir.dtype == np.int64
        assert spir.min() >= 0 and spir.max() < n
        np.testing.assert_array_equal(spir[:, 0], np.arange(n))
        rings = _neighbours(faces, n)
        for v in range(n):
            ring, seq = rings[v], spir[v].tolist()
            assert len(set(seq)) == min(9, n)
            if len(ring) <= 8:
                assert set(seq[1:1 + len(ring)]) == ring
                # Rotational order: consecutive 1-ring entries share an edge.
                assert sum(b not in rings[a] for a, b in zip(seq[1:len(ring)], seq[2:1 + len(ring)])) <= 1
            else:
                assert set(seq[1:]) <= ring


def test_small_open_mesh_and_padding(sphere_layers):
    skin, _, faces, e_mask = sphere_layers
    wfaces, ids = hierarchy.wrap_faces(faces, e_mask)
    comp = hierarchy.build_component_hierarchy(skin[ids], wfaces, levels=2)
    assert all(3 <= a / b <= 5 for a, b in zip(comp.vertex_counts[:-1], comp.vertex_counts[1:]))
    assert _components(comp.faces[-1], comp.vertex_counts[-1]) == 1
    # A component smaller than the spiral repeats its sequence deterministically.
    tiny = hierarchy.spirals(np.array([[0, 1, 2], [0, 2, 3]]), 4, 9)
    np.testing.assert_array_equal(tiny[:, 0], np.arange(4))
    assert all(set(row) == {0, 1, 2, 3} for row in tiny.tolist())


def test_cache_loads_identical_arrays(built, anny_template):
    hier, cache, _, _ = built
    again = hierarchy.load_or_build_hierarchy(cache, *anny_template)
    assert len(list(cache.glob("*.npz"))) == 1
    np.testing.assert_array_equal(again.wrap_to_skin, hier.wrap_to_skin)
    for name in COMPONENTS:
        a, b = getattr(hier, name), getattr(again, name)
        assert a.vertex_counts == b.vertex_counts
        for field in ("faces", "keep", "up_idx", "up_weight", "spirals"):
            for x, y in zip(getattr(a, field), getattr(b, field), strict=True):
                assert x.dtype == y.dtype
                np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("channels", [(4, 8), (8, 3)])
def test_spiral_conv_shape_and_gradients(built, channels):
    comp = built[0].wrap
    c_in, c_out = channels
    conv = spiral.SpiralConv(c_in, c_out, comp.spirals[1])
    assert conv.linear_first == (c_out < c_in)
    x = torch.randn(2, comp.vertex_counts[1], c_in, requires_grad=True)
    y = conv(x)
    assert y.shape == (2, comp.vertex_counts[1], c_out)
    # Both orders compute the same map: the plain gather-first formula.
    s = torch.from_numpy(comp.spirals[1])
    ref = conv.layer(x[:, s].reshape(2, len(s), -1))
    torch.testing.assert_close(y, ref, atol=1e-5, rtol=1e-5)
    y.square().sum().backward()
    assert x.grad is not None and x.grad.abs().sum() > 0
    assert conv.layer.weight.grad.abs().sum() > 0 and conv.layer.bias.grad.abs().sum() > 0


class _Tiny(torch.nn.Module):
    def __init__(self, comp: hierarchy.ComponentHierarchy, level: int):
        super().__init__()
        self.enc = spiral.SpiralConv(3, 8, comp.spirals[level])
        self.pool = spiral.Pool(comp.keep[level], comp.up_idx[level], comp.up_weight[level])
        self.mid = spiral.SpiralConv(8, 4, comp.spirals[level + 1])
        self.dec = spiral.SpiralConv(4, 3, comp.spirals[level])

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.pool.down(torch.relu(self.enc(x)))
        return self.dec(self.pool.up(torch.relu(self.mid(h))))


def test_onnx_export_matches_torch(built, tmp_path):
    ort = pytest.importorskip("onnxruntime")
    comp = built[0].wrap
    torch.manual_seed(0)
    model = _Tiny(comp, 2).eval()
    x = torch.randn(2, comp.vertex_counts[2], 3)
    path = tmp_path / "tiny.onnx"
    torch.onnx.export(model, (x,), str(path), dynamo=True, opset_version=18, input_names=["x"])
    import onnx

    ops = {node.op_type for node in onnx.load(str(path)).graph.node}
    assert not ops & {"ScatterND", "ScatterElements", "Scatter"}
    got = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"]).run(None, {"x": x.numpy()})[0]
    with torch.no_grad():
        np.testing.assert_allclose(got, model(x).numpy(), atol=1e-5, rtol=1e-5)


def test_a_conv_at_the_kept_vertices_is_the_full_conv_then_down_sampling(built):
    comp = built[0].skin
    torch.manual_seed(0)
    full = spiral.SpiralConv(8, 16, comp.spirals[1])
    kept = spiral.SpiralConv(8, 16, comp.spirals[1], comp.keep[1])
    kept.load_state_dict(full.state_dict())
    x = torch.randn(2, comp.vertex_counts[1], 8)
    keep = torch.from_numpy(comp.keep[1])
    torch.testing.assert_close(kept(x), spiral.downsample(full(x), keep), atol=1e-6, rtol=1e-6)
    narrowing = spiral.SpiralConv(8, 3, comp.spirals[1], comp.keep[1])  # linear-first order
    assert narrowing.linear_first and narrowing(x).shape == (2, len(keep), 3)


@pytest.mark.parametrize("level", [0, 2])
def test_sparse_up_sampling_and_fused_decoder_level_match_the_gathers(built, level):
    """sparse_maps computes what spiral.py's gathers compute, forward and backward."""
    from training.model import sparse_maps

    comp = built[0].skin
    idx, weight, coarse = comp.up_idx[level], comp.up_weight[level], comp.vertex_counts[level + 1]
    pool = spiral.Pool(comp.keep[level], idx, weight)
    torch.manual_seed(1)
    conv = spiral.SpiralConv(8, 3, comp.spirals[level])
    up = sparse_maps.SparseMap(sparse_maps.upsampling_matrix(idx, weight, coarse))
    fused = sparse_maps.SparseMap(sparse_maps.upsampled_spiral_matrix(comp.spirals[level], idx, weight, coarse))
    x = torch.randn(2, coarse, 8, requires_grad=True)
    for gathers, sparse in ((pool.up, lambda t: sparse_maps.upsample_sparse(t, up)),
                            (lambda t: conv(pool.up(t)), lambda t: sparse_maps.upsample_and_convolve(
                                t, conv.layer.weight, conv.layer.bias, conv.spiral_length, fused))):
        want, got = gathers(x), sparse(x)
        torch.testing.assert_close(got, want, atol=1e-5, rtol=1e-5)
        probe = torch.randn_like(want)
        (grad_want,) = torch.autograd.grad((want * probe).sum(), x)
        (grad_got,) = torch.autograd.grad((got * probe).sum(), x)
        torch.testing.assert_close(grad_got, grad_want, atol=1e-4, rtol=1e-4)


def test_a_sparse_map_leaves_its_scipy_matrix_intact():
    """Converting to torch sums duplicates in place on a copy, not on the caller's matrix."""
    from training.model import sparse_maps

    idx = np.array([[0, 0, 1], [1, 2, 2]])
    weight = np.array([[0.5, 0.25, 0.25], [0.2, 0.4, 0.4]], np.float32)
    matrix = sparse_maps.upsampling_matrix(idx, weight, 3)
    before = matrix.toarray()
    sparse_map = sparse_maps.SparseMap(matrix)
    np.testing.assert_array_equal(matrix.toarray(), before)
    np.testing.assert_allclose(sparse_map.matrix.to_dense().numpy(), before)
    np.testing.assert_allclose(sparse_map.transposed.to_dense().numpy(), before.T)
