"""Training loop of the TailorMe autoencoder (Section 4.2): Adam on L = L_R + β L_Q (Eq. 5).

``python -m training train --sex female [--quick] [--resume] [--out DIR] [--device cuda]``
(``TrainRunConfig``; the options map onto it in training/cli.py).
Data-parallel under ``torchrun --nproc_per_node R -m training train ...`` (DDP, gloo): each
rank draws its own quadruplets (seed + rank, and the step: a resumed run draws the same
batches), gradients are averaged, only rank 0 validates and writes. Files in ``out``:
last.pt (every ``checkpoint_every`` steps and at the end), best.pt (lowest validation
loss), log.jsonl (one line per validation). A checkpoint holds the model and optimizer
states, the step and every config dataclass, so the model is rebuilt from it alone
(``load_model``). Validation runs every ``epoch_steps`` steps (our "epoch": the train split
has only n² pairs, a few batches, so a pass over it is no useful unit) on fixed quadruplets.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Protocol

import numpy as np
import torch
import torch.distributed as dist

from training.data.dataset import CACHE_DIR, DataConfig, TrainingData
from training.model.hierarchy import Hierarchy, load_or_build_hierarchy
from training.model.loss import LossConfig, quadruplet_loss
from training.model.network import ModelConfig, TailorMeAutoencoder, parameter_count, use_sparse_products

VALIDATION_SEED = 10_007  # fixed validation quadruplets, the same in every run


@dataclasses.dataclass(frozen=True)
class TrainConfig:
    steps: int = 3000
    quadruplets: int = 16  # per rank: batch 64 samples
    lr: float = 1.7e-4  # paper: 1.71e-4 female, 1.78e-4 male
    checkpoint_every: int = 100
    epoch_steps: int = 100  # steps between validations
    validation_quadruplets: int = 32  # evaluated in chunks of `quadruplets`
    seed: int = 0
    # Measurement consistency (beyond the paper): from ``consistency_from_step`` on, the first
    # ``consistency_samples`` codes of each batch get their 7 measurement inputs moved by
    # independent δ ~ U(±consistency_change_m), are decoded and measured (measure_torch.py),
    # and L_C = mean |m(decoded) - (m + δ)| in mm is added with ``consistency_weight``: the
    # decoder must honour the measurement inputs, which reconstruction alone never asks.
    # The build's second stage moves them wider than the ±3 cm the report measures
    # (pipeline.build.BuildConfig.shape_consistency_change_m), so that ±3 cm is inside the range.
    consistency_weight: float = 0.0
    consistency_from_step: int = 0
    consistency_samples: int = 16
    consistency_change_m: float = 0.03
    # This fraction of those codes are not the batch's own but mixes z_a + α (z_b - z_a),
    # α ~ U(0, 1), of two batch codes (detached): codes between the training bodies, where
    # unseen bodies' codes lie. The training codes' own L_C fell to 3.3 mm while the
    # validation's stayed at 5.8 (a second stage without mixes): the decoder honoured the inputs at
    # the 59 x 59 training codes only. Mixes ask the same of the space between them.
    consistency_mixed_fraction: float = 0.0
    # Learning-rate decay (not in the paper, which keeps lr constant): from this step on, lr
    # falls linearly to final_lr_fraction * lr at the last step; None keeps it constant. A
    # constant lr at batch 64 leaves the validation error jumping by ~0.4 mm between epochs.
    lr_decay_from_step: int | None = None
    final_lr_fraction: float = 0.1
    # Measurement locality (beyond the paper; model/locality.py): from ``locality_from_step``
    # on, the first ``locality_samples`` codes of each batch get one measurement input moved
    # by ±``locality_change_m``, and L_L (mm of change outside its region per cm) is added
    # with ``locality_weight``; ``locality_edge_weight`` weighs its edge-vector part.
    locality_weight: float = 0.0
    locality_from_step: int = 0
    locality_samples: int = 8  # each decoded twice (as is and moved)
    locality_change_m: float = 0.02
    locality_edge_weight: float = 10.0
    # The measurement blendshapes (ModelConfig.measurement_blendshapes) are in meters per
    # normalized unit, not behind a normalization like the network's weights: their lr is
    # this multiple of lr.
    blendshape_lr_scale: float = 1.0


def learning_rate(config: TrainConfig, step: int) -> float:
    """lr of the update that takes the model from `step` to `step + 1` (see TrainConfig)."""
    start = config.lr_decay_from_step
    if start is None or step < start or config.steps <= start:
        return config.lr
    progress = min(1.0, (step - start) / (config.steps - start))
    return config.lr * (1.0 - (1.0 - config.final_lr_fraction) * progress)


class DataSource(Protocol):
    """What training needs of the data (``dataset.TrainingData``; a synthetic one in tests)."""

    x_mean: np.ndarray  # (N, 3) m
    x_std: np.ndarray  # (N, 3) m
    m_mean: np.ndarray  # (7,) m
    m_std: np.ndarray  # (7,) m

    def batch(self, split: str, quadruplets: int, rng: np.random.Generator
              ) -> tuple[np.ndarray, np.ndarray]: ...

    def arm_weight(self) -> np.ndarray:
        """(N,) per row of X, the share of an arm-length edit (read only with
        ``ModelConfig.local_arm_length``)."""
        ...


def hierarchy_for(template_skin: np.ndarray, config: ModelConfig, cache_dir: Path) -> Hierarchy:
    """The anny-topology hierarchy decimated on this template skin (V, 3) m, cached by its hash."""
    from training.data import body_model

    topology = body_model.topology()
    digest = hashlib.sha256(np.ascontiguousarray(template_skin, np.float64).tobytes()).hexdigest()[:16]
    return load_or_build_hierarchy(cache_dir / "hierarchy" / digest, template_skin, topology.faces,
                                   topology.e_vertex_mask, config.levels, config.factor,
                                   config.spiral_length)


def build_model(config: ModelConfig, hierarchy: Hierarchy, data: DataSource) -> TailorMeAutoencoder:
    arm_weight = data.arm_weight() if config.local_arm_length else None
    return TailorMeAutoencoder(config, hierarchy, data.x_mean, data.x_std, data.m_mean, data.m_std, arm_weight)


def load_model(path: str | os.PathLike, cache_dir: Path | None = None,
               hierarchy: Hierarchy | None = None) -> tuple[TailorMeAutoencoder, dict]:
    """The model of a checkpoint (eval mode) and the checkpoint dict."""
    ckpt = torch.load(path, map_location="cpu", weights_only=True)
    config = model_config_from(ckpt["model_config"])
    if hierarchy is None:
        hierarchy = hierarchy_for(ckpt["template_skin"].numpy(), config, cache_dir or CACHE_DIR)
    state = ckpt["model"]
    model = TailorMeAutoencoder(config, hierarchy, state["x_mean"], state["x_std"],
                                state["m_mean"], state["m_std"])
    model.load_state_dict(state)
    return model.eval(), ckpt


def model_config_from(values: dict) -> ModelConfig:
    return ModelConfig(**{**values, "channels": tuple(values["channels"])})


def _world() -> tuple[int, int]:
    """(rank, world size); initializes the gloo process group under torchrun / spawn."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world > 1 and not dist.is_initialized():
        dist.init_process_group("gloo")
    return (dist.get_rank(), dist.get_world_size()) if dist.is_initialized() else (0, 1)


