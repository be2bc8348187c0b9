"""``python -m training build``: data, training, evaluation and export for both sexes.

The two sexes train at once, one process and one torch thread each (on the 2-core machine a
second thread per process only waits; see model/network.py), in two stages: the autoencoder,
then a short fine-tune that adds the measurement blendshapes (``BuildConfig``). Then each is
evaluated and exported. The committed bundle (public/models/), reports (training/reports/model-report-*.json
and figures) and weights (training/weights/<sex>.pt) come from this command; its wall time
goes to training/reports/build.json.
"""
from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import time
from pathlib import Path

SEXES = ("female", "male")


@dataclasses.dataclass(frozen=True)
class BuildConfig:
    subjects: int = 100  # per sex: 59 training skeletons x 59 tissues = 3,481 pairs (8:1:1 of pairs)
    # 3,000 steps fit the 120-minute build because the decoder's up-sampling and spiral sums
    # run as sparse products (model/sparse_maps.py) and each encoder conv only at its kept
    # vertices: with both sexes side by side the build made 3.9 steps/s over the first 400
    # steps and 2.0 over all 3,000 with the consistency phase (0.52 and 0.39 with gathers).
    steps: int = 3000
    consistency_weight: float = 0.5  # model.train.TrainConfig: the measurement-consistency phase
    consistency_from_step: int = 600
    lr_decay_from_step: int = 2000  # model.train.TrainConfig: lr falls linearly to 10 % by the last step
    barlow_correlation: str = "standardized"  # model.loss.LossConfig ("raw": Eq. 4 as printed)
    # Second stage: the full-resolution linear path from the measurement inputs
    # (model.network.ModelConfig.measurement_blendshapes) added at zero to the first stage's
    # best checkpoint and fine-tuned with the consistency term on (runs/<sex>-shaped/); its
    # best checkpoint is the one evaluated and exported. False: the first stage's.
    measurement_blendshapes: bool = True
    shape_steps: int = 500  # the tapes' error still fell at 300 steps
    shape_lr: float = 5e-5  # a fresh Adam
    # The blendshapes' fields on hierarchy level 2 (~830 skin vertices), at 12 x lr, and lr
    # falling linearly from the first step to 10 % by the last. On 150 validation codes the
    # tapes' error at ±3 cm fell 5.77 / 7.10 -> 5.10 / 6.07 mm against level 1, 4 x and a
    # constant lr, at ae 3.80 / 3.67 -> 3.84 / 3.70 mm (docs/notes/model.md).
    blendshape_level: int = 2
    shape_lr_decay_from_step: int | None = 0
    blendshape_lr_scale: float = 12.0
    # L_C's moves of the measurement inputs in the second stage, δ ~ U(±this) m: wider than the
    # ±3 cm that `evaluate` asks for, so that ±3 cm lies inside the trained range rather than
    # at its edge. Test-split measurement error 5.63 / 5.94 -> 4.85 / 4.73 mm against ±3 cm,
    # validation reconstruction unchanged (docs/notes/model.md).
    shape_consistency_change_m: float = 0.045
    # The second stage takes the arm-length input out of the spiral decoders and lets it act
    # through its blendshape on the arm alone (model.network.ModelConfig.local_arm_length).
    local_arm_length: bool = True
    threads_per_run: int = 1
    # resume: continue the trainings from runs/<sex>/last.pt; skip_training: only evaluate and
    # export the trained runs (e.g. after a resumed training).
    resume: bool = False
    skip_training: bool = False
    runs: Path = Path("runs")
    reports: Path = Path("training/reports")
    bundle: Path = Path("public/models")
    weights: Path = Path("training/weights")


def _python(*args: str) -> list[str]:
    return [sys.executable, "-m", "training", *args]


def _run_parallel(commands: dict[str, list[str]], logs: Path, env: dict) -> None:
    processes = {}
    for name, command in commands.items():
        log = open(logs / f"{name}.log", "w")
        processes[name] = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
        print(f"{name}: log in {logs / f'{name}.log'}", file=sys.stderr)
    for name, process in processes.items():
        if process.wait():
            raise RuntimeError(f"{name} failed (exit {process.returncode}); see its log")


def _minutes(checkpoint: Path) -> float:
    """Training wall minutes recorded in a checkpoint (both stages, each summed over resumed runs)."""
    import torch

    from training.evaluation.report import training_stages

    stages = training_stages(torch.load(checkpoint, map_location="cpu", weights_only=True))
    return round(sum(stage["wall_minutes"] for stage in stages), 1)


def train_command(config: BuildConfig, sex: str, resume: bool = False) -> list[str]:
    """The first stage's ``train`` command line of one sex."""
    return _python("train", "--sex", sex, "--subjects", str(config.subjects), "--steps", str(config.steps),
                   "--threads", str(config.threads_per_run), "--out", str(config.runs / sex),
                   "--consistency-weight", str(config.consistency_weight),
                   "--consistency-from-step", str(config.consistency_from_step),
                   "--lr-decay-from-step", str(config.lr_decay_from_step),
                   "--barlow-correlation", config.barlow_correlation, *(["--resume"] if resume else []))


