"""SpiralNet++ layers: spiral convolution and the hierarchy's pooling gathers, all (B, V, C).

Everything here is a gather (``index_select`` -> ONNX Gather), a reshape, a matmul or a sum, so
it exports with the dynamo ONNX exporter (opset 18, static shapes): no sparse tensors, no
scatter in the forward pass.

CPU benchmark (torch 2.15, 2 threads on a shared 2-core machine under load ~3, so repeated
runs varied by up to 2x; forward + backward of one SpiralConv, B=64, V=13,348, spiral 9,
median of 3 interleaved runs):

====================================================  ======  ======  ======
variant                                               fwd s   bwd s   total
====================================================  ======  ======  ======
gather-first, ``index_select`` on the vertex dim      1.05    1.34    2.38
gather-first, one flat ``index_select`` on dim 0      0.65    1.80    2.45
vertex-major (V, B, C) gather + permute               1.14    1.27    2.41
vertex-major, k-major gather + 9 addmm                0.98    1.33    2.31
linear-first (C 32 -> 3)                              0.24    0.32    0.56
gather-first (C 32 -> 3)                              0.78    1.45    2.23
====================================================  ======  ======  ======

(C 32 -> 32 unless noted.) The variants gathering the 9x neighbourhood tensor (1 GB at this
size) all cost about the same: a fresh 1 GB allocation alone takes ~0.45 s in page faults,
and gathers/index_adds are memory bound. The backward of the flat dim-0 gather (index_add
over 7.7 M rows of 32 floats) is the slowest part (1.2 s vs 0.4 s on the vertex dim), so the
flat index was dropped. What does pay is ordering the work by channels: with C_out < C_in the
layer applies the 9 weight blocks first (x @ W_k, small) and gathers the C_out-wide result
(4x faster for 32 -> 3). ``SpiralConv`` picks the cheaper order automatically.

These gathers are what the ONNX graphs run. Training and evaluation switch the decoder to
sparse-matrix products of the same maps (sparse_maps.py, ``network.use_sparse_products``),
several times faster in torch eager.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from training.model.sparse_maps import upsample_sparse


def _as_index(array: np.ndarray | torch.Tensor) -> torch.Tensor:
    return torch.as_tensor(np.asarray(array), dtype=torch.int64).contiguous()


class SpiralConv(nn.Module):
    """(B, V, C_in) -> (B, V, C_out): a linear map of the concatenated spiral neighbourhood.

    spiral: (V, L) int64 vertex ids (L = 9 in SpiralNet++). Weight layout is that of
    ``nn.Linear(L * C_in, C_out)`` with input index ``k * C_in + c`` (spiral slot k).
    output_vertices: evaluate the convolution only at these vertices, (B, V, C_in) ->
    (B, len(output_vertices), C_out), in their order: an encoder conv followed by the
    down-sampling gather needs its output only at the kept vertices, a quarter of them.
    """

    def __init__(self, in_channels: int, out_channels: int, spiral: np.ndarray | torch.Tensor,
                 output_vertices: np.ndarray | torch.Tensor | None = None):
        super().__init__()
        spiral = _as_index(spiral)
        self.in_channels, self.out_channels = in_channels, out_channels
        self.input_count = spiral.shape[0]
        self.register_buffer("spiral", spiral, persistent=False)  # (V, L), all input vertices
        if output_vertices is not None:
            spiral = spiral.index_select(0, _as_index(output_vertices))
        self.vertex_count, self.spiral_length = spiral.shape
        self.register_buffer("spiral_flat", spiral.reshape(-1), persistent=False)
        # Linear-first index: row (v, k) of the (V * L) rows of x @ W_k laid out as (V, L).
        slots = torch.arange(self.spiral_length, dtype=torch.int64)
        self.register_buffer("slot_flat", (spiral * self.spiral_length + slots).reshape(-1),
                             persistent=False)
        self.layer = nn.Linear(self.spiral_length * in_channels, out_channels)
        nn.init.xavier_uniform_(self.layer.weight)
        nn.init.zeros_(self.layer.bias)
        self.register_buffer("slot_major_flat", self.slot_flat.reshape(-1, self.spiral_length).T.reshape(-1),
                             persistent=False)
        self.linear_first = out_channels < in_channels
        self.slot_major = False  # see use_slot_major_layout
        self.sum_by_matmul = True

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        batch = x.shape[0]
        v, length = self.vertex_count, self.spiral_length
        if not self.linear_first:
            gathered = x.index_select(1, self.spiral_flat)  # (B, V * L, C_in)
            return self.layer(gathered.reshape(batch, v, length * self.in_channels))
        o = self.out_channels
        w = self.layer.weight.reshape(o, length, self.in_channels).permute(2, 1, 0)
        y = torch.matmul(x, w.reshape(self.in_channels, length * o))  # (B, V_in, L * C_out)
        rows = self.input_count * length
        if self.slot_major:  # rows (k, v): the L contiguous (V, C_out) blocks are summed
            y = y.reshape(batch, rows, o).index_select(1, self.slot_major_flat)
            return sum_blocks(y.reshape(batch, length, v * o), self.sum_by_matmul).reshape(batch, v, o) + self.layer.bias
        y = y.reshape(batch, rows, o).index_select(1, self.slot_flat)
        return y.reshape(batch, v, length, o).sum(dim=2) + self.layer.bias

    def extra_repr(self) -> str:
        order = "linear-first" if self.linear_first else "gather-first"
        return f"{self.in_channels}, {self.out_channels}, vertices={self.vertex_count}, {order}"


def sum_blocks(blocks: torch.Tensor, by_matmul: bool = True) -> torch.Tensor:
    """(B, K, N) -> (B, N): the sum of K contiguous blocks, by default as a product with a row
    of ones, else by ``sum`` (the same sum, to float rounding).

    In onnxruntime-web a MatMul of (1, K) by (K, N) runs faster than ReduceSum over that axis,
    or than K - 1 Adds of the blocks split apart (decoder in onnxruntime-web under Node, one
    thread, alternated runs: 8.5 -> 7.7 ms p50 with the upsampling's sums done the same way);
    torch eager may prefer ``sum``, so its benchmark times both (export.run.bench_decoder)."""
    if not by_matmul:
        return blocks.sum(1)
    ones = blocks.new_ones(1, blocks.shape[1])
    return torch.matmul(ones, blocks).squeeze(1)


def downsample(x: torch.Tensor, keep: torch.Tensor) -> torch.Tensor:
    """(B, V_fine, C) -> (B, V_coarse, C): the kept vertices, keep (V_coarse,) int64."""
    return x.index_select(1, keep)


def upsample(x: torch.Tensor, idx: torch.Tensor, weight: torch.Tensor, slot_major: bool = False,
             sum_by_matmul: bool = True) -> torch.Tensor:
    """(B, V_coarse, C) -> (B, V_fine, C): sum_k weight[:, k] * x[:, idx[:, k]], idx/weight (V_fine, 3).

    slot_major: the same sum over a (B, 3, V_fine, C) gather (see use_slot_major_layout)."""
    fine, k = idx.shape
    if slot_major:
        gathered = x.index_select(1, idx.T.reshape(-1)).reshape(x.shape[0], k, fine, x.shape[2])
        # The weights expanded over the channels (an Expand of a constant, which onnxruntime
        # folds once at load time, so the download stays small), then the three contiguous
        # blocks summed (sum_blocks): onnxruntime's Mul broadcasting over the innermost axis
        # and its ReduceSum over a middle axis both ran about 3x slower.
        scaled = gathered * weight.T.unsqueeze(-1).expand(k, fine, x.shape[2])
        return sum_blocks(scaled.reshape(x.shape[0], k, fine * x.shape[2]), sum_by_matmul).reshape(x.shape[0], fine, x.shape[2])
    gathered = x.index_select(1, idx.reshape(-1)).reshape(x.shape[0], fine, k, x.shape[2])
    return (gathered * weight.unsqueeze(-1)).sum(dim=2)


class Pool(nn.Module):
    """One level step: ``down`` (B, V_fine, C) -> (B, V_coarse, C) and ``up`` back.

    keep: (V_coarse,) int64 into the fine level; idx (V_fine, 3) int64 into the coarse level,
    weight (V_fine, 3) float32 barycentric (from ``hierarchy.ComponentHierarchy``).
    """

    def __init__(self, keep: np.ndarray, idx: np.ndarray, weight: np.ndarray):
        super().__init__()
        self.register_buffer("keep", _as_index(keep), persistent=False)
        self.register_buffer("idx", _as_index(idx), persistent=False)
        self.register_buffer("weight", torch.as_tensor(np.asarray(weight), dtype=torch.float32),
                             persistent=False)
        self.slot_major = False
        self.sum_by_matmul = True
        self.sparse_up = None  # a sparse_maps.SparseMap, set by network.use_sparse_products

    def down(self, x: torch.Tensor) -> torch.Tensor:
        return downsample(x, self.keep)

    def up(self, x: torch.Tensor) -> torch.Tensor:
        if self.sparse_up is not None and x.dtype == torch.float32:
            return upsample_sparse(x, self.sparse_up)
        return upsample(x, self.idx, self.weight.to(x.dtype), self.slot_major, self.sum_by_matmul)


def use_slot_major_layout(module: nn.Module, enabled: bool = True, sum_by_matmul: bool = True) -> nn.Module:
    """Switches every SpiralConv and Pool in `module` to slot-major sums: the gathered rows are
    laid out (slot, vertex) and summed over the leading axis, which adds whole contiguous
    blocks (as a MatMul with ones, or by ``sum``: see sum_blocks). Same function, different
    rounding order; onnxruntime's Gather + sum on the browser decoder runs faster this way
    than over the innermost axis."""
    for layer in module.modules():
        if isinstance(layer, (SpiralConv, Pool)):
            layer.slot_major = enabled
            layer.sum_by_matmul = sum_by_matmul
    return module