def _save(path: Path, payload: dict) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(payload, tmp)
    os.replace(tmp, path)


def _format_eta(seconds: float) -> str:
    seconds = int(seconds)
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def consistency_loss(model: TailorMeAutoencoder, measurer, z: torch.Tensor, config: TrainConfig,
                     rng: np.random.Generator) -> torch.Tensor:
    """L_C in mm (see TrainConfig): decode codes with moved measurement inputs and measure."""
    from training.model.edit_directions import measurement_entries
    from training.model.network import latent_layout

    k = min(config.consistency_samples, len(z))
    entries = torch.as_tensor(measurement_entries(dict(latent_layout(model.config))))
    delta = torch.from_numpy(rng.uniform(-config.consistency_change_m, config.consistency_change_m,
                                         (k, len(entries))).astype(np.float32)).to(z.device)
    mixed = mixed_codes(z, round(config.consistency_mixed_fraction * k), rng)
    codes = torch.cat([z[:k - len(mixed)], mixed])
    moved = codes.clone()
    moved[:, entries] = moved[:, entries] + delta / model.m_std
    target = codes[:, entries] * model.m_std + model.m_mean + delta  # the codes' own inputs, moved
    return (measurer(model.decode(moved)) - target).abs().mean() * 1e3


def mixed_codes(z: torch.Tensor, count: int, rng: np.random.Generator) -> torch.Tensor:
    """count (detached) codes z_a + α (z_b - z_a) of random pairs of rows of z, α ~ U(0, 1)."""
    a, b = (torch.from_numpy(rng.integers(0, len(z), count)).to(z.device) for _ in range(2))
    alpha = torch.from_numpy(rng.uniform(0.0, 1.0, (count, 1)).astype(np.float32)).to(z.device)
    za, zb = z.detach()[a], z.detach()[b]
    return za + alpha * (zb - za)