def shape_command(config: BuildConfig, sex: str, resume: bool = False) -> list[str]:
    """The second stage's ``train`` command line: the measurement blendshapes' fine-tune."""
    return _python("train", "--sex", sex, "--init", str(config.runs / sex / "best.pt"),
                   "--steps", str(config.shape_steps), "--lr", str(config.shape_lr),
                   "--consistency-weight", str(config.consistency_weight), "--consistency-from-step", "0",
                   "--threads", str(config.threads_per_run), "--out", str(final_run(config, sex)),
                   "--measurement-blendshapes", "--blendshape-lr-scale", str(config.blendshape_lr_scale),
                   "--blendshape-level", str(config.blendshape_level),
                   "--consistency-change-m", str(config.shape_consistency_change_m),
                   *(["--local-arm-length"] if config.local_arm_length else []),
                   *([] if config.shape_lr_decay_from_step is None
                     else ["--lr-decay-from-step", str(config.shape_lr_decay_from_step)]),
                   "--barlow-correlation", config.barlow_correlation, *(["--resume"] if resume else []))


def final_run(config: BuildConfig, sex: str) -> Path:
    """The run whose best checkpoint is evaluated and exported."""
    return config.runs / (f"{sex}-shaped" if config.measurement_blendshapes else sex)


def cache_entries(cache_dir: Path) -> dict[str, int]:
    """Files in each cache a build reads (layered data, hierarchy, skin encoder): a build that
    found them all empty made everything itself, the one whose wall time answers for a fresh machine."""
    return {name: sum(1 for p in (cache_dir / name).rglob("*") if p.is_file()) if (cache_dir / name).is_dir() else 0
            for name in ("data", "hierarchy", "skin-encoder")}


def _write_coverage(config: BuildConfig) -> None:
    """The population every stage trained on, from the layered data the training cached."""
    import numpy as np

    from training.data.coverage import write_population_coverage
    from training.data.dataset import DataConfig, TrainingData

    for sex in SEXES:
        data = DataConfig(sex=sex, subjects=config.subjects)
        with np.load(TrainingData.cache_path(data)) as arrays:
            write_population_coverage(data.population(), arrays["skins"], config.reports)


def build(config: BuildConfig = BuildConfig()) -> dict:
    """Every stage of both sexes; its record goes to training/reports/build.json."""
    resume, train = config.resume, not config.skip_training
    from training.data import numerics
    from training.data.dataset import CACHE_DIR

    # In the log only (each export prints its own too): the BLAS kernels decide the bundle's last bits.
    print(f"numeric environment: {json.dumps(numerics.environment())}", file=sys.stderr)
    caches_at_start = cache_entries(CACHE_DIR)
    t0 = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    config.runs.mkdir(parents=True, exist_ok=True)
    if train:
        _run_parallel({f"train-{sex}": train_command(config, sex, resume) for sex in SEXES}, config.runs, env)
        if config.measurement_blendshapes:
            _run_parallel({f"shape-{sex}": shape_command(config, sex, resume) for sex in SEXES}, config.runs, env)
    train_seconds = time.perf_counter() - t0
    _write_coverage(config)
    # Evaluation and export of each sex in one process per sex, both at once.
    chains = {f"finish-{sex}": ["bash", "-c", " && ".join(" ".join(c) for c in (
        _python("evaluate", "--sex", sex, "--checkpoint", str(final_run(config, sex) / "best.pt"), "--out", str(config.reports)),
        _python("export", "--sex", sex, "--checkpoint", str(final_run(config, sex) / "best.pt"), "--out", str(config.bundle),
                "--weights", str(config.weights / f"{sex}.pt"))))] for sex in SEXES}
    # One torch thread per process here too: two processes of two threads on two cores ran the
    # skin encoder's refinement at half speed.
    _run_parallel(chains, config.runs, {**env, "OMP_NUM_THREADS": str(config.threads_per_run)})
    from training.export.examples import write_examples

    write_examples(config.bundle.parent / "examples", config.subjects)
    result = {"config": {k: str(v) for k, v in dataclasses.asdict(config).items()},
              "train_wall_minutes_this_run": round(train_seconds / 60, 1) if train else 0.0,
              "train_wall_minutes_per_sex": {sex: _minutes(final_run(config, sex) / "best.pt") for sex in SEXES},
              "evaluate_export_wall_minutes": round((time.perf_counter() - t0 - train_seconds) / 60, 1),
              "wall_minutes": round((time.perf_counter() - t0) / 60, 1),
              "cache_dir": str(CACHE_DIR), "cache_entries_at_start": caches_at_start,
              "reports": {sex: json.loads((config.reports / f"model-report-{sex}.json").read_text())["ae_mae_mm"]
                          for sex in SEXES}}
    (config.reports / "build.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1), file=sys.stderr)
    return result
