"""The build's training command lines and stage bookkeeping (the build itself runs for ~100
min: not a test)."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from training.evaluation.report import training_stages
from training.pipeline import build
from training.pipeline.build import BuildConfig, final_run, shape_command, train_command


def _value(command: list[str], option: str) -> str:
    return command[command.index(option) + 1]


def test_the_second_stage_fine_tunes_the_first_stages_best_checkpoint_with_blendshapes():
    config = BuildConfig()
    first, second = train_command(config, "female"), shape_command(config, "female")
    assert "--measurement-blendshapes" not in first and "--init" not in first
    assert _value(second, "--init") == str(Path(_value(first, "--out")) / "best.pt")
    assert "--measurement-blendshapes" in second and _value(second, "--steps") == str(config.shape_steps)
    assert _value(second, "--out") == str(final_run(config, "female")) != _value(first, "--out")
    assert _value(second, "--consistency-weight") == _value(first, "--consistency-weight")
    assert _value(second, "--blendshape-level") == "2" and _value(second, "--lr-decay-from-step") == "0"
    assert _value(second, "--consistency-change-m") == "0.045" and "--consistency-change-m" not in first
    assert "--local-arm-length" in second and "--local-arm-length" not in first
    assert "--local-arm-length" not in shape_command(dataclasses.replace(config, local_arm_length=False), "female")
    constant = shape_command(dataclasses.replace(config, shape_lr_decay_from_step=None), "female")
    assert "--lr-decay-from-step" not in constant
    assert shape_command(config, "male", resume=True)[-1] == "--resume"
    # Without the second stage, the first stage's run is the one exported.
    plain = dataclasses.replace(config, measurement_blendshapes=False)
    assert str(final_run(plain, "male")) == _value(train_command(plain, "male"), "--out")


def test_a_fine_tunes_training_counts_its_starting_checkpoint():
    history = lambda *seconds: json.dumps([{"seconds": s} for s in seconds])
    tuned = {"step": 300, "history": history(60, 120),
             "init": {"step": 1900, "history": history(600, 1200, 60, 3000)}}  # resumed once
    assert training_stages(tuned) == [{"steps": 1900, "wall_minutes": 70.0}, {"steps": 300, "wall_minutes": 2.0}]
    assert training_stages({"step": 5, "history": history(30)}) == [{"steps": 5, "wall_minutes": 0.5}]


def test_cache_entries_counts_the_files_of_each_cache(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "layered-x.npz").write_bytes(b"")
    (tmp_path / "hierarchy" / "abc").mkdir(parents=True)
    (tmp_path / "hierarchy" / "abc" / "hierarchy-1.npz").write_bytes(b"")
    assert build.cache_entries(tmp_path) == {"data": 1, "hierarchy": 1, "skin-encoder": 0}