def phase_at(config: TrainConfig, step: int) -> str:
    """Which optional terms are on at a step ("base", "consistency", "consistency+locality", ...):
    validation totals are compared (for best.pt) only within one phase."""
    terms = [name for name, weight, start in (("consistency", config.consistency_weight, config.consistency_from_step),
                                              ("locality", config.locality_weight, config.locality_from_step))
             if weight > 0 and step >= start]
    return "+".join(terms) or "base"


def evaluate(model: TailorMeAutoencoder, batches: list[tuple[torch.Tensor, torch.Tensor]],
             model_config: ModelConfig, loss_config: LossConfig, measurer=None,
             train_config: TrainConfig | None = None, locality=None) -> dict[str, float]:
    """Mean loss parts over fixed batches (each a whole number of quadruplets); with a
    measurer, the consistency term too (fixed δ), and with a locality penalty L_L (fixed
    moves), each counted into the total with its weight."""
    totals: dict[str, float] = {}
    rng = np.random.default_rng(VALIDATION_SEED)
    own_codes = (None if train_config is None  # L_C on the validation codes themselves, never mixes
                 else dataclasses.replace(train_config, consistency_mixed_fraction=0.0))
    with torch.no_grad():
        for x, m in batches:
            x_hat, z = model(x, m)
            _, parts = quadruplet_loss(x_hat, x, model.x_std, z, model_config, loss_config)
            if measurer is not None:
                parts["consistency_mm"] = float(consistency_loss(model, measurer, z, own_codes, rng))
                parts["total"] += train_config.consistency_weight * parts["consistency_mm"]
            if locality is not None:
                parts["locality_mm_per_cm"] = float(locality(model, z, rng))
                parts["total"] += train_config.locality_weight * parts["locality_mm_per_cm"]
            for key, value in parts.items():
                totals[key] = totals.get(key, 0.0) + value / len(batches)
    return totals


