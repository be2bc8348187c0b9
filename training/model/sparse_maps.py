"""The decoder's up-sampling and spiral sums as constant sparse matrices, for torch eager speed.

Up-sampling (barycentric, 3 coarse vertices per fine vertex) and the sum over a spiral's 9
slots are fixed linear maps between vertex sets. ``spiral.py`` writes them as gathers
(``index_select``), which is what ONNX needs; in torch eager the gathers and their backward
(``index_add_`` into a zeroed tensor) were 37 % of a training step (docs/notes/model.md). As
CSR matrices applied to a vertex-major (V, B * C) layout, MKL's sparse @ dense does the same
sums: the finest up-sampling (batch 64, 3,337 -> 13,348 vertices, 8 channels) went from 0.22 s
to 0.017 s forward + backward on one thread here.

A decoder level is up-sampling U (V_fine, V_coarse) followed by a spiral conv with no
activation in between, so the two are one linear map: with Y_k = x_coarse @ W_k (the conv's
weights for spiral slot k, applied at the *coarse* level, 4x fewer rows),
    out[v] = sum_k (U @ Y_k)[s(v, k)] = (M @ [Y_0; ...; Y_{L-1}])[v],
    M = S (I_L kron U),   S[v, k * V_fine + s(v, k)] = 1,
so the fine-level neighbourhood tensor (B, V_fine, L, C) is never made.

Only torch eager uses these (training, evaluation: ``use_sparse_products``); the exported
graphs keep the gathers. Same function, different rounding order (tests compare both).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import torch


class SparseProduct(torch.autograd.Function):
    """A @ X for a constant CSR matrix A (R, N) and a dense X (N, K); backward A^T @ G.

    The backward is this same function with the matrices swapped, so it is differentiable
    again (a gradient of a gradient, as in fitting through the decoder)."""

    @staticmethod
    def forward(ctx, dense: torch.Tensor, matrix: torch.Tensor, transposed: torch.Tensor) -> torch.Tensor:
        ctx.matrix, ctx.transposed = matrix, transposed
        return torch.sparse.mm(matrix, dense.contiguous())

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        return SparseProduct.apply(grad, ctx.transposed, ctx.matrix), None, None


def _csr(matrix: sp.spmatrix) -> torch.Tensor:
    m = sp.csr_matrix(matrix, dtype=np.float32, copy=True)  # sum_duplicates works in place
    m.sum_duplicates()
    m.sort_indices()
    return torch.sparse_csr_tensor(torch.from_numpy(m.indptr.astype(np.int64)),
                                   torch.from_numpy(m.indices.astype(np.int64)),
                                   torch.from_numpy(m.data), m.shape)


class SparseMap:
    """A constant sparse (R, N) matrix and its transpose as torch CSR tensors, applied to
    the rows of a dense (N, K) tensor. Plain attributes, not module buffers: they stay out of
    checkpoints and out of DDP's buffer broadcast."""

    def __init__(self, matrix: sp.spmatrix):
        self.shape = matrix.shape
        self.matrix, self.transposed = _csr(matrix), _csr(matrix.T)

    def to(self, device: torch.device | str) -> "SparseMap":
        self.matrix, self.transposed = self.matrix.to(device), self.transposed.to(device)
        return self

    def rows(self, dense: torch.Tensor) -> torch.Tensor:
        if dense.dtype != torch.float32:
            raise TypeError(f"sparse maps are float32, got {dense.dtype}")
        if self.matrix.device != dense.device:
            self.to(dense.device)
        return SparseProduct.apply(dense, self.matrix, self.transposed)


def upsampling_matrix(idx: np.ndarray, weight: np.ndarray, coarse_count: int) -> sp.csr_matrix:
    """U (V_fine, V_coarse): row v holds weight[v, j] at column idx[v, j] (spiral.upsample)."""
    fine, k = idx.shape
    return sp.csr_matrix((np.asarray(weight, np.float64).reshape(-1),
                          (np.repeat(np.arange(fine), k), np.asarray(idx).reshape(-1))),
                         shape=(fine, coarse_count))


def spiral_sum_matrix(spiral: np.ndarray, input_count: int) -> sp.csr_matrix:
    """S (V_out, L * V_in): row v sums slot k's rows s(v, k), slot-major columns k * V_in + s."""
    out, length = spiral.shape
    columns = (np.arange(length)[None, :] * input_count + np.asarray(spiral)).reshape(-1)
    return sp.csr_matrix((np.ones(out * length), (np.repeat(np.arange(out), length), columns)),
                         shape=(out, length * input_count))


def upsampled_spiral_matrix(spiral: np.ndarray, idx: np.ndarray, weight: np.ndarray,
                            coarse_count: int) -> sp.csr_matrix:
    """M = S (I_L kron U) (V_fine, L * V_coarse): up-sampling then the spiral sum, in one."""
    length = spiral.shape[1]
    up = upsampling_matrix(idx, weight, coarse_count)
    return (spiral_sum_matrix(spiral, up.shape[0]) @ sp.block_diag([up] * length, format="csr")).tocsr()


def vertex_major(x: torch.Tensor) -> torch.Tensor:
    """(B, V, C) -> (V, B * C); free when x is already a batch-major view of vertex-major data."""
    b, v, c = x.shape
    return x.permute(1, 0, 2).reshape(v, b * c)


def batch_major(y: torch.Tensor, batch: int) -> torch.Tensor:
    """(V, B * C) -> the (B, V, C) view of it (not copied)."""
    v = y.shape[0]
    return y.reshape(v, batch, -1).permute(1, 0, 2)


def upsample_sparse(x: torch.Tensor, up: SparseMap) -> torch.Tensor:
    """(B, V_coarse, C) -> (B, V_fine, C), the same sum as spiral.upsample."""
    return batch_major(up.rows(vertex_major(x)), x.shape[0])


def upsample_and_convolve(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor,
                          spiral_length: int, fused: SparseMap) -> torch.Tensor:
    """conv(up(x)): (B, V_coarse, C_in) -> (B, V_fine, C_out), for a SpiralConv's Linear
    weight (C_out, L * C_in) and bias, and fused = upsampled_spiral_matrix(...)."""
    b, coarse, c_in = x.shape
    c_out = weight.shape[0]
    w = weight.reshape(c_out, spiral_length, c_in).permute(1, 2, 0)  # (L, C_in, C_out)
    slots = torch.matmul(x.permute(1, 0, 2).reshape(1, coarse * b, c_in), w)  # (L, V_c * B, C_out)
    out = fused.rows(slots.reshape(spiral_length * coarse, b * c_out))  # (V_fine, B * C_out)
    return batch_major(out, b) + bias
