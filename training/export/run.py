"""``python -m training export --sex S --checkpoint runs/S/best.pt --out public/models``.

Writes public/models/<sex>/: decoder.onnx, fit.onnx, skin_encoder.onnx, start_step.onnx, model.json,
topology.json, skeleton.json, rbf.json, head_stitch.json, rig.json, and the data report's measurement definitions and test
vectors (measurements.json, measurement-test-vectors.json);
checks every graph against torch with onnxruntime, and refreshes manifest.json.
"""
from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

from training.data import numerics
from training.data.dataset import DataConfig, TrainingData
from training.data.measurements import LENGTHS, NAMES
from training.data.report import measurement_outputs
from training.export import bundle, bundle_files, decoder_graph, graphs, rig
from training.export.head_stitch import head_stitch_json, head_stitch_system
from training.export.rbf import build_rbf_system
from training.model.codes import training_codes, training_layers
from training.model.edit_directions import EditDirectionConfig, model_edit_directions
from training.model.network import latent_layout, latent_names
from training.model.skin_encoder import SkinEncoderConfig, skin_encoder_for
from training.model.spiral import use_slot_major_layout
from training.model.start_step import StartStepConfig, bundle_start_step
from training.model.train import load_model

DECODER_TOLERANCE_M = 1e-4
GRADIENT_TOLERANCE = 1e-4  # relative to the largest gradient entry
DENSITY_KG_PER_M3 = 1010  # default of the browser's mass estimate (lean/fat tissue mix)


def _float32_digits(values):
    """Numbers (a scalar or an array) with the 9 significant digits that round-trip a float32:
    the browser reads them into Float32Arrays, and the 17 digits of a float64 were a fifth of
    model.json."""
    array = np.asarray(values, dtype=np.float64)
    rounded = [float(f"{v:.9g}") for v in array.ravel()]
    return rounded[0] if array.ndim == 0 else np.reshape(rounded, array.shape).tolist()


def latent_entries(model, codes: np.ndarray) -> list[dict]:
    config = model.config
    names = latent_names(config)
    groups = {}
    for name, part in latent_layout(config):
        for i in range(part.start, part.stop):
            groups[i] = (name, part.start)
    entries = []
    for i, name in enumerate(names):
        part, _ = groups[i]
        measurement = None
        if part in ("lengths", "circumferences"):
            j = NAMES.index(name)
            measurement = {"name": name, "mean_m": float(model.m_mean[j]), "std_m": float(model.m_std[j]),
                           "units": "m", "layer": "wrap" if name in LENGTHS else "skin"}
        entries.append({"index": i, "name": name,
                        "group": "skeleton" if part in ("skeleton", "lengths") else "soft",
                        "kind": "measurement" if measurement else "learned",
                        "mean": _float32_digits(codes[:, i].mean()), "sigma": _float32_digits(codes[:, i].std()),
                        "measurement": measurement})
    return entries


@dataclasses.dataclass(frozen=True)
class ExportConfig:
    """The ``export`` command. measurements: the data report's folder, whose measurement
    definitions and test vectors are copied into the bundle as they are. weights: also write
    the checkpoint without its optimizer state there (``save_weights``)."""

    sex: str = "female"
    checkpoint: Path = Path("training/weights/female.pt")
    out: Path = Path("public/models")
    measurements: Path = Path("training/reports")
    weights: Path | None = None
    rbf_centers: int = 300


