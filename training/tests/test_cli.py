"""The command line: each option lands in its command's frozen config, and only the options given."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from training.cli import COMMANDS, config_of, replace_field
from training.data.dataset import DataConfig
from training.model.train import TrainConfig, TrainRunConfig, quick_run
from training.pipeline.build import BuildConfig, shape_command, train_command


def test_an_option_left_out_keeps_the_configs_default():
    _, config = config_of(["train", "--sex", "male"])
    assert config == TrainRunConfig(data=DataConfig(sex="male"))
    _, config = config_of(["build"])
    assert config == BuildConfig()


def test_every_option_names_a_field_of_its_commands_config():
    for command in COMMANDS:
        config = command.base(type("Args", (), {"quick": None})())
        for option in command.options:
            if option.field:
                head = config
                for name in option.field.split("."):
                    head = getattr(head, name)  # raises if the path names no field


def test_build_stage_command_lines_set_what_the_build_config_says():
    build = BuildConfig()
    _, first = config_of(train_command(build, "female")[3:])
    assert first.sex == "female" and first.data.subjects == build.subjects and first.threads == 1
    assert first.train == dataclasses.replace(TrainConfig(), steps=build.steps, consistency_weight=build.consistency_weight,
                                              consistency_from_step=build.consistency_from_step,
                                              lr_decay_from_step=build.lr_decay_from_step)
    assert first.out == build.runs / "female" and first.init is None
    shape = shape_command(build, "male")[3:]
    shape[shape.index("--init") + 1] = "unused.pt"
    shape += ["--subjects", "7"]  # else the subject count is read from the --init checkpoint
    _, second = config_of(shape)
    assert second.model.measurement_blendshapes and second.model.local_arm_length
    assert second.model.blendshape_level == build.blendshape_level
    assert second.train.lr == build.shape_lr and second.train.blendshape_lr_scale == build.blendshape_lr_scale
    assert second.train.consistency_change_m == build.shape_consistency_change_m
    assert second.data.subjects == 7 and second.init == Path("unused.pt")


def test_quick_is_the_base_the_other_options_apply_to():
    _, config = config_of(["train", "--sex", "male", "--quick", "--steps", "3", "--pair-table-gb", "0.5"])
    quick = quick_run()
    assert config.train == dataclasses.replace(quick.train, steps=3)
    assert config.data == dataclasses.replace(quick.data, sex="male", pair_table_bytes=512 * 1024**2)


def test_switches_set_their_value_and_replace_reaches_nested_fields():
    _, config = config_of(["build", "--no-measurement-blendshapes", "--skip-training"])
    assert config.measurement_blendshapes is False and config.skip_training is True
    nested = replace_field(TrainRunConfig(), "loss.barlow_correlation", "raw")
    assert nested.loss.barlow_correlation == "raw" and nested.train == TrainConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        nested.loss.barlow_correlation = "standardized"


def test_export_and_evaluate_fall_back_to_the_committed_weights(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no runs/ here
    _, export = config_of(["export", "--sex", "male", "--out", "bundle"])
    assert export.checkpoint == Path("training/weights/male.pt") and export.out == Path("bundle")
    _, evaluate = config_of(["evaluate", "--sex", "female", "--checkpoint", "x.pt", "--smoke"])
    assert evaluate.checkpoint == Path("x.pt") and evaluate.smoke