def train(data: DataSource, hierarchy: Hierarchy, out: Path, model_config: ModelConfig = ModelConfig(),
          train_config: TrainConfig = TrainConfig(), loss_config: LossConfig = LossConfig(),
          resume: bool = False, device: str = "cpu", extra: dict | None = None,
          progress: bool = True, init: Path | None = None) -> TailorMeAutoencoder:
    """Trains (or resumes) and returns the model (unwrapped, on ``device``).

    extra: JSON/tensor-safe entries stored in every checkpoint (data config, template skin).
    init: a checkpoint whose weights the run starts from (a fine-tuning run: its own steps,
    schedule and a fresh optimizer; its path, step and sha256 go into every checkpoint).
    """
    rank, world = _world()
    if world > 1:
        if device == "cuda":  # one GPU per rank
            device = f"cuda:{int(os.environ.get('LOCAL_RANK', rank))}"
            torch.cuda.set_device(device)
    out = Path(out)
    torch.manual_seed(train_config.seed)  # same initial weights on every rank
    model = use_sparse_products(build_model(model_config, hierarchy, data).to(device))
    if init is not None:
        start_from = torch.load(init, map_location=device, weights_only=True)
        initial = model_config_from(start_from["model_config"])
        # A fine-tune may add the (zero) measurement blendshapes to a model trained without,
        # and with them take the arm-length input out of the spiral decoders.
        adds_blendshapes = (model_config.measurement_blendshapes and not initial.measurement_blendshapes
                            and dataclasses.replace(initial, measurement_blendshapes=True,
                                                    blendshape_level=model_config.blendshape_level,
                                                    local_arm_length=model_config.local_arm_length) == model_config)
        if initial != model_config and not adds_blendshapes:
            raise ValueError(f"{init} was trained with {start_from['model_config']}, not {model_config}")
        missing, unexpected = model.load_state_dict(start_from["model"], strict=not adds_blendshapes)
        if unexpected or set(missing) - {"skin_blendshapes", "wrap_blendshapes", "arm_weight"}:
            raise ValueError(f"{init}: unexpected {unexpected}, missing {missing}")
        extra = {**(extra or {}), "init": {"path": str(init), "step": int(start_from["step"]),
                                           "sha256": hashlib.sha256(Path(init).read_bytes()).hexdigest(),
                                           "history": start_from["history"]}}
    blendshapes = [p for name, p in model.named_parameters() if name.endswith("_blendshapes")]
    rest = [p for name, p in model.named_parameters() if not name.endswith("_blendshapes")]
    groups = [{"params": rest, "lr_scale": 1.0}]
    if blendshapes:
        groups.append({"params": blendshapes, "lr_scale": train_config.blendshape_lr_scale})
    optimizer = torch.optim.Adam(groups, lr=train_config.lr)
    step, best, history, best_phase = 0, math.inf, [], "base"
    last = out / "last.pt"
    if resume and last.exists():
        ckpt = torch.load(last, map_location=device, weights_only=True)
        if model_config_from(ckpt["model_config"]) != model_config:
            raise ValueError(f"{last} was trained with {ckpt['model_config']}, not {model_config}")
        model.load_state_dict(ckpt["model"])
        optimizer.load_state_dict(ckpt["optimizer"])
        step, best, history = ckpt["step"], ckpt["best_validation"], json.loads(ckpt["history"])
        best_phase = ckpt.get("best_phase", "base")
    consistent = train_config.consistency_weight > 0
    if consistent and world > 1:
        raise NotImplementedError("the measurement-consistency term is not wired for DDP yet")
    measurer = None
    if consistent:
        from training.model.measure_torch import DifferentiableMeasurements

        measurer = DifferentiableMeasurements(data.definitions, data.vertex_count, data.wrap_vertices)
    locality = None
    if train_config.locality_weight > 0:
        if world > 1:
            raise NotImplementedError("the locality term is not wired for DDP yet")
        from training.model.edit_directions import EditDirectionConfig
        from training.model.locality import LocalityPenalty
        from training.model.network import latent_layout

        locality = LocalityPenalty.for_data(data, dict(latent_layout(model_config)), train_config.locality_samples,
                                   train_config.locality_change_m, EditDirectionConfig().band_m,
                                   train_config.locality_edge_weight)
    net = model
    if world > 1:
        net = torch.nn.parallel.DistributedDataParallel(model, broadcast_buffers=False)
    writer = rank == 0
    if writer:
        out.mkdir(parents=True, exist_ok=True)
    to = lambda a: torch.from_numpy(a).to(device)
    validation: list[tuple[torch.Tensor, torch.Tensor]] = []
    if writer:
        rng = np.random.default_rng(VALIDATION_SEED)
        left = train_config.validation_quadruplets
        while left > 0:
            q = min(left, train_config.quadruplets)
            x, m = data.batch("validation", q, rng)
            validation.append((to(x), to(m)))
            left -= q

    def checkpoint(path: Path) -> None:
        _save(path, {"model": model.state_dict(), "optimizer": optimizer.state_dict(), "step": step,
                     "model_config": dataclasses.asdict(model_config),
                     "train_config": dataclasses.asdict(train_config),
                     "loss_config": dataclasses.asdict(loss_config), "best_validation": best,
                     "history": json.dumps(history), "parameters": parameter_count(model),
                     "best_phase": best_phase,
                     **(extra or {})})

    start, start_step, parts = time.perf_counter(), step, {}
    while step < train_config.steps:
        rng = np.random.default_rng((train_config.seed, rank, step))
        x, m = (to(a) for a in data.batch("train", train_config.quadruplets, rng))
        x_hat, z = net(x, m)
        loss, parts = quadruplet_loss(x_hat, x, model.x_std, z, model_config, loss_config)
        phase = phase_at(train_config, step)
        if "consistency" in phase:
            term = consistency_loss(model, measurer, z, train_config, rng)
            loss = loss + train_config.consistency_weight * term
            parts["consistency_mm"] = float(term.detach())
        if "locality" in phase:
            term = locality(model, z, rng)
            loss = loss + train_config.locality_weight * term
            parts["locality_mm_per_cm"] = float(term.detach())
        parts["total"] = float(loss.detach())
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        for group in optimizer.param_groups:
            group["lr"] = learning_rate(train_config, step) * group.get("lr_scale", 1.0)
        optimizer.step()
        step += 1
        if writer and progress:
            rate = (step - start_step) / (time.perf_counter() - start)
            eta = (train_config.steps - step) / max(rate, 1e-9)
            sys.stderr.write(f"\rstep {step}/{train_config.steps} loss {parts['total']:.4f} "
                             f"rec {parts['reconstruction']:.4f} bt_B {parts['barlow_skeleton']:.2f} "
                             f"bt_S {parts['barlow_soft']:.2f} mae {parts['mae_mm']:.1f}mm "
                             + (f"meas {parts['consistency_mm']:.1f}mm " if "consistency_mm" in parts else "")
                             + (f"loc {parts['locality_mm_per_cm']:.2f}mm/cm " if "locality_mm_per_cm" in parts else "") +
                             f"{rate:.2f} steps/s ETA {_format_eta(eta)}  ")
            sys.stderr.flush()
        done = step == train_config.steps
        if writer and (step % train_config.epoch_steps == 0 or done):
            net.eval()
            scores = evaluate(model, validation, model_config, loss_config,
                              measurer if "consistency" in phase else None, train_config,
                              locality if "locality" in phase else None)
            net.train()
            if phase != best_phase:  # the totals of two phases are not comparable
                best, best_phase = math.inf, phase
            history.append({"step": step, "train": parts, "validation": scores,
                            "seconds": round(time.perf_counter() - start, 1)})
            with open(out / "log.jsonl", "a") as log:
                log.write(json.dumps(history[-1]) + "\n")
            if progress:
                sys.stderr.write(f"\n  validation @ {step}: loss {scores['total']:.4f} "
                                 f"mae {scores['mae_mm']:.2f}mm\n")
            if scores["total"] < best:
                best = scores["total"]
                checkpoint(out / "best.pt")
        if writer and (step % train_config.checkpoint_every == 0 or done):
            checkpoint(last)
    if writer and step == start_step:  # nothing left to train: still leave a checkpoint
        checkpoint(last)
    if world > 1:
        dist.barrier()
    return model


