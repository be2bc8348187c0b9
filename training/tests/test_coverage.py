"""The population's coverage report, from real anny skins (small N)."""
from __future__ import annotations

import json

import numpy as np

from training.data import body_model, coverage
from training.data.config import PopulationConfig
from training.data.population import body_mass_index, sample_population


def test_the_coverage_counts_the_tails_of_the_skins_it_is_given(tmp_path):
    config = PopulationConfig(sex="male", subjects=6, seed=2)
    skins = body_model.rest_skins(*sample_population(config).subjects())
    result = coverage.write_population_coverage(config, skins, tmp_path)
    written = json.loads((tmp_path / "population-male.json").read_text())
    assert written["population_coverage"] == result["population_coverage"]
    assert (tmp_path / "population-coverage-male.png").stat().st_size > 0
    bmi = body_mass_index(skins) * coverage.BUNDLE_DENSITY_KG_PER_M3 / 980.0
    cover = result["population_coverage"]
    assert cover["subjects"] == 6
    assert cover["bmi"]["min"] == round(float(bmi.min()), 2) and cover["bmi"]["max"] == round(float(bmi.max()), 2)
    assert cover["bmi"]["below_17_5"] == int((bmi < 17.5).sum()) and cover["bmi"]["above_40"] == int((bmi > 40).sum())
    assert 14 <= cover["age_years"]["min"] <= cover["age_years"]["max"] <= 80
    # Heavier skins (the tissue stretched) move the tail counts with them.
    heavier = coverage.coverage(coverage.subject_measures(skins * 1.3, np.full(6, 40.0)))
    assert heavier["bmi"]["max"] > cover["bmi"]["max"]
