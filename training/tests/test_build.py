"""The build's training command lines (the build itself runs for ~100 min: not a test)."""
from __future__ import annotations

import dataclasses

from training.build import BuildConfig, train_command


def test_the_build_trains_with_blendshapes_only_when_asked():
    plain = train_command(BuildConfig(), "female")
    assert "--measurement-blendshapes" not in plain and "--resume" not in plain
    shaped = train_command(dataclasses.replace(BuildConfig(), measurement_blendshapes=True, blendshape_lr_scale=4.0),
                           "male", resume=True)
    at = shaped.index("--measurement-blendshapes")
    assert shaped[at + 1:at + 3] == ["--blendshape-lr-scale", "4.0"] and shaped[-1] == "--resume"
    assert shaped[shaped.index("--sex") + 1] == "male"
