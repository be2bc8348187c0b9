"""Shared test vectors of the fit loop: the same objectives fitted by this package's mirror of
the browser's loop (bundle_fit.fit_loop) and by the browser's (src/fit/fitLoop.ts, checked in
tests/unit/fit-loop-vectors.test.ts), so the two cannot drift apart.

`python -m training.benchmark.loop_vectors` writes tests/vectors/fit-loop.json;
training/tests/test_fit_benchmark.py checks that the file is what the loop gives now."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from training.benchmark.bundle_fit import FitSettings, fit_loop

PATH = Path(__file__).resolve().parents[2] / "tests" / "vectors" / "fit-loop.json"


def _quadratic(center: list[float], curvature: float):
    c = np.asarray(center, np.float64)

    def objective(u: np.ndarray):
        d = u.astype(np.float64) - c
        return float(curvature * (d * d).sum()), 2 * curvature * d
    return objective


def _scripted(losses: list[float]):
    calls = [0]

    def objective(u: np.ndarray):
        loss = losses[min(calls[0], len(losses) - 1)]
        calls[0] += 1
        return loss, np.ones(len(u))
    return objective


CASES = (
    {"name": "steep quadratic from a close start", "objective": {"kind": "quadratic", "curvature": 40.0,
     "center": [0.3, -0.2, 0.05, 0.0, 0.1, -0.4]}, "start": [0.0] * 6, "settings": {}},
    {"name": "quadratic at a constant step with the paper's stop", "objective": {"kind": "quadratic", "curvature": 1.0,
     "center": [2.0, -1.0, 0.5]}, "start": [0.0] * 3,
     "settings": {"falling_step": False, "min_relative_improvement": 0.0015, "max_steps": 100}},
    {"name": "scripted rises and falls", "objective": {"kind": "scripted", "losses": [1.0, 2.0, 0.5, 0.45, 0.6, 0.44, 0.43]},
     "start": [0.1, 0.2, 0.3], "settings": {"max_steps": 7}},
    {"name": "a quadratic whose minimum lies outside the bound", "objective": {"kind": "quadratic", "curvature": 1.0,
     "center": [2.0, -0.3, 0.1]}, "start": [0.0] * 3, "settings": {"bound": 0.5}},
    {"name": "only rises", "objective": {"kind": "scripted", "losses": [1.0, 2.0]}, "start": [0.5, 0.5],
     "settings": {}},
)


def run_case(case: dict) -> dict:
    settings = dataclasses.replace(FitSettings(), **case["settings"])
    spec = case["objective"]
    objective = _quadratic(spec["center"], spec["curvature"]) if spec["kind"] == "quadratic" else _scripted(spec["losses"])
    result = fit_loop(np.asarray(case["start"], np.float32), objective, settings)
    return {**case, "settings": {**dataclasses.asdict(settings), **case["settings"]},
            "expected": {"losses": result.losses, "code": result.code.astype(float).tolist(), "loss": result.loss,
                         "steps": result.steps, "stop_reason": result.stop_reason, "step_halvings": result.step_halvings}}


def vectors() -> dict:
    return {"about": "the fit loop's shared test vectors (training/benchmark/loop_vectors.py)",
            "cases": [run_case(case) for case in CASES]}


if __name__ == "__main__":
    PATH.parent.mkdir(parents=True, exist_ok=True)
    PATH.write_text(json.dumps(vectors(), indent=1) + "\n")
    print(f"wrote {PATH}")
