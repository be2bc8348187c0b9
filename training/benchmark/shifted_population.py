"""Bodies unlike the training population, on purpose (the fit benchmark's bodies).

The training sampler (data/population.py) draws every body at 35 years, BMI 17-40 on the
template skeleton, stature 1.50-1.85 m (female) / 1.60-1.95 m (male), proportions 0.2-0.8 and
left and right alike. The people the app is for lie outside that: adolescents and older adults,
eating-disorder patients below BMI 17.5, bariatric patients above 40, tall and short people,
one-sided fat or muscle. This sampler draws each body (skeleton and soft tissue together, one
per subject) from the arcsine distribution Beta(1/2, 1/2) over wider ranges, which puts its
weight at both ends of every range, and draws age, stature and BMI independently, so that
the combinations the training sampler never makes (old and thin, young and heavy, short and
heavy) come up at the rate of the product of their ends (about one body in ten each).

Age is anny's morphological age: it changes stature and proportions (kept with the skeleton,
whose layer is built with the reference tissue at the body's own age) and the tissue's shape
(it stays in the soft tissue of the same body). BMI is measured on the mesh: the volume of the
closed skin at the bundle's density over the stature squared; a body's soft tissue is the one
of `candidates` random draws whose BMI on this body's own skeleton comes closest to its drawn
target, so where anny cannot reach a target the body is the nearest it reaches, and the
report says what was reached.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from training.data import body_model, population as population_module
from training.data.population import ADIPOSITY_DRIVEN, ONE_SIDED_CHANGES, SKELETAL_LOCAL_CHANGES, SOFT_LOCAL_CHANGES


@dataclasses.dataclass(frozen=True)
class ShiftedPopulationConfig:
    sex: str = "female"
    bodies: int = 100
    # Its own seed, unrelated to the training population's (seed 0) and its envelope's.
    seed: int = 20261224
    age_years: tuple[float, float] = (14.0, 80.0)
    # Stature ranges per sex, meters: about the 1st to 99th percentile of adults and adolescents.
    stature_m: tuple[float, float] | None = None
    bmi: tuple[float, float] = (13.0, 50.0)
    # Skeletal local changes (segment lengths, breadths) over this share of anny's [-1, 1].
    skeletal_reach: float = 0.9
    proportions: tuple[float, float] = (0.0, 1.0)
    # Share of bodies with one-sided regional fat or muscle, and how far one side differs.
    one_sided_share: float = 0.4
    one_sided_offset: tuple[float, float] = (0.3, 0.7)
    # Random soft tissues tried on each body for its BMI target.
    candidates: int = 24
    # Then rounds of perturbations of the closest tissue, with these standard deviations.
    refine_spreads: tuple[float, ...] = (0.3, 0.15, 0.08)
    # The bundle's tissue density (model.json density_kg_per_m3), kg/m^3.
    density_kg_per_m3: float = 1010.0

    def stature_range(self) -> tuple[float, float]:
        if self.stature_m is not None:
            return self.stature_m
        return (1.40, 1.90) if self.sex == "female" else (1.50, 2.05)


@dataclasses.dataclass(frozen=True)
class ShiftedBodies:
    """Full anny parameters of each body and what was drawn for it."""

    phenotypes: np.ndarray  # (B, 6)
    local_changes: np.ndarray  # (B, 254)
    age_years: np.ndarray  # (B,)
    target_stature_m: np.ndarray
    target_bmi: np.ndarray
    one_sided: np.ndarray  # (B,) bool


def arcsine(rng: np.random.Generator, low: float, high: float, size: int) -> np.ndarray:
    """Beta(1/2, 1/2) over [low, high]: a third of the draws in each outer 7 % of the range."""
    return low + (high - low) * rng.beta(0.5, 0.5, size)


def mesh_bmi(skins: np.ndarray, density_kg_per_m3: float) -> np.ndarray:
    """BMI (kg/m^2) of closed skins (B, V, 3) m: volume x density / stature^2."""
    return population_module.body_mass_index(skins) * density_kg_per_m3 / 980.0


def stature(skins: np.ndarray) -> np.ndarray:
    return skins[..., 2].max(-1) - skins[..., 2].min(-1)


def _local_indices(name: str) -> list[int]:
    return population_module._local_indices(name)


def _soft_tissue_draws(rng: np.random.Generator, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Soft tissues over anny's whole range: one adiposity factor drives weight and regional
    fat (as in training), muscle apart; regional changes over [-1, 1]."""
    adiposity = rng.uniform(0.0, 1.0, count)
    phenotypes = np.zeros((count, 6))
    phenotypes[:, population_module.phenotype_index("weight")] = adiposity
    phenotypes[:, population_module.phenotype_index("muscle")] = rng.uniform(0.0, 1.0, count)
    local = np.zeros((count, 254))
    for name, _, _ in SOFT_LOCAL_CHANGES:
        if name in ADIPOSITY_DRIVEN:
            share = np.clip(adiposity + rng.normal(0.0, 0.25, count), 0.0, 1.0)
        else:
            share = rng.uniform(0.0, 1.0, count)
        local[:, _local_indices(name)] = (-1.0 + 2.0 * share)[:, None]
    return phenotypes, local