def export(config: ExportConfig) -> dict:
    """Writes the bundle of one sex to out/<sex>/ and refreshes the manifest."""
    sex, checkpoint, out, rbf_centers = config.sex, config.checkpoint, config.out, config.rbf_centers
    t0 = time.perf_counter()
    # In the log only: the bundle's bytes depend on the BLAS kernels, so a differing bundle can
    # be traced to them (docs/model-card.md, reproducibility).
    print(f"numeric environment: {json.dumps(numerics.environment())}", file=sys.stderr)
    torch.set_num_threads(max(1, torch.get_num_threads()))
    model, ckpt = load_model(checkpoint)
    data_config = DataConfig(**ckpt["data_config"])
    if data_config.sex != sex:
        raise ValueError(f"{checkpoint} is a {data_config.sex} model, not {sex}")
    data = TrainingData(data_config)  # with the template's bones (built with the data, cached)
    from training.data import body_model

    topology = body_model.topology()
    e_mask = topology.e_vertex_mask
    folder = out / sex
    folder.mkdir(parents=True, exist_ok=True)

    # The browser's graphs sum gathered rows slot-major (same function, faster in onnxruntime).
    use_slot_major_layout(model)

    # Decoder.
    decoder = graphs.BrowserDecoder(model, data.template_skin, data.template_wrap, e_mask).eval()
    codes, skins = training_codes(model, data)
    mean_code = torch.from_numpy(codes.mean(0, keepdims=True).astype(np.float32))
    saved = decoder_graph.export_decoder_graph(decoder, mean_code, folder / "decoder.onnx")
    rng = np.random.default_rng(0)
    probe = (codes[rng.choice(len(codes), 4)] + 0.5 * rng.standard_normal((4, 103)) * codes.std(0)).astype(np.float32)
    decoder_error = 0.0
    e_rows = e_mask.astype(bool)
    with torch.no_grad():
        for z in probe:
            ref = decoder(torch.from_numpy(z[None])).numpy()
            both = decoder_graph.decode_part(folder / "decoder.onnx", z[None], "both")
            skin = decoder_graph.decode_part(folder / "decoder.onnx", z[None], "skin")
            wrap = decoder_graph.decode_part(folder / "decoder.onnx", z[None], "wrap")
            wrap[:, e_rows] += skin[:, e_rows]  # what the page does with the two parts
            for got in (both, np.concatenate([skin, wrap], 1)):
                decoder_error = max(decoder_error, float(np.abs(got - ref).max()))
    if decoder_error > DECODER_TOLERANCE_M:
        raise RuntimeError(f"decoder.onnx differs from torch by {decoder_error} m")

    # Loss and gradient of a skin fit.
    v = data.vertex_count
    loss = graphs.SkinFitLoss(model).eval()
    target = torch.from_numpy(skins[:1].astype(np.float32))
    weights = torch.ones(1, v)
    traced = graphs.loss_and_gradient_module(loss, mean_code, target, weights)
    graphs.export_onnx(traced, (mean_code, target, weights), folder / "fit.onnx",
                       ["z", "target_skin", "weights"], ["loss", "gradient"])
    saved += graphs.narrow_index_constants(folder / "fit.onnx")
    gradient_error = 0.0
    for z in probe:
        zt = torch.from_numpy(z[None]).requires_grad_(True)
        value = loss(zt, target, weights)
        (grad,) = torch.autograd.grad(value.sum(), zt)
        got_loss, got_grad = graphs.onnx_outputs(folder / "fit.onnx", {
            "z": z[None], "target_skin": target.numpy(), "weights": weights.numpy()})
        scale = float(grad.abs().max())
        gradient_error = max(gradient_error, float(np.abs(got_grad - grad.numpy()).max()) / scale,
                             abs(float(got_loss[0]) - float(value)) / float(value))
    if gradient_error > GRADIENT_TOLERANCE:
        raise RuntimeError(f"fit.onnx differs from autograd by {gradient_error} (relative)")

    # Skin encoder, fitted on the training pairs' codes.
    encoder_config = SkinEncoderConfig()
    encoder, encoder_summary = skin_encoder_for(model, skins, codes, encoder_config, training_layers(data))
    encoder = encoder.eval()
    skin_probe = torch.from_numpy(skins[:2].astype(np.float32))
    graphs.export_onnx(encoder, (skin_probe[:1],), folder / "skin_encoder.onnx", ["skin"], ["z"])
    with torch.no_grad():
        ref = encoder(skin_probe[:1]).numpy()
    got = graphs.onnx_outputs(folder / "skin_encoder.onnx", {"skin": skin_probe[:1].numpy()})[0]
    encoder_error = float(np.abs(got - ref).max())

    # The start step after the encoder: the decoder's linearization at the mean code.
    start_config = StartStepConfig()
    start_step = bundle_start_step(model, codes, start_config).eval()
    with torch.no_grad():
        z_probe = encoder(skin_probe[:1])
        decoded_probe = decoder(z_probe)
        ref = start_step(skin_probe[:1], decoded_probe, z_probe).numpy()
    graphs.export_onnx(start_step, (skin_probe[:1], decoded_probe, z_probe), folder / "start_step.onnx",
                       ["skin", "vertices", "z"], ["z_next"])
    got = graphs.onnx_outputs(folder / "start_step.onnx", {
        "skin": skin_probe[:1].numpy(), "vertices": decoded_probe.numpy(), "z": z_probe.numpy()})[0]
    start_step_error = float(np.abs(got - ref).max())

    # Topology, skeleton, RBF warp, head stitching's factor, rig.
    wrap32 = data.template_wrap.astype(np.float32).astype(np.float64)
    rbf = build_rbf_system(wrap32, rbf_centers, candidates=np.flatnonzero(~e_mask))
    with torch.no_grad():
        mean_wrap = decoder(mean_code).numpy()[0, v:].astype(np.float64)
    bones = data.template_bones
    head_stitch = head_stitch_system(topology.faces, e_mask, data.template_skin)
    files = {
        "topology.json": bundle_files.topology_json(topology.faces, e_mask, data.template_skin),
        "skeleton.json": bundle_files.skeleton_json(bones, data.template_bone_faces),
        "rbf.json": bundle_files.rbf_json(rbf, wrap32, mean_wrap, bones),
        "head_stitch.json": head_stitch_json(head_stitch),
        "rig.json": rig_file(sex, data, decoder, codes, skins),
    }
    for name, payload in files.items():
        (folder / name).write_text(json.dumps(payload, separators=(",", ":")) + "\n")
    checks = {"decoder_max_abs_error_m": decoder_error, "fit_max_relative_error": gradient_error,
              "skin_encoder_max_abs_error": encoder_error, "start_step_max_abs_error": start_step_error,
              "int32_index_bytes_saved": saved}
    model_json = {
        "format": "tailorme-bundle", "version": bundle.BUNDLE_VERSION, "sex": sex, "vertex_count": v,
        "units": "meters", "axes": "z up, +x the body's left, -y the front",
        "files": {"decoder": "decoder.onnx", "fit": "fit.onnx", "skin_encoder": "skin_encoder.onnx",
                  "start_step": "start_step.onnx",
                  "topology": "topology.json", "skeleton": "skeleton.json", "rbf": "rbf.json",
                  "head_stitch": "head_stitch.json", "rig": "rig.json", "measurements": "measurements.json", "test_vectors": "measurement-test-vectors.json"},
        "decoder": {"input": "z", "input_shape": [1, 103], "output": "vertices",
                    "output_shape": [1, 2 * v, 3],
                    "layout": "rows 0..V-1 skin, V..2V-1 full wrap (skin triangulation), meters",
                    "part_input": "part", "parts": decoder_graph.PARTS,
                    # The code entries the wrap part reads: an edit that leaves them as they were
                    # leaves the wrap as it was (the page then skips part 2).
                    "wrap_reads": "skeleton group" if model.config.wrap_from_skeleton_only else "all",
                    "parts_layout": "part (int64 scalar) 0: both layers as above; 1: the V skin rows; 2: the V wrap rows, "
                                    "whose region-E rows hold only their offset from the skin (add the skin's E rows)"},
        "fit": {"inputs": {"z": [1, 103], "target_skin": [1, v, 3], "weights": [1, v]},
                "outputs": {"loss": [1], "gradient": [1, 103]},
                "loss": "weighted mean L1 skin distance in meters: sum_v w_v sum_c |x_vc - t_vc| / (3 sum_v w_v)"},
        "skin_encoder": {"input": "skin", "input_shape": [1, v, 3], "output": "z", "output_shape": [1, 103],
                         "config": dataclasses.asdict(encoder_config), "training": encoder_summary},
        # The "about" text below is bundle content: it names the module's earlier path (now
        # training/model/start_step.py), kept so that model.json stays byte for byte the same.
        "start_step": {"inputs": {"skin": [1, v, 3], "vertices": [1, 2 * v, 3], "z": [1, 103]},
                       "outputs": {"z_next": [1, 103]}, "steps": start_config.steps,
                       "about": "after skin_encoder: repeat steps times z = start_step(skin, decoder(z), z), "
                                "a Gauss-Newton step of the learned soft-tissue latents with the decoder linearized at the mean code "
                                "(training/export/start_step.py); then the Adam fit",
                       "config": dataclasses.asdict(start_config)},
        "latents": latent_entries(model, codes), "mean_code": _float32_digits(codes.mean(0)),
        "code_correlation": bundle_files.code_correlation_json(codes),
        "measurement_edit_directions": {
            "about": "per measurement, the code change per unit of its normalized value (value_m - mean_m) / std_m: "
                     "its input moves by that unit and the other six stay, only learned latents of its own layer move, "
                     "its measured value moves by std_m and the body outside its region changes as little as possible "
                     "(training/model/edit_directions.py); a slider change of d meters adds d / std_m times this",
            "config": dataclasses.asdict(EditDirectionConfig()),
            **{name: _float32_digits(row) for name, row in zip(NAMES, model_edit_directions(model, data, codes))}},
        "density_kg_per_m3": DENSITY_KG_PER_M3,
        "training": {"checkpoint_step": int(ckpt["step"]), "parameters": int(ckpt["parameters"]),
                     "data_config": ckpt["data_config"], "model_config": ckpt["model_config"],
                     "train_config": ckpt["train_config"], "loss_config": ckpt["loss_config"],
                     "training_codes": int(len(codes))},
        "checks": checks,
    }
    (folder / "model.json").write_text(json.dumps(model_json, indent=1) + "\n")
    for name, source in measurement_outputs(config.measurements, sex).items():
        (folder / name).write_bytes(source.read_bytes())
    manifest = bundle.update_manifest(out)
    sizes = {k: f["bytes"] for k, f in manifest["files"].items() if k.startswith(f"{sex}/")}
    summary = {"sex": sex, "files": sizes, "bytes": sum(sizes.values()), **checks,
               "seconds": round(time.perf_counter() - t0, 1)}
    print(json.dumps(summary, indent=1), file=sys.stderr)
    if config.weights is not None:
        save_weights(checkpoint, config.weights)
    return summary


