"""The TailorMe autoencoder (Section 4.1, Fig. 7): SpiralNet++ encoder/decoder per component.

A sample X (B, Vs + Vw, 3), meters, is the skin (Vs rows) then the wrap outside E (Vw rows).
Each component has its own stack of ``len(channels)`` blocks SpiralConv + ELU + downsample;
the coarsest features of both are flattened, concatenated and mapped by one dense layer to
the 96 learned latents z96 = [48 skeleton (B) | 48 soft tissue (S)]. The 7 normalized
measurements are appended by skip connection (Fig. 8), giving the 103-entry code in the
order ``LATENT_LAYOUT``. The decoder mirrors the encoder: dense 103 -> coarsest level of both
components, then per level upsample + SpiralConv + ELU (no activation on the last conv).

Inputs are normalized per vertex coordinate, (X - mean) / std, with mean and std kept as
buffers (``x_mean``, ``x_std``; also ``m_mean``, ``m_std`` for the measurements), so export
can fold them into the graph; ``encode`` takes and ``decode`` returns meters.

Channel widths, measured (torch 2.15 CPU, batch 64 = 16 quadruplets, one Adam step =
forward + backward + update incl. the loss, median of 3 after a warm-up; 13,348 skin +
3,764 wrap vertices). The 2-core machine was shared with a data job: "quiet" = that job
mostly idle (load ~1.3), "busy" = it held one core at 100 %:

==================  ==========  ===================  ==================  ==================
channels            parameters  quiet, 2 threads     busy, 2 threads     busy, 1 thread
==================  ==========  ===================  ==================  ==================
(4, 16, 32, 64)     965,734     1.24 s               -                   -
(8, 16, 32, 64) *   968,486     1.59 s (fwd 0.73 s)  4.0-4.5 s           1.80 s
(16, 32, 32, 64)    1,001,702   2.36 s               -                   -
(8, 16, 16, 64)     922,342     -                    4.08 s              -
(8, 16, 32, 128)    1,912,742   -                    4.33 s              -
==================  ==========  ===================  ==================  ==================

On a busy machine every parallel op waits for the second thread to be scheduled (a 16x48
matmul takes 16 ms instead of 8 us), so use one thread there (``--threads 1``). The default
(8, 16, 32, 64) (*) keeps 8 channels at the finest level (4 would save 20 % but leaves the last
decoder conv only 36 inputs per vertex); the coarse width barely costs time, it sets the
dense layers (~90 % of the parameters).

The finest level dominates (13 k vertices x 64 samples): its encoder conv gathers only the
3 input coordinates (gather-first) and needs no input gradient; its decoder conv maps
channels[0] -> 3 linear-first; so channels[0] sets most of the cost.

Beyond the table above (measured with full convs and gathers): each encoder conv is evaluated only at
the vertices its level's down-sampling keeps (same function, a quarter of the rows), and in
torch eager the decoder's up-sampling + conv run as sparse products (``use_sparse_products``,
sparse_maps.py). One Adam step of the default, 1 thread, batch 64, with the consistency term:
1.75 s -> 1.39 s (kept vertices) -> 0.31 s (and sparse products), same idle machine.
"""
from __future__ import annotations

import contextlib
import dataclasses
from typing import Iterator

import numpy as np
import torch
from torch import nn

from training.data.measurements import CIRCUMFERENCES, LENGTHS
from training.model.hierarchy import ComponentHierarchy, Hierarchy
from training.model.sparse_maps import SparseMap, upsample_and_convolve, upsampled_spiral_matrix, upsampling_matrix
from training.model.spiral import Pool, SpiralConv

COMPONENTS = ("skin", "wrap")


