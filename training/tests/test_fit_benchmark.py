"""The fit benchmark's parts: the browser's fit loop and placement in numpy, the clinic scan,
the shifted population."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from training.benchmark.bundle_fit import FitSettings, align_to_skin, fit_loop, guess_unit, kabsch
from training.benchmark.clinic_scan import ClinicScanConfig, clinic_scan, obj_text

BUNDLE = Path(__file__).resolve().parents[2] / "public" / "models" / "female"
EXAMPLE = Path(__file__).resolve().parents[2] / "public" / "examples" / "female-a.obj"


def quadratic(center: np.ndarray, curvature: float = 1.0):
    def objective(u: np.ndarray):
        d = u.astype(np.float64) - center
        return float(curvature * (d * d).sum()), (2 * curvature * d).astype(np.float32)
    return objective


def test_backtracking_takes_a_shorter_step_where_the_first_overshoots():
    # Steep and close: Adam's first (sign-like) step of 0.075 in each of 100 latents overshoots.
    center = np.full(100, 0.01)
    result = fit_loop(np.zeros(100, np.float32), quadratic(center, 50.0), FitSettings())
    assert result.step_halvings >= 1
    assert result.loss < result.losses[0] * 0.05
    assert result.stop_reason in ("converged", "max-steps", "step-size")


def test_a_loss_that_only_rises_stops_after_the_last_halving():
    def objective(u: np.ndarray):
        return (1.0 if not u.any() else 2.0), np.ones_like(u)
    settings = FitSettings(max_step_halvings=6)
    result = fit_loop(np.zeros(4, np.float32), objective, settings)
    assert result.stop_reason == "step-size"
    assert result.step_halvings == 6
    assert result.steps == 1 + 6 + 1  # the start, one evaluation per halving, the last rise
    assert result.loss == 1.0 and not result.code.any()


def test_a_start_that_is_not_finite_is_a_divergence():
    result = fit_loop(np.zeros(3, np.float32), lambda u: (float("nan"), np.zeros_like(u)), FitSettings())
    assert result.stop_reason == "diverged" and result.steps == 1


def test_the_step_limit_counts_evaluations():
    result = fit_loop(np.zeros(3, np.float32), quadratic(np.full(3, 100.0)), FitSettings(max_steps=7))
    assert result.steps == 7 and result.stop_reason == "max-steps"


def test_kabsch_recovers_a_turn_and_the_soles_go_to_the_reference_soles():
    rng = np.random.default_rng(1)
    reference = rng.normal(size=(200, 3))
    angle = np.radians(137.0)
    turn = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    moved = reference @ turn.T + [3.0, -2.0, 0.5]
    transform = kabsch(moved, reference)
    np.testing.assert_allclose(transform.apply(moved), reference, atol=1e-5)
    aligned, _ = align_to_skin(moved.astype(np.float32), reference)
    low = reference[:, 2] < reference[:, 2].min() + 0.01
    assert abs(aligned[low, 2].mean() - reference[low, 2].mean()) < 1e-4


@pytest.mark.parametrize("unit, scale", [("m", 1.0), ("cm", 100.0), ("mm", 1000.0)])
def test_units_are_read_from_a_persons_height(unit, scale):
    points = np.zeros((3, 3))
    points[:, 2] = [0.0, 0.9, 1.7]
    assert guess_unit(points * scale)[0] == unit


def test_a_clinic_scan_is_the_body_turned_moved_scaled_and_noisy():
    rng = np.random.default_rng(3)
    skin = rng.normal(size=(500, 3)) * [0.2, 0.1, 0.5]
    scan = clinic_scan(skin, rng, ClinicScanConfig(noise_mm=(1.0, 1.0), units=("mm",)))
    back = kabsch(scan.points / 1000.0, skin).apply(scan.points / 1000.0)
    residual = np.abs(back - skin).mean() * 1000
    assert 0.6 < residual < 1.0  # E|N(0, 1 mm)| = 0.8 mm
    text = obj_text(scan.points, scan.unit)
    parsed = np.array([[float(x) for x in line.split()[1:]] for line in text.splitlines()])
    np.testing.assert_allclose(parsed, scan.points, atol=0.006)


def _read_obj(path: Path) -> np.ndarray:
    return np.array([[float(x) for x in line.split()[1:4]] for line in path.read_text().splitlines()
                     if line.startswith("v ")], np.float32)


def test_the_bundle_fit_is_the_same_wherever_and_in_whatever_unit_the_scan_comes():
    from training.benchmark.bundle_fit import BundleModel, fit_scan, import_scan

    model = BundleModel(BUNDLE)
    scan = _read_obj(EXAMPLE)
    angle = np.radians(75.0)
    turn = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    elsewhere = ((scan @ turn.T + [1.0, 2.0, -0.3]) * 1000.0).astype(np.float32)
    first = import_scan(scan, model)
    second = import_scan(elsewhere, model)
    assert second.unit == "mm" and not second.mirrored
    np.testing.assert_allclose(first.skin, second.skin, atol=2e-5)
    fit = fit_scan(model, first.skin, FitSettings())
    assert fit.mae_mm < fit.start_mae_mm
    # A held-out subject of the training population fits within a few mm (this one, 1.87 m tall
    # and BMI 13.9, at 3.1 mm after eight re-placements; 4.4 mm after one).
    assert fit.mae_mm < 4.0
    mirrored = import_scan(scan * np.array([-1, 1, 1], np.float32), model)
    assert mirrored.mirrored


def test_the_shifted_population_reaches_the_ends_of_its_ranges():
    from training.benchmark.shifted_population import ShiftedPopulationConfig, draw_shifted_bodies, mesh_bmi, stature
    from training.data import body_model

    config = ShiftedPopulationConfig(sex="male", bodies=8, seed=5, candidates=8, refine_spreads=(0.2,))
    bodies = draw_shifted_bodies(config)
    assert ((bodies.age_years >= 14) & (bodies.age_years <= 80)).all()
    skins = body_model.rest_skins(bodies.phenotypes, bodies.local_changes)
    heights = stature(skins)
    assert np.abs(heights - bodies.target_stature_m).max() < 0.08
    bmi = mesh_bmi(skins, config.density_kg_per_m3)
    assert (np.abs(bmi - bodies.target_bmi) < 8).mean() >= 0.75
    again = draw_shifted_bodies(config)
    np.testing.assert_array_equal(again.local_changes, bodies.local_changes)


def test_the_shared_fit_loop_vectors_are_what_the_loop_gives():
    import json

    from training.benchmark.loop_vectors import PATH, vectors

    committed = json.loads(PATH.read_text())
    fresh = vectors()
    assert [c["name"] for c in committed["cases"]] == [c["name"] for c in fresh["cases"]], \
        "run python -m training.benchmark.loop_vectors"
    for old, new in zip(committed["cases"], fresh["cases"]):
        assert old["settings"] == new["settings"] and old["expected"]["steps"] == new["expected"]["steps"]
        assert old["expected"]["stop_reason"] == new["expected"]["stop_reason"]
        np.testing.assert_allclose(old["expected"]["code"], new["expected"]["code"], atol=1e-7)