def rig_file(sex: str, data: TrainingData, decoder, codes: np.ndarray, skins: np.ndarray, bodies: int = 32) -> dict:
    """rig.json, with how far the joints move between training bodies and their decodings."""
    template = (data.template_skin, data.template_wrap, data.template_bones)
    built = rig.build_rig(sex, *template)
    ids = np.linspace(0, len(codes) - 1, bodies).astype(np.int64)
    with torch.no_grad():
        decoded = decoder(torch.from_numpy(codes[ids].astype(np.float32))).numpy()[:, :data.vertex_count]
    shift = rig.decoded_joint_shift_mm(built.regressor, skins[ids], decoded.astype(np.float64))
    return rig.rig_json(built, *template, decoded_shift=shift)


def save_weights(checkpoint: Path, path: Path) -> Path:
    """The checkpoint without the optimizer state (a third of the bytes): what is committed so
    that a fresh clone can evaluate the model and time it in torch (``bench-decoder``)."""
    ckpt = torch.load(checkpoint, map_location="cpu", weights_only=True)
    ckpt.pop("optimizer", None)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(ckpt, path)
    return path


@dataclasses.dataclass(frozen=True)
class BenchConfig:
    """The ``bench-decoder`` command (weights default: training/weights/<sex>.pt)."""

    sex: str = "female"
    weights: Path | None = None
    threads: int = 2
    runs: int = 50