@dataclasses.dataclass(frozen=True)
class ModelConfig:
    """Architecture; saved in every checkpoint, the model is rebuilt from it."""

    # Encoder output channels per level (finest first); the decoder mirrors them. Small at
    # the finest level, where the 13 k-vertex tensors make the cost (see the table above).
    channels: tuple[int, ...] = (8, 16, 32, 64)
    skeleton_latents: int = 48  # paper: 48 skeleton parameters
    soft_latents: int = 48  # paper: 48 soft-tissue parameters
    spiral_length: int = 9  # SpiralNet++: vertex + 1-ring + part of the 2-ring
    factor: int = 4  # vertex reduction per level (COMA / SpiralNet++)
    # The wrap decoder reads only the skeleton part of the code ([B | lengths]): in the data
    # the skeleton layer depends on the skeletal parameters alone, so the model is built to
    # agree, and a soft-tissue edit can never move a bone (beyond the paper, whose decoder
    # reads all 103 entries and learns this only approximately).
    wrap_from_skeleton_only: bool = True
    # A full-resolution linear path from the 7 measurement inputs to the vertices, added to
    # the decoder's output (beyond the paper): X += reshape(m_normalized @ W). The spiral
    # decoder starts from ~52 coarse skin vertices, where the waist, abdomen and hip bands
    # share vertices, so a tape could only move with its neighbours; W gives each input its
    # own per-vertex direction. Lengths reach skin and wrap, circumferences the skin only
    # (the wrap keeps depending on the skeleton alone). Zero at initialization, so turning it
    # on for a fine-tune starts from the same function. They live on hierarchy level
    # ``blendshape_level`` (1: ~3.3 k skin vertices, a few cm apart) and reach the full mesh by
    # the decoder's own barycentric upsampling, so they stay smooth: per-vertex directions
    # at level 0 pick up the sign noise of the L1 gradient.
    measurement_blendshapes: bool = False
    blendshape_level: int = 1
    # The arm-length input acts only through its blendshapes, each vertex's share weighted by
    # its skinning weight on the arm's bones (``arm_weight``); the spiral decoders do not read
    # it (beyond the paper). So an arm edit moves the arm and the shoulder's blend into it and
    # nothing else, by construction: in the data the arm length comes with the body's overall
    # size, and a decoder that reads it learns to move the legs and the trunk's tissue with
    # it (docs/notes/model.md, "Locality"). Needs ``measurement_blendshapes``.
    local_arm_length: bool = False

    @property
    def levels(self) -> int:
        return len(self.channels)

    @property
    def learned_latents(self) -> int:
        return self.skeleton_latents + self.soft_latents

    @property
    def latent_size(self) -> int:
        return self.learned_latents + len(LENGTHS) + len(CIRCUMFERENCES)


def latent_layout(config: ModelConfig) -> tuple[tuple[str, slice], ...]:
    """(name, slice into z103) in code order: [B | lengths | S | circumferences]."""
    b, s, nl, nc = config.skeleton_latents, config.soft_latents, len(LENGTHS), len(CIRCUMFERENCES)
    return (("skeleton", slice(0, b)), ("lengths", slice(b, b + nl)),
            ("soft", slice(b + nl, b + nl + s)), ("circumferences", slice(b + nl + s, b + nl + s + nc)))


LATENT_LAYOUT = latent_layout(ModelConfig())  # default: 0:48 B, 48:51 lengths, 51:99 S, 99:103 circ.


def latent_names(config: ModelConfig) -> list[str]:
    """Names of the z103 entries in order (the bundle's latent names)."""
    return ([f"skeleton_{i:02d}" for i in range(config.skeleton_latents)] + list(LENGTHS)
            + [f"soft_{i:02d}" for i in range(config.soft_latents)] + list(CIRCUMFERENCES))


