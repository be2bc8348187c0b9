"""What ages, statures and BMIs a population covers: its subjects (each skeleton with its own
soft tissue, as the layered data holds them: lifted over the wrap where thinner than anny
allows, tissue stretched where heavier), BMI measured on the mesh at the bundle's density
(mass over stature squared).

The bodies the app must serve lie in the tails (eating-disorder patients below BMI 17.5,
bariatric patients above 40, adolescents, older adults), so the counts there are reported
beside the ranges."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from training.data import population as population_module
from training.data.config import PopulationConfig

# model.json's density_kg_per_m3: the BMI the app shows.
BUNDLE_DENSITY_KG_PER_M3 = 1010.0


def _percentiles(values: np.ndarray) -> dict[str, float]:
    return {f"p{q}": round(float(np.percentile(values, q)), 3) for q in (1, 5, 25, 50, 75, 95, 99)}


def subject_measures(skins: np.ndarray, ages_years: np.ndarray,
                     density: float = BUNDLE_DENSITY_KG_PER_M3) -> dict[str, np.ndarray]:
    """BMI, stature and age (N,) of subjects' skins (N, V, 3) m."""
    stature = skins[..., 2].max(1) - skins[..., 2].min(1)
    bmi = population_module.body_mass_index(skins) * density / 980.0
    return {"bmi": bmi, "stature_m": stature, "age_years": ages_years}


def coverage(measures: dict[str, np.ndarray], density: float = BUNDLE_DENSITY_KG_PER_M3) -> dict:
    bmi, stature, age = measures["bmi"], measures["stature_m"], measures["age_years"]
    return {
        "bmi": {"min": round(float(bmi.min()), 2), "max": round(float(bmi.max()), 2),
                "below_17_5": int((bmi < 17.5).sum()), "above_40": int((bmi > 40).sum()), **_percentiles(bmi)},
        "age_years": {"min": round(float(age.min()), 1), "max": round(float(age.max()), 1), **_percentiles(age)},
        "stature_m": {"min": round(float(stature.min()), 3), "max": round(float(stature.max()), 3),
                      **_percentiles(stature)},
        "subjects": int(len(bmi)), "bmi_density_kg_m3": density,
    }


def histograms(measures: dict[str, np.ndarray], title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for ax, (key, label, colour) in zip(axes, (
            ("bmi", f"BMI (kg/m²) at {BUNDLE_DENSITY_KG_PER_M3:.0f} kg/m³", "#b5805a"),
            ("stature_m", "stature (m)", "#5a7fb5"), ("age_years", "age (years, anny's morphological age)", "#6a9f6a"))):
        ax.hist(measures[key], bins=16, color=colour)
        ax.set_xlabel(label)
        ax.set_ylabel("subjects")
    for x in (17.5, 40.0):
        axes[0].axvline(x, color="k", lw=0.8, ls="--")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_population_coverage(config: PopulationConfig, skins: np.ndarray, reports: Path) -> dict:
    """training/reports/population-<sex>.json and population-coverage-<sex>.png for the
    subjects' skins (N, V, 3) of `config`'s population."""
    measures = subject_measures(skins, population_module.subject_ages(config))
    result = {"sex": config.sex, "seed": config.seed, "population": dataclasses.asdict(config),
              "population_coverage": coverage(measures)}
    reports.mkdir(parents=True, exist_ok=True)
    (reports / f"population-{config.sex}.json").write_text(json.dumps(result, indent=1, default=list) + "\n")
    histograms(measures, f"{config.sex}: {config.subjects} subjects, seed {config.seed}",
               reports / f"population-coverage-{config.sex}.png")
    return result
