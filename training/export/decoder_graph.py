"""decoder.onnx: the browser decoder as one graph whose `part` input picks the layers decoded.

    (z (1, 103), part int64 scalar) -> vertices (1, rows, 3) m
    part 0: rows = 2V, the skin then the full wrap (``graphs.BrowserDecoder``, to the bit);
    part 1: rows = V, the skin alone;
    part 2: rows = V, the wrap alone, whose region-E rows hold only their offset from the skin
            (the caller adds the skin's E rows, as part 0 does inside the graph).

The skin decoder and the wrap decoder share no weights and no activations (the wrap reads the
skeleton code alone), so the page decodes parts 1 and 2 in two workers at once, and skips
part 2 when an edit leaves the skeleton code as it was. onnxruntime runs every node of a
graph whatever outputs are fetched, so the parts are the branches of ``If`` nodes, of which
only the taken one runs. onnxruntime-web cannot feed an input that has a default value
(an initializer listed as input), so `part` is a plain input that every caller feeds.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import onnx
import torch
from onnx import TensorProto, helper, numpy_helper
from torch import nn

from training.export import graphs
from training.model.network import TailorMeAutoencoder

PARTS = {"both": 0, "skin": 1, "wrap": 2}


class SkinRows(nn.Module):
    """z (1, 103) -> the skin rows (1, V, 3) m."""

    def __init__(self, model: TailorMeAutoencoder):
        super().__init__()
        self.model = model

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return self.model.decode_skin(z)


class WrapRows(nn.Module):
    """z (1, 103) -> the full wrap (1, V, 3) m, except that region E's rows hold only the
    template's wrap-minus-skin offset (``graphs.BrowserDecoder`` adds the skin there)."""

    def __init__(self, decoder: graphs.BrowserDecoder):
        super().__init__()
        self.decoder = decoder

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        d = self.decoder
        wrap_outside = d.model.decode_wrap(z)
        offsets = d.e_offset.unsqueeze(0).expand(z.shape[0], -1, -1)
        return torch.cat([wrap_outside, offsets], 1).index_select(1, d.wrap_order)


def e_row_mask(decoder: graphs.BrowserDecoder) -> np.ndarray:
    """(1, V, 1) float32: 1 on region E's rows, where the wrap is the skin plus the offset."""
    mask = np.zeros((1, decoder.vertex_count, 1), np.float32)
    mask[0, decoder.e_ids.numpy()] = 1
    return mask


def _exported_graph(module: nn.Module, z: torch.Tensor, prefix: str, output: str,
                    folder: Path) -> tuple[onnx.GraphProto, int]:
    """One part exported alone (``graphs.export_onnx``, narrowed indices) as an If branch: no
    inputs (z comes from the outer graph), every other name prefixed so the branches never
    clash, and its one output renamed ``output``; also the index bytes the narrowing saved."""
    path = graphs.export_onnx(module.eval(), (z,), folder / f"{prefix}.onnx", ["z"], ["rows"])
    saved = graphs.narrow_index_constants(path)
    graph = onnx.load(str(path)).graph
    rename = lambda name: name if name in ("", "z") else (output if name == "rows" else f"{prefix}/{name}")
    for node in graph.node:
        node.name = f"{prefix}/{node.name}"
        node.input[:] = [rename(n) for n in node.input]
        node.output[:] = [rename(n) for n in node.output]
    for tensor in graph.initializer:
        tensor.name = rename(tensor.name)
    for info in list(graph.value_info):
        info.name = rename(info.name)
    (out_info,) = graph.output
    out_info.name = output
    return helper.make_graph(list(graph.node), prefix, [], [out_info], list(graph.initializer),
                             value_info=list(graph.value_info)), saved


def _hoist_initializers(branches: list[onnx.GraphProto]) -> list[onnx.TensorProto]:
    """Moves the branches' initializers to the outer graph (branches read outer names), one
    copy per distinct tensor: both parts slice the same normalization tables (x_mean, x_std),
    which the file would otherwise hold twice."""
    by_content: dict[bytes, str] = {}
    hoisted: list[onnx.TensorProto] = []
    for graph in branches:
        renamed: dict[str, str] = {}
        for tensor in graph.initializer:
            anonymous = onnx.TensorProto()
            anonymous.CopyFrom(tensor)
            anonymous.name = ""
            key = anonymous.SerializeToString()
            if key in by_content:
                renamed[tensor.name] = by_content[key]
            else:
                by_content[key] = tensor.name
                hoisted.append(tensor)
        del graph.initializer[:]
        for node in graph.node:
            node.input[:] = [renamed.get(n, n) for n in node.input]
    return hoisted