class _Component(nn.Module):
    """Spiral convolutions and pools of one component (skin or wrap)."""

    def __init__(self, comp: ComponentHierarchy, channels: tuple[int, ...]):
        super().__init__()
        if comp.levels != len(channels):
            raise ValueError(f"hierarchy has {comp.levels} levels, config {len(channels)}")
        widths = (3,) + tuple(channels)
        self.pools = nn.ModuleList(Pool(k, i, w) for k, i, w in zip(comp.keep, comp.up_idx, comp.up_weight))
        # Each encoder conv is evaluated only at the vertices its level's down-sampling keeps.
        self.enc = nn.ModuleList(SpiralConv(widths[l], widths[l + 1], comp.spirals[l], comp.keep[l])
                                 for l in range(len(channels)))
        self.dec = nn.ModuleList(SpiralConv(widths[l + 1], widths[l], comp.spirals[l])
                                 for l in range(len(channels)))
        self.coarse_vertices = comp.vertex_counts[-1]
        self.coarse_channels = channels[-1]
        self.fused_decoder: list[SparseMap] | None = None  # see use_sparse_products

    def use_sparse_products(self, enabled: bool = True) -> None:
        """Up-sampling and each decoder level's up-sampling + conv as sparse matrices
        (sparse_maps.py): faster in torch eager, not exportable to ONNX."""
        if enabled and self.fused_decoder is not None:
            return  # already on: the maps depend only on the fixed hierarchy
        if not enabled:
            self.fused_decoder = None
            for pool in self.pools:
                pool.sparse_up = None
            return
        self.fused_decoder = []
        for pool, conv in zip(self.pools, self.dec):
            idx, weight = pool.idx.cpu().numpy(), pool.weight.cpu().numpy()
            coarse = pool.keep.numel()
            pool.sparse_up = SparseMap(upsampling_matrix(idx, weight, coarse))
            self.fused_decoder.append(SparseMap(upsampled_spiral_matrix(conv.spiral.cpu().numpy(), idx, weight, coarse)))

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        """(B, V0, 3) normalized -> (B, V_L * C_L) flattened coarsest features."""
        for conv in self.enc:  # conv then down-sampling, in one gather
            x = nn.functional.elu(conv(x))
        return x.flatten(1)

    def decode(self, h: torch.Tensor) -> torch.Tensor:
        """(B, V_L * C_L) -> (B, V0, 3) normalized."""
        x = h.reshape(h.shape[0], self.coarse_vertices, self.coarse_channels)
        for level in reversed(range(len(self.dec))):
            conv = self.dec[level]
            if self.fused_decoder is not None and x.dtype == torch.float32:
                x = upsample_and_convolve(x, conv.layer.weight, conv.layer.bias, conv.spiral_length,
                                          self.fused_decoder[level])
            else:
                x = conv(self.pools[level].up(x))
            if level:
                x = nn.functional.elu(x)
        return x