def bench_decoder(config: BenchConfig) -> dict:
    """decode_torch_ms: p50 of the browser decoder (z -> skin and full wrap) in torch eager,
    one code at a time, as ``npm run bench`` compares it with the browser. Every sum layout
    (vertex-major; slot-major summed by ``sum``; slot-major summed by MatMuls with ones, as
    exported) is timed, interleaved, and the fastest is the baseline, so the browser's graph
    is never compared against a torch run slowed by a layout torch does not like."""
    sex, runs, threads = config.sex, config.runs, config.threads
    weights = config.weights or Path("training/weights") / f"{sex}.pt"
    import platform

    torch.set_num_threads(threads)
    model, ckpt = load_model(weights)
    from training.data import body_model

    e_mask = body_model.topology().e_vertex_mask
    template = ckpt["template_skin"].numpy()
    decoder = graphs.BrowserDecoder(model, template, template, e_mask).eval()  # offsets don't cost
    z = torch.zeros(1, model.config.latent_size)
    layouts = {"vertex_major": (False, False), "slot_major": (True, False), "slot_major_matmul_sums": (True, True)}
    times: dict[str, list[float]] = {layout: [] for layout in layouts}
    with torch.no_grad():
        for i in range(runs + 5):
            z.normal_()
            for layout, (slot_major, by_matmul) in layouts.items():
                use_slot_major_layout(model, slot_major, by_matmul)
                start = time.perf_counter()
                decoder(z)
                if i >= 5:
                    times[layout].append((time.perf_counter() - start) * 1e3)
    p50 = {layout: float(np.percentile(t, 50)) for layout, t in times.items()}
    best = min(p50, key=p50.get)
    result = {"sex": sex, "decode_torch_ms": p50[best],
              "decode_torch_ms_p95": float(np.percentile(times[best], 95)), "layout": best,
              "decode_torch_ms_by_layout": p50, "runs": runs, "threads": threads,
              "torch": torch.__version__, "machine": platform.machine()}
    print(json.dumps(result))
    return result