def _make_one_sided(rng: np.random.Generator, local: np.ndarray, config: ShiftedPopulationConfig) -> None:
    """One to three regional changes made larger on one side only (l- or r-), in place."""
    chosen = rng.choice(len(ONE_SIDED_CHANGES), rng.integers(1, 4), replace=False)
    for k in chosen:
        left, right = _local_indices(ONE_SIDED_CHANGES[k])
        side = left if rng.random() < 0.5 else right
        local[side] = np.clip(local[side] + rng.uniform(*config.one_sided_offset), -1.0, 1.0)


def draw_shifted_bodies(config: ShiftedPopulationConfig) -> ShiftedBodies:
    rng = np.random.default_rng(config.seed)
    n = config.bodies
    ages = arcsine(rng, *config.age_years, n)
    target_stature = arcsine(rng, *config.stature_range(), n)
    target_bmi = arcsine(rng, *config.bmi, n)
    one_sided = rng.random(n) < config.one_sided_share

    skeletal = np.zeros((n, 254))
    reach = config.skeletal_reach
    for name, _, _ in SKELETAL_LOCAL_CHANGES:
        skeletal[:, _local_indices(name)] = arcsine(rng, -reach, reach, n)[:, None]
    phenotypes = np.zeros((n, 6))
    phenotypes[:, population_module.phenotype_index("gender")] = body_model.SEX_TO_GENDER[config.sex]
    phenotypes[:, population_module.phenotype_index("age")] = [population_module.anny_age(float(a)) for a in ages]
    phenotypes[:, population_module.phenotype_index("proportions")] = arcsine(rng, *config.proportions, n)
    skeleton_p = phenotypes.copy()
    for name in population_module.SOFT_PHENOTYPES:
        skeleton_p[:, population_module.phenotype_index(name)] = 0.5
    skeleton_p[:, population_module.phenotype_index("age")] = phenotypes[:, population_module.phenotype_index("age")]
    heights = _heights_for_bodies(config.sex, skeleton_p, skeletal, target_stature)
    phenotypes[:, population_module.phenotype_index("height")] = heights

    bodies_p, bodies_c = np.zeros((n, 6)), np.zeros((n, 254))
    soft_columns = [population_module.phenotype_index(name) for name in population_module.SOFT_PHENOTYPES]
    for i in range(n):
        soft_p, soft_c = _soft_tissue_draws(rng, config.candidates)
        if one_sided[i]:
            for row in soft_c:
                _make_one_sided(rng, row, config)
        best_p, best_c, best_error = None, None, np.inf
        # Random draws first, then rounds of smaller perturbations of the closest: the tails
        # (BMI 13, 50) are rare among random tissues but reachable near the closest one.
        for spread in (None, *config.refine_spreads):
            if spread is not None:
                soft_p = np.repeat(best_p[None], config.candidates, 0)
                soft_p[:, soft_columns] = np.clip(soft_p[:, soft_columns]
                                                  + rng.normal(0, spread, (config.candidates, len(soft_columns))), 0, 1)
                soft_c = np.repeat(best_c[None], config.candidates, 0)
                touched = np.flatnonzero(best_c != 0)
                soft_c[:, touched] = np.clip(soft_c[:, touched] + rng.normal(0, spread, (config.candidates, len(touched))), -1, 1)
            trial_p, trial_c = population_module.with_soft_tissue(
                np.repeat(phenotypes[i:i + 1], config.candidates, 0), np.repeat(skeletal[i:i + 1], config.candidates, 0),
                soft_p, soft_c)
            bmi = mesh_bmi(body_model.rest_skins(trial_p, trial_c), config.density_kg_per_m3)
            k = int(np.argmin(np.abs(bmi - target_bmi[i])))
            if abs(bmi[k] - target_bmi[i]) < best_error:
                best_error = abs(bmi[k] - target_bmi[i])
                best_p, best_c = soft_p[k].copy(), soft_c[k].copy()
                bodies_p[i], bodies_c[i] = trial_p[k], trial_c[k]
    return ShiftedBodies(bodies_p, bodies_c, ages, target_stature, target_bmi, one_sided)


def _heights_for_bodies(sex: str, skeleton_p: np.ndarray, skeletal: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Height phenotypes giving each skeleton (reference tissue, own age, own segments) its
    target stature: an 11-point stature curve per body, inverted, then two secant steps."""
    col = population_module.phenotype_index("height")
    grid = np.linspace(0.0, 1.0, 11)
    n = len(skeleton_p)
    trial = np.repeat(skeleton_p, len(grid), 0)
    trial[:, col] = np.tile(grid, n)
    curves = stature(body_model.rest_skins(trial, np.repeat(skeletal, len(grid), 0))).reshape(n, len(grid))
    heights = np.array([np.interp(target[i], curves[i], grid) for i in range(n)])
    slopes = np.array([np.interp(heights[i], grid, np.gradient(curves[i], grid)) for i in range(n)])
    p = skeleton_p.copy()
    for _ in range(2):
        p[:, col] = heights
        actual = stature(body_model.rest_skins(p, skeletal))
        heights = np.clip(heights + (target - actual) / np.maximum(slopes, 1e-3), 0.0, 1.0)
    return heights
