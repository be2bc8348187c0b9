"""The torch modules that become the bundle's ONNX graphs, and their export.

``BrowserDecoder``: z (1, 103) -> vertices (1, 2V, 3) m: the skin, then the *full* wrap in
the skin's triangulation. The network decodes the wrap outside region E only; inside E the
wrap follows the skin at the template's offset (the skull, hand and foot bones sit under skin
that the model reproduces closely), so the browser gets one mesh per layer.

``SkinFitLoss``: (z, target skin, per-vertex weights) -> (loss, ∂loss/∂z) for Adam in the
browser (Section 6.1). The loss is the weighted mean L1 distance of the decoded skin to the
target, in meters: Σ_v w_v Σ_c |x̂_vc - t_vc| / (3 Σ_v w_v). The gradient graph is traced
with ``make_fx`` (autograd run once under tracing, giving a plain forward graph of the
backward ops) and exported with the dynamo exporter, since ``torch.func`` inside
``torch.export`` fails on torch 2.15.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import onnxscript.optimizer
import onnxscript.rewriter.onnx_fusions
import torch
from torch import nn

from training.model.loss import skin_l1
from training.model.network import TailorMeAutoencoder

OPSET = 18


class BrowserDecoder(nn.Module):
    def __init__(self, model: TailorMeAutoencoder, template_skin: np.ndarray,
                 template_wrap: np.ndarray, e_mask: np.ndarray):
        super().__init__()
        self.model = model
        v = len(template_skin)
        e_ids = np.flatnonzero(e_mask)
        outside = np.flatnonzero(~e_mask)
        # Rows of cat([decoded wrap outside E (W), skin[E] + offset (|E|)]) per full-wrap vertex.
        order = np.empty(v, np.int64)
        order[outside] = np.arange(len(outside))
        order[e_ids] = len(outside) + np.arange(len(e_ids))
        self.register_buffer("e_ids", torch.as_tensor(e_ids, dtype=torch.int64))
        self.register_buffer("wrap_order", torch.as_tensor(order))
        offset = np.asarray(template_wrap, np.float64)[e_ids] - np.asarray(template_skin, np.float64)[e_ids]
        self.register_buffer("e_offset", torch.as_tensor(offset, dtype=torch.float32))
        self.vertex_count = v

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        x = self.model.decode(z)
        skin, wrap_outside = x[:, :self.vertex_count], x[:, self.vertex_count:]
        wrap_e = skin.index_select(1, self.e_ids) + self.e_offset
        wrap = torch.cat([wrap_outside, wrap_e], 1).index_select(1, self.wrap_order)
        return torch.cat([skin, wrap], 1)


class SkinFitLoss(nn.Module):
    """(z (1, 103), target (1, V, 3), weights (1, V)) -> skin L1 loss (1,) m."""

    def __init__(self, model: TailorMeAutoencoder):
        super().__init__()
        self.model = model
        self.split = model.split

    def forward(self, z: torch.Tensor, target: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
        return skin_l1(self.model.decode_skin(z), target, weights)  # the wrap is not in the graph


def loss_and_gradient_module(loss: SkinFitLoss, z: torch.Tensor, target: torch.Tensor,
                             weights: torch.Tensor) -> torch.fx.GraphModule:
    """A graph module (z, target, weights) -> (loss, ∂loss/∂z) traced with make_fx."""
    from torch.fx.experimental.proxy_tensor import make_fx

    for p in loss.parameters():
        p.requires_grad_(False)

    def loss_and_gradient(z, target, weights):
        z = z.detach().requires_grad_(True)
        value = loss(z, target, weights)
        (gradient,) = torch.autograd.grad(value.sum(), z)
        return value, gradient

    return make_fx(loss_and_gradient)(z, target, weights)


def export_onnx(module: nn.Module, args: tuple[torch.Tensor, ...], path: Path,
                input_names: list[str], output_names: list[str]) -> Path:
    """One self-contained ONNX file (static shapes, opset 18) via the dynamo exporter."""
    path.parent.mkdir(parents=True, exist_ok=True)
    module.eval()
    program = torch.onnx.export(module, args, dynamo=True, external_data=False, opset_version=OPSET,
                                input_names=input_names, output_names=output_names,
                                optimize=False, verbose=False)
    # The exporter's own optimization, except that an Expand of a constant stays an Expand:
    # folded here it would be stored expanded (the pools' channel-wide weights, 0.8 MB);
    # onnxruntime folds it at load time instead (graphOptimizationLevel 'all').
    onnxscript.optimizer.optimize_ir(program.model, should_fold=_keep_expand)
    onnxscript.rewriter.onnx_fusions.fuse(program.model)
    # The exporter's per-node debug records (stack traces, fx nodes) are a fifth of a graph's
    # non-weight bytes and name the checkout's path, so the file would depend on where it was
    # built; the browser never reads them.
    for node in program.model.graph.all_nodes():
        node.metadata_props.clear()
    program.save(str(path), external_data=False)
    return path


def _keep_expand(node) -> bool | None:
    """Constant-folding rule for ``export_onnx``: never fold Expand, default for the rest."""
    return False if node.op_type == "Expand" else None


def onnx_outputs(path: Path, feeds: dict[str, np.ndarray]) -> list[np.ndarray]:
    """Runs an exported graph with onnxruntime (CPU, one thread, as a check)."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.log_severity_level = 3
    session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
    return session.run(None, feeds)