@dataclasses.dataclass(frozen=True)
class TrainRunConfig:
    """The ``train`` command: the data, model, optimization and loss of one run, and its place.

    threads: torch CPU threads per rank (default: the cores divided among the ranks). On a
    machine whose other core is busy, 1 thread is ~2x faster than 2 (see network.py).
    init: start from this checkpoint's weights (a fine-tuning run; see ``train``).
    """

    data: DataConfig = DataConfig()
    model: ModelConfig = ModelConfig()
    train: TrainConfig = TrainConfig()
    loss: LossConfig = LossConfig()
    out: Path | None = None  # default: runs/<sex>
    resume: bool = False  # continue from out/last.pt
    device: str = "cpu"
    threads: int | None = None
    init: Path | None = None

    @property
    def sex(self) -> str:
        return self.data.sex

    @property
    def run_dir(self) -> Path:
        return self.out or Path("runs") / self.sex


def quick_run(config: TrainRunConfig = TrainRunConfig()) -> TrainRunConfig:
    """CI run: 8 subjects, 64 normalization samples, 16 steps of 4 quadruplets, 1 thread.

    Measured on the shared 2-core machine: 2:58 min without a data cache while another job
    held one core (data 119 s, 24 steps at 2 threads 55 s; hence 16 steps at 1 thread now);
    with the data cached, 12.6 s on the same busy machine.
    """
    return dataclasses.replace(
        config, data=dataclasses.replace(config.data, subjects=8, normalization_samples=64),
        train=TrainConfig(steps=16, quadruplets=4, checkpoint_every=8, epoch_steps=8, validation_quadruplets=4),
        threads=1)


