"""The committed measurement definitions and test vectors in public/models agree with Python."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from training.data.measurements import NAMES, decode_f32, measure

BUNDLE = pathlib.Path(__file__).resolve().parents[2] / "public" / "models"


@pytest.mark.parametrize("sex", ["female", "male"])
def test_measurement_test_vectors(sex):
    definitions_path = BUNDLE / sex / "measurements.json"
    vectors_path = BUNDLE / sex / "measurement-test-vectors.json"
    if not vectors_path.exists():
        pytest.fail(f"{vectors_path} is missing: run python -m training data-report --sex {sex}, then export")
    definitions = json.loads(definitions_path.read_text())
    vectors = json.loads(vectors_path.read_text())
    assert definitions["names"] == list(NAMES)
    assert len(vectors["cases"]) >= 2
    for case in vectors["cases"]:
        shape = (case["vertex_count"], 3)
        skin = decode_f32(case["skin_f32_base64"], shape).astype(np.float64)
        wrap = decode_f32(case["wrap_f32_base64"], shape).astype(np.float64)
        values = measure(skin, wrap, definitions)
        for name in NAMES:
            assert abs(values[name] - case["expected"][name]) < 1e-9, (case["name"], name)
        # Plausible adult values, meters.
        assert 0.3 < values["arm_length"] < 0.9 and 0.5 < values["leg_length"] < 1.2
        assert 0.5 < values["waist_circumference"] < 1.8


def test_manifest_matches_files():
    import hashlib

    manifest = json.loads((BUNDLE / "manifest.json").read_text())
    for entry in manifest["files"].values():
        data = (BUNDLE / entry["path"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == entry["sha256"]
        assert len(data) == entry["bytes"]


@pytest.mark.parametrize("sex", ["female", "male"])
def test_differentiable_measurements_match_the_test_vectors(sex):
    """The torch evaluator of the consistency term (model/measure_torch.py) gives the same
    numbers as measure() on the shared vectors, and a gradient that moves them."""
    import torch

    from training.data import body_model
    from training.model.measure_torch import DifferentiableMeasurements

    definitions = json.loads((BUNDLE / sex / "measurements.json").read_text())
    vectors = json.loads((BUNDLE / sex / "measurement-test-vectors.json").read_text())
    e_mask = body_model.topology().e_vertex_mask
    wrap_vertices = np.flatnonzero(~e_mask)
    measurer = DifferentiableMeasurements(definitions, len(e_mask), wrap_vertices)
    for case in vectors["cases"]:
        shape = (case["vertex_count"], 3)
        skin = decode_f32(case["skin_f32_base64"], shape).astype(np.float64)
        wrap = decode_f32(case["wrap_f32_base64"], shape).astype(np.float64)
        x = torch.tensor(np.concatenate([skin, wrap[wrap_vertices]])[None], requires_grad=True)
        values = measurer(x)
        expected = np.array([case["expected"][name] for name in NAMES])
        np.testing.assert_allclose(values.detach().numpy()[0], expected, atol=1e-9)
        values[0, NAMES.index("waist_circumference")].backward()
        assert torch.isfinite(x.grad).all() and x.grad.abs().sum() > 0