def _empty_rows(name: str) -> onnx.GraphProto:
    """An If branch that gives (1, 0, 3): the part not asked for."""
    empty = numpy_helper.from_array(np.zeros((1, 0, 3), np.float32), f"{name}/empty")
    node = helper.make_node("Constant", [], [name], value=empty, name=f"{name}/none")
    return helper.make_graph([node], f"{name}_none", [], [helper.make_tensor_value_info(name, TensorProto.FLOAT, [1, 0, 3])])


def export_decoder_graph(decoder: graphs.BrowserDecoder, z: torch.Tensor, path: Path) -> int:
    """Writes decoder.onnx (see the module docstring) for `decoder` traced at code `z` (1, 103);
    returns the bytes that narrower index constants saved."""
    value_info = helper.make_tensor_value_info
    with tempfile.TemporaryDirectory() as tmp:
        skin_graph, skin_saved = _exported_graph(SkinRows(decoder.model), z, "skin", "skin_rows", Path(tmp))
        wrap_graph, wrap_saved = _exported_graph(WrapRows(decoder), z, "wrap", "wrap_rows", Path(tmp))
    shared = _hoist_initializers([skin_graph, wrap_graph])
    both = helper.make_graph(
        [helper.make_node("Mul", ["skin", "e_rows"], ["skin_at_e"]),
         helper.make_node("Add", ["wrap", "skin_at_e"], ["full_wrap"]),
         helper.make_node("Concat", ["skin", "full_wrap"], ["both_rows"], axis=1)],
        "both", [], [value_info("both_rows", TensorProto.FLOAT, [1, None, 3])])
    either = helper.make_graph([helper.make_node("Concat", ["skin", "wrap"], ["part_rows"], axis=1)],
                               "one_part", [], [value_info("part_rows", TensorProto.FLOAT, [1, None, 3])])
    scalar = lambda name, value: numpy_helper.from_array(np.array(value, np.int64), name)
    nodes = [
        helper.make_node("Equal", ["part", "part_wrap"], ["wrap_only"]),
        helper.make_node("Not", ["wrap_only"], ["skin_wanted"]),
        helper.make_node("Equal", ["part", "part_skin"], ["skin_only"]),
        helper.make_node("Not", ["skin_only"], ["wrap_wanted"]),
        helper.make_node("Equal", ["part", "part_both"], ["both_wanted"]),
        helper.make_node("If", ["skin_wanted"], ["skin"], then_branch=skin_graph, else_branch=_empty_rows("no_skin")),
        helper.make_node("If", ["wrap_wanted"], ["wrap"], then_branch=wrap_graph, else_branch=_empty_rows("no_wrap")),
        helper.make_node("If", ["both_wanted"], ["vertices"], then_branch=both, else_branch=either),
    ]
    graph = helper.make_graph(
        nodes, "tailorme_decoder",
        [value_info("z", TensorProto.FLOAT, list(z.shape)), value_info("part", TensorProto.INT64, [])],
        [value_info("vertices", TensorProto.FLOAT, [1, None, 3])],
        [scalar("part_both", PARTS["both"]), scalar("part_skin", PARTS["skin"]), scalar("part_wrap", PARTS["wrap"]),
         numpy_helper.from_array(e_row_mask(decoder), "e_rows"), *shared])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", graphs.OPSET)],
                              producer_name="tailorme", ir_version=10)
    onnx.checker.check_model(model, full_check=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(model, str(path))
    return skin_saved + wrap_saved


def decode_part(path: Path, z: np.ndarray, part: str) -> np.ndarray:
    """Runs decoder.onnx with onnxruntime for one part (a check, and the Python callers' way in)."""
    return graphs.onnx_outputs(path, {"z": z, "part": np.array(PARTS[part], np.int64)})[0]