def hierarchy_template(data, init: Path | None) -> np.ndarray:
    """The template skin that the mesh hierarchy is decimated on: a fine-tune's is its
    checkpoint's. Quadric decimation is chaotic in the last bits of its input (two templates
    1e-13 m apart, from data built on two machines, gave hierarchies with no level in
    common), and weights only fit the hierarchy they were trained with."""
    if init is None:
        return np.asarray(data.template_skin, np.float64)
    template = torch.load(init, map_location="cpu", weights_only=True)["template_skin"].numpy()
    if np.abs(template - data.template_skin).max() > 1e-6:
        raise ValueError(f"{init} was trained on another template skin than this data's")
    return template


def inherited_subjects(checkpoint: Path) -> int:
    """The subject count of the data a checkpoint was trained on."""
    return int(torch.load(checkpoint, map_location="cpu", weights_only=True)["data_config"]["subjects"])


def run(config: TrainRunConfig) -> TailorMeAutoencoder:
    """The ``train`` command: builds or loads the data of one sex, then ``train``."""
    rank, world = _world()
    if config.threads or world > 1:
        torch.set_num_threads(config.threads or max(1, (os.cpu_count() or 1) // world))
    data_config, model_config, init = config.data, config.model, config.init
    t0 = time.perf_counter()
    if rank == 0:  # rank 0 builds the caches, the others then load them
        data = TrainingData(data_config)
        template = hierarchy_template(data, init)
        hierarchy = hierarchy_for(template, model_config, CACHE_DIR)
    if world > 1:
        dist.barrier()
    if rank != 0:
        data = TrainingData(data_config)
        template = hierarchy_template(data, init)
        hierarchy = hierarchy_for(template, model_config, CACHE_DIR)
    data.pair_table("train")
    if rank == 0:
        print(f"data {data_config} ready in {time.perf_counter() - t0:.1f} s; splits "
              f"{ {k: len(v) for k, v in data.splits.items()} }", file=sys.stderr)
    extra = {"data_config": dataclasses.asdict(data_config),
             "template_skin": torch.from_numpy(template)}  # the hierarchy load_model rebuilds
    out = config.run_dir
    model = train(data, hierarchy, out, model_config, config.train, config.loss, resume=config.resume,
                  device=config.device, extra=extra, init=init)
    if rank == 0:
        print(f"\ntrained {parameter_count(model)} parameters to step {config.train.steps} in "
              f"{time.perf_counter() - t0:.1f} s; checkpoints in {out}", file=sys.stderr)
    if world > 1:
        dist.destroy_process_group()
    return model
