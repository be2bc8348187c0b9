"""``python -m training build``: data, training, evaluation and export for both sexes.

The two sexes train at once, one process and one torch thread each (on the 2-core machine a
second thread per process only waits; see model/network.py), then each is evaluated and
exported. The committed bundle (public/models/), reports (training/reports/model-report-*.json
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
    subjects: int = 100  # per sex: 80 training skeletons x 80 tissues = 6,400 pairs
    steps: int = 1000
    consistency_weight: float = 0.5  # train.TrainConfig: the measurement-consistency phase
    consistency_from_step: int = 600
    threads_per_run: int = 1
    runs: Path = Path("runs")
    reports: Path = Path("training/reports")
    bundle: Path = Path("public/models")
    weights: Path = Path("training/weights")


def _python(*args: str) -> list[str]:
    return [sys.executable, "-m", "training", *args]


def build(config: BuildConfig = BuildConfig(), resume: bool = False) -> dict:
    t0 = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent)}
    trainings = {}
    for sex in SEXES:
        config.runs.mkdir(parents=True, exist_ok=True)
        log = open(config.runs / f"train-{sex}.log", "w")
        command = _python("train", "--sex", sex, "--subjects", str(config.subjects), "--steps", str(config.steps),
                          "--threads", str(config.threads_per_run), "--out", str(config.runs / sex),
                          "--consistency-weight", str(config.consistency_weight),
                          "--consistency-from-step", str(config.consistency_from_step))
        if resume:
            command.append("--resume")
        trainings[sex] = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
        print(f"training {sex}: log in {config.runs / f'train-{sex}.log'}", file=sys.stderr)
    for sex, process in trainings.items():
        if process.wait():
            raise RuntimeError(f"training {sex} failed (exit {process.returncode}); see its log")
    train_seconds = time.perf_counter() - t0
    from training.evaluation.report import evaluate
    from training.export.run import export, save_weights

    summaries = {}
    for sex in SEXES:
        best = config.runs / sex / "best.pt"
        report = evaluate(sex, best, config.reports)
        summaries[sex] = {"export": export(sex, best, config.bundle),
                          "weights": str(save_weights(best, config.weights / f"{sex}.pt")),
                          "ae_mae_mm": report["ae_mae_mm"]}
    from training.export.examples import write_examples

    write_examples(config.bundle.parent / "examples", config.subjects)
    result = {"config": {k: str(v) for k, v in dataclasses.asdict(config).items()},
              "train_wall_minutes": round(train_seconds / 60, 1),
              "build_wall_minutes": round((time.perf_counter() - t0) / 60, 1), "sexes": summaries}
    (config.reports / "build.json").write_text(json.dumps(result, indent=1) + "\n")
    return result