class TailorMeAutoencoder(nn.Module):
    """encode (B, N, 3) m -> (B, 96); decode (B, 103) -> (B, N, 3) m; N = Vs + Vw."""

    def __init__(self, config: ModelConfig, hierarchy: Hierarchy, x_mean: np.ndarray,
                 x_std: np.ndarray, m_mean: np.ndarray, m_std: np.ndarray,
                 arm_weight: np.ndarray | None = None):
        """arm_weight: (N,) in [0, 1] per row of X, the share of an arm-length edit each row
        takes (``local_arm_length``); None when the weights come with a checkpoint's state
        (until it is loaded they are NaN, so a model that never got them cannot pass for one
        that did)."""
        super().__init__()
        if config.local_arm_length and not config.measurement_blendshapes:
            raise ValueError("local_arm_length needs measurement_blendshapes")
        self.config = config
        self.skin = _Component(hierarchy.skin, config.channels)
        self.wrap = _Component(hierarchy.wrap, config.channels)
        self.split = hierarchy.skin.vertex_counts[0]
        vertices = self.split + hierarchy.wrap.vertex_counts[0]
        flat = [c.coarse_vertices * c.coarse_channels for c in (self.skin, self.wrap)]
        self.flat_sizes = flat
        self.to_latent = nn.Linear(sum(flat), config.learned_latents)
        self.skeleton_code = config.skeleton_latents + len(LENGTHS)  # [B | lengths] prefix
        wrap_inputs = self.skeleton_code if config.wrap_from_skeleton_only else config.latent_size
        self.skin_from_latent = nn.Linear(config.latent_size, flat[0])
        self.wrap_from_latent = nn.Linear(wrap_inputs, flat[1])
        if config.measurement_blendshapes:
            level = config.blendshape_level
            self.skin_blendshapes = nn.Parameter(torch.zeros(len(LENGTHS) + len(CIRCUMFERENCES),
                                                             hierarchy.skin.vertex_counts[level], 3))
            self.wrap_blendshapes = nn.Parameter(torch.zeros(len(LENGTHS), hierarchy.wrap.vertex_counts[level], 3))
        as_f32 = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32).clone()
        for name, value, shape in (("x_mean", x_mean, (vertices, 3)), ("x_std", x_std, (vertices, 3)),
                                   ("m_mean", m_mean, (7,)), ("m_std", m_std, (7,))):
            tensor = as_f32(value)
            if tuple(tensor.shape) != shape:
                raise ValueError(f"{name} has shape {tuple(tensor.shape)}, expected {shape}")
            self.register_buffer(name, tensor)
        if config.local_arm_length:
            arm = as_f32(np.full(vertices, np.nan) if arm_weight is None else arm_weight)
            if tuple(arm.shape) != (vertices,):
                raise ValueError(f"arm_weight has shape {tuple(arm.shape)}, expected ({vertices},)")
            self.register_buffer("arm_weight", arm)
            arm_entry = config.skeleton_latents + LENGTHS.index("arm_length")
            reads = torch.ones(config.latent_size)
            reads[arm_entry] = 0.0
            self.register_buffer("spiral_reads", reads, persistent=False)  # the decoders' view of z103

    @property
    def vertex_count(self) -> int:
        return self.x_mean.shape[0]

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.x_mean) / self.x_std

    def normalize_measurements(self, m: torch.Tensor) -> torch.Tensor:
        """(B, 7) meters, order measurements.NAMES -> normalized."""
        return (m - self.m_mean) / self.m_std

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        """X (B, N, 3) meters -> z96 (B, 96) = [skeleton | soft tissue] learned latents."""
        if x.dim() != 3 or x.shape[1:] != (self.vertex_count, 3):
            raise ValueError(f"expected (B, {self.vertex_count}, 3), got {tuple(x.shape)}")
        xn = self.normalize(x)
        h = torch.cat([self.skin.encode(xn[:, :self.split]), self.wrap.encode(xn[:, self.split:])], 1)
        return self.to_latent(h)

    def assemble(self, z96: torch.Tensor, measurements_normalized: torch.Tensor) -> torch.Tensor:
        """z103 (B, 103) in ``LATENT_LAYOUT`` order from z96 (B, 96) and measurements (B, 7)."""
        b, nl = self.config.skeleton_latents, len(LENGTHS)
        m = measurements_normalized.to(z96.dtype)
        return torch.cat([z96[:, :b], m[:, :nl], z96[:, b:], m[:, nl:]], 1)

    def decode(self, z103: torch.Tensor) -> torch.Tensor:
        """z103 (B, 103) -> X (B, N, 3) meters."""
        return torch.cat([self.decode_skin(z103), self.decode_wrap(z103)], 1)

    def decode_skin(self, z103: torch.Tensor) -> torch.Tensor:
        """z103 (B, 103) -> the skin rows of X (B, Vs, 3) m, without computing the wrap."""
        h = self.skin_from_latent(self._spiral_input(z103))
        x = self.skin.decode(h) * self.x_std[:self.split] + self.x_mean[:self.split]
        if self.config.measurement_blendshapes:
            b, nl, s = self.config.skeleton_latents, len(LENGTHS), self.config.soft_latents
            measurements = torch.cat([z103[:, b:b + nl], z103[:, b + nl + s:]], 1)
            shapes = self._local_arm(self._full_resolution(self.skin, self.skin_blendshapes), slice(0, self.split))
            x = x + _blend(measurements, shapes)
        return x

    def decode_wrap(self, z103: torch.Tensor) -> torch.Tensor:
        """z103 (B, 103) -> the wrap rows of X (B, Vw, 3) m (from the skeleton code only, by default)."""
        z = self._spiral_input(z103)
        wrap_h = self.wrap_from_latent(z[:, :self.skeleton_code] if self.config.wrap_from_skeleton_only else z)
        x = self.wrap.decode(wrap_h) * self.x_std[self.split:] + self.x_mean[self.split:]
        if self.config.measurement_blendshapes:
            lengths = z103[:, self.config.skeleton_latents:self.skeleton_code]
            shapes = self._local_arm(self._full_resolution(self.wrap, self.wrap_blendshapes), slice(self.split, None))
            x = x + _blend(lengths, shapes)
        return x

    def _spiral_input(self, z103: torch.Tensor) -> torch.Tensor:
        """What the spiral decoders read of z103: all of it, or all but the arm-length entry."""
        return z103 * self.spiral_reads if self.config.local_arm_length else z103

    def _local_arm(self, shapes: torch.Tensor, rows: slice) -> torch.Tensor:
        """(K, V, 3) full-resolution blendshapes (lengths first) with the arm length's field
        weighted by ``arm_weight`` on these rows of X."""
        if not self.config.local_arm_length:
            return shapes
        arm = LENGTHS.index("arm_length")
        weighted = shapes[arm] * self.arm_weight[rows, None]
        return torch.cat([shapes[:arm], weighted.unsqueeze(0), shapes[arm + 1:]], 0)

    def _full_resolution(self, component: "_Component", shapes: torch.Tensor) -> torch.Tensor:
        """(K, V_level, 3) blendshapes -> (K, V_0, 3) through the component's upsampling."""
        for level in reversed(range(self.config.blendshape_level)):
            shapes = component.pools[level].up(shapes)
        return shapes

    def forward(self, x: torch.Tensor, measurements_normalized: torch.Tensor
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """(X_hat (B, N, 3) m, z103 (B, 103)) for X (B, N, 3) m and measurements (B, 7) normalized."""
        z = self.assemble(self.encode(x), measurements_normalized)
        return self.decode(z), z


def use_sparse_products(model: TailorMeAutoencoder, enabled: bool = True) -> TailorMeAutoencoder:
    """Switches the model's decoders to the sparse-matrix products of sparse_maps.py (same
    function; a training step 1.39 -> 0.31 s here); off again before an ONNX export."""
    for component in (model.skin, model.wrap):
        component.use_sparse_products(enabled)
    return model


def uses_sparse_products(model: TailorMeAutoencoder) -> bool:
    return model.skin.fused_decoder is not None


@contextlib.contextmanager
def sparse_products(model: TailorMeAutoencoder, enabled: bool = True) -> Iterator[TailorMeAutoencoder]:
    """``use_sparse_products(model, enabled)`` for a block, then the model's setting before it.
    Off where torch.func transforms the decoder (their vmap and jvp need gathers)."""
    before = uses_sparse_products(model)
    use_sparse_products(model, enabled)
    try:
        yield model
    finally:
        use_sparse_products(model, before)


def _blend(weights: torch.Tensor, shapes: torch.Tensor) -> torch.Tensor:
    """(B, K) weights of (K, V, 3) blendshapes -> (B, V, 3): einsum "bi,ivc->bvc" written as
    one matmul, which exports as a MatMul (onnxruntime's Einsum is slower)."""
    k, v, c = shapes.shape
    return torch.matmul(weights, shapes.reshape(k, v * c)).reshape(weights.shape[0], v, c)


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