def narrow_index_constants(path: Path) -> int:
    """Stores the large int64 index constants narrower (half the decoder's bytes are spirals and
    pools; the fit graph's gradient adds the same indices for ScatterND): as int16 where every
    value fits (the skin has 13,348 vertices), else as int32. Gather takes int32 indices, so
    an int32 constant that only Gather nodes read is changed in place; every other one is
    stored narrow and widened by a Cast at the top of the graph (to int32 for Gather, to int64
    for ScatterND, which takes nothing else), which onnxruntime folds into a constant when the
    session loads, so a run costs the same. Returns the bytes saved."""
    import onnx
    from onnx import helper, numpy_helper

    model = onnx.load(str(path))
    consumers: dict[str, list[tuple[str, int]]] = {}
    for node in model.graph.node:
        for slot, name in enumerate(node.input):
            consumers.setdefault(name, []).append((node.op_type, slot))
    reshaped = {node.input[0]: node.output[0] for node in model.graph.node if node.op_type == "Reshape"}

    def only_indices(name: str) -> bool:
        """Read only as Gather indices, directly or through a Reshape (dtype-preserving)."""
        uses = consumers.get(name, [])
        return bool(uses) and all(use == ("Gather", 1) or (use == ("Reshape", 0) and
                                                           only_indices(reshaped[name]))
                                  for use in uses)

    saved = 0
    casts = []
    for i, tensor in enumerate(model.graph.initializer):
        if tensor.data_type != onnx.TensorProto.INT64:
            continue
        values = numpy_helper.to_array(tensor)
        if values.size < 64 or values.max(initial=0) >= 2**31 or values.min(initial=0) < -2**31:
            continue
        name = tensor.name  # `tensor` is the graph's entry: CopyFrom renames it
        gather_only = only_indices(name)
        storage = np.int16 if values.max(initial=0) < 2**15 and values.min(initial=0) >= -2**15 else np.int32
        if storage is np.int32 and gather_only:
            narrow = numpy_helper.from_array(values.astype(np.int32), name)
        else:
            narrow = numpy_helper.from_array(values.astype(storage), f"{name}_{np.dtype(storage).name}")
            casts.append(helper.make_node("Cast", [narrow.name], [name], name=f"{name}_widen",
                                          to=onnx.TensorProto.INT32 if gather_only else onnx.TensorProto.INT64))
        saved += len(tensor.raw_data) - len(narrow.raw_data)
        model.graph.initializer[i].CopyFrom(narrow)
        while gather_only and name:  # the declared types of it and its reshaped copies follow
            for info in model.graph.value_info:
                if info.name == name:
                    info.type.tensor_type.elem_type = onnx.TensorProto.INT32
            name = reshaped.get(name)
    for cast in reversed(casts):
        model.graph.node.insert(0, cast)
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return saved
