"""Population sampling: skeletal and soft-tissue parameters drawn independently (Section 3).

A subject is a pair (skeletal parameters, soft-tissue parameters) over anny's phenotypes and
local changes. Skeletal parameters set stature, proportions and segment lengths and breadths;
soft-tissue parameters set muscle, weight, regional fat and muscle and girths. Left/right
local changes get one shared value, except in a share of the soft tissues where one to three
regional changes are larger on one side (people are not symmetric, and a fit must not assume
they are). Age is drawn per skeleton. Everything not listed stays at anny's neutral value (0.5
for phenotypes, 0 for local changes).
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from training.data import body_model
from training.data.config import PopulationConfig

# (name, low, high): uniform ranges of the skeletal local changes (anny range is [-1, 1]).
SKELETAL_LOCAL_CHANGES = (
    ("measure-upperarm-length-incr", -0.6, 0.6),
    ("measure-lowerarm-length-incr", -0.6, 0.6),
    ("measure-upperleg-height-incr", -0.6, 0.6),
    ("measure-lowerleg-height-incr", -0.6, 0.6),
    ("measure-napetowaist-dist-incr", -0.6, 0.6),  # torso length
    ("measure-waisttohip-dist-incr", -0.5, 0.5),
    ("measure-shoulder-dist-incr", -0.6, 0.6),  # shoulder breadth
    ("hip-scale-horiz-incr", -0.4, 0.4),  # pelvis breadth
    ("measure-neck-height-incr", -0.5, 0.5),
)
# Soft tissue: regional fat and muscle (l-/r- pairs share a value but in one-sided tissues),
# trunk volumes, girths. Regional fat reaches anny's -1, which the thinnest patients need.
SOFT_LOCAL_CHANGES = (
    ("upperarm-fat-incr", -1.0, 1.0),
    ("lowerarm-fat-incr", -1.0, 1.0),
    ("upperleg-fat-incr", -1.0, 1.0),
    ("lowerleg-fat-incr", -1.0, 1.0),
    ("upperarm-muscle-incr", -0.5, 0.5),
    ("lowerarm-muscle-incr", -0.5, 0.5),
    ("upperleg-muscle-incr", -0.5, 0.5),
    ("lowerleg-muscle-incr", -0.5, 0.5),
    ("upperarm-shoulder-muscle-incr", -0.5, 0.5),
    ("stomach-pregnant-incr", -0.3, 1.0),
    ("buttocks-volume-incr", -0.5, 0.5),
    ("breast-volume-vert-up", -0.5, 0.5),
    ("measure-bust-circ-incr", -0.5, 0.5),
    ("measure-underbust-circ-incr", -0.5, 0.5),
    ("measure-waist-circ-incr", -0.5, 0.5),
    ("measure-hips-circ-incr", -0.5, 0.5),
    ("measure-thigh-circ-incr", -0.5, 0.5),
    ("measure-calf-circ-incr", -0.5, 0.5),
    ("measure-upperarm-circ-incr", -0.5, 0.5),
    ("torso-muscle-pectoral-incr", -0.5, 0.5),
    ("torso-muscle-dorsi-incr", -0.5, 0.5),
)
ADIPOSITY_DRIVEN = frozenset(name for name, _, _ in SOFT_LOCAL_CHANGES
                             if "fat" in name or name.startswith(("stomach", "measure-waist",
                                                                  "measure-hips")))
SOFT_PHENOTYPES = ("muscle", "weight")
LIMB_FAT_CHANGES = ("upperarm-fat-incr", "lowerarm-fat-incr", "upperleg-fat-incr", "lowerleg-fat-incr")
# Regional changes that a one-sided soft tissue makes larger on one side, and by how much.
ONE_SIDED_CHANGES = ("upperarm-fat-incr", "lowerarm-fat-incr", "upperleg-fat-incr", "lowerleg-fat-incr",
                     "upperarm-muscle-incr", "lowerarm-muscle-incr", "upperleg-muscle-incr",
                     "lowerleg-muscle-incr", "upperarm-shoulder-muscle-incr")
ONE_SIDED_OFFSET = (0.3, 0.7)


@dataclasses.dataclass(frozen=True)
class Population:
    """N subjects of one sex. Parameter arrays are in anny's full phenotype / local-change order.

    skeletal_* hold only the skeletal entries (soft ones neutral); soft_* only the soft ones.
    A body with the skeleton of k and the soft tissue of m is `combine(k, m)`.
    """

    sex: str
    seed: int
    skeletal_phenotypes: np.ndarray  # (N, 6)
    skeletal_local_changes: np.ndarray  # (N, 254)
    soft_phenotypes: np.ndarray  # (N, 6), skeletal entries at 0
    soft_local_changes: np.ndarray  # (N, 254)
    # (N,) each soft tissue's scale along its fibers over the wrap (1: anny's own), which
    # makes tissues heavier than anny reaches (anatomy/soft_tissue.py).
    tissue_scales: np.ndarray

    def __len__(self) -> int:
        return len(self.skeletal_phenotypes)

    def combine(self, skeleton: np.ndarray, tissue: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Full parameters of bodies with skeleton[i]'s bones and tissue[i]'s soft tissue."""
        return (self.skeletal_phenotypes[skeleton] + self.soft_phenotypes[tissue],
                self.skeletal_local_changes[skeleton] + self.soft_local_changes[tissue])

    def subjects(self) -> tuple[np.ndarray, np.ndarray]:
        index = np.arange(len(self))
        return self.combine(index, index)

    def reference_tissue(self) -> tuple[np.ndarray, np.ndarray]:
        """Full parameters of every skeleton with the fixed reference soft tissue."""
        return with_reference_tissue(self.skeletal_phenotypes, self.skeletal_local_changes)


def with_soft_tissue(phenotypes: np.ndarray, local_changes: np.ndarray, soft_phenotypes: np.ndarray,
                     soft_local_changes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bodies (B, 6), (B, 254) with their soft-tissue entries (muscle, weight, the soft local
    changes) replaced by the given soft tissue (entries outside the soft set are ignored)."""
    phenotypes, local_changes = phenotypes.copy(), local_changes.copy()
    for name in SOFT_PHENOTYPES:
        phenotypes[:, phenotype_index(name)] = soft_phenotypes[..., phenotype_index(name)]
    for name, _, _ in SOFT_LOCAL_CHANGES:
        indices = _local_indices(name)
        local_changes[:, indices] = np.broadcast_to(soft_local_changes, local_changes.shape)[:, indices]
    return phenotypes, local_changes


def with_reference_tissue(phenotypes: np.ndarray, local_changes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bodies with the fixed reference soft tissue: muscle and weight 0.5, soft local changes 0.

    The rig and the skeleton layer of a subject are taken from this body, so they depend on the
    skeletal parameters alone (anny's joints move with weight and muscle).
    """
    reference = np.zeros(6)
    reference[[phenotype_index(name) for name in SOFT_PHENOTYPES]] = 0.5
    return with_soft_tissue(phenotypes, local_changes, reference, np.zeros(254))


def regional_fat_indices() -> list[int]:
    """Local-change columns of the limbs' regional fat, both sides."""
    return [index for name in LIMB_FAT_CHANGES for index in _local_indices(name)]


def phenotype_index(name: str) -> int:
    return body_model.topology().phenotype_labels.index(name)


def _local_indices(name: str) -> list[int]:
    labels = body_model.topology().local_change_labels
    if name in labels:
        return [labels.index(name)]
    return [labels.index(f"l-{name}"), labels.index(f"r-{name}")]


def anny_age(years: float) -> float:
    """anny's age phenotype for a morphological age in years (anny.shape_distribution)."""
    import torch
    from anny.shape_distribution import SimpleShapeDistribution

    mapping = SimpleShapeDistribution(body_model.anny_model()).morphological_age_mapping
    return float(mapping.morphological_to_anny_age(torch.tensor([years], dtype=torch.float64)))


@functools.lru_cache(maxsize=8)
def _stature_curve(sex: str, age: float) -> tuple[np.ndarray, np.ndarray]:
    """Stature (m) of the neutral body against the height phenotype, for inverting it."""
    grid = np.linspace(0.0, 1.0, 21)
    phenotypes = np.tile(neutral_phenotypes(sex, age), (len(grid), 1))
    phenotypes[:, phenotype_index("height")] = grid
    skins = body_model.rest_skins(phenotypes, np.zeros((len(grid), 254)))
    return grid, skins[..., 2].max(1) - skins[..., 2].min(1)


def neutral_phenotypes(sex: str, age: float) -> np.ndarray:
    labels = body_model.topology().phenotype_labels
    values = {"gender": body_model.SEX_TO_GENDER[sex], "age": age, "muscle": 0.5,
              "weight": 0.5, "height": 0.5, "proportions": 0.5}
    return np.array([values[label] for label in labels])


def template_parameters(config: PopulationConfig) -> tuple[np.ndarray, np.ndarray]:
    """The sex's template (1, 6), (1, 254): its stature, neutral proportions and segments,
    reference tissue, at the template's age."""
    age = anny_age(config.age_years)
    phenotypes = neutral_phenotypes(config.sex, age)
    heights, statures = _stature_curve(config.sex, age)
    phenotypes[phenotype_index("height")] = np.interp(config.template_stature(), statures, heights)
    return with_reference_tissue(phenotypes[None], np.zeros((1, 254)))


def body_mass_index(skins: np.ndarray, chunk: int = 8) -> np.ndarray:
    """BMI from stature and the volume of the closed skin (density 980 kg/m^3, as anny).

    `chunk` bodies at a time: the face gathers of a whole batch of 256 bodies are 160 MB an
    array, and in chunks that fit the cache the same sums run twice as fast (same bits: each
    body's sum is reduced alike)."""
    import torch

    faces = torch.as_tensor(body_model.topology().faces)
    volumes = []
    for start in range(0, len(skins), chunk):
        x = torch.as_tensor(skins[start:start + chunk])
        a, b, c = (x[:, faces[:, i]] for i in range(3))
        volumes.append((a * torch.linalg.cross(b, c)).sum((1, 2)) / 6.0)
    x = torch.as_tensor(skins)
    stature = x[..., 2].amax(1) - x[..., 2].amin(1)
    return (980.0 * torch.cat(volumes) / stature**2).numpy()


def subject_ages(config: PopulationConfig) -> np.ndarray:
    """The subjects' morphological ages in years: the first draw of the population's seed."""
    return np.random.default_rng(config.seed).uniform(*config.age_range_years, config.subjects)


def sample_population(config: PopulationConfig) -> Population:
    """Draws N skeletons and N soft tissues independently from one seed."""
    rng = np.random.default_rng(config.seed)
    n = config.subjects
    ages = rng.uniform(*config.age_range_years, n)
    neutral = neutral_phenotypes(config.sex, anny_age(config.age_years))
    low, high = config.stature_range()

    skeletal_phenotypes = np.zeros((n, 6))
    skeletal_phenotypes[:, phenotype_index("gender")] = neutral[phenotype_index("gender")]
    skeletal_phenotypes[:, phenotype_index("age")] = [anny_age(float(a)) for a in ages]
    target_stature = rng.uniform(low, high, n)
    skeletal_phenotypes[:, phenotype_index("proportions")] = rng.uniform(*config.proportions_range, n)
    skeletal_local = np.zeros((n, 254))
    for name, lo, hi in SKELETAL_LOCAL_CHANGES:
        skeletal_local[:, _local_indices(name)] = rng.uniform(lo, hi, n)[:, None]

    skeletal_phenotypes[:, phenotype_index("height")] = _heights_for_statures(
        skeletal_phenotypes, skeletal_local, target_stature)
    soft_phenotypes, soft_local, template_bmi = _sample_soft_tissue(
        rng, n, neutral, config.tissue_bmi_range(), config.one_sided_share)
    return Population(config.sex, config.seed, skeletal_phenotypes, skeletal_local,
                      soft_phenotypes, soft_local, tissue_scales(template_bmi, config))


def tissue_scales(template_bmi: np.ndarray, config: PopulationConfig) -> np.ndarray:
    """Scale of each soft tissue along its fibers (anatomy/soft_tissue.thicken_tissue): 1 in
    the middle; above the scaled range's start the template BMIs stretched evenly up to its
    end (the heaviest patients, beyond anny's heaviest tissue); below the thinned range's
    start down to its end (the thinnest, where anny stops short). The scale assumes the
    share of the body's volume that is soft tissue stays the config's fraction."""
    low, top = config.tissue_bmi_range()
    start, end = config.scaled_bmi_range()
    target = np.where(template_bmi > start, start + (template_bmi - start) * (end - start) / (top - start),
                      template_bmi)
    scales = 1.0 + (target / template_bmi - 1.0) / config.tissue_volume_fraction
    thinned = config.thinned_bmi_range()
    if thinned is not None:
        floor, below = thinned
        thin = template_bmi < below
        target = floor + (template_bmi - low) * (below - floor) / (below - low)
        scales[thin] = (1.0 + (target / template_bmi - 1.0) / config.thin_tissue_volume_fraction)[thin]
    return scales


def _heights_for_statures(skeletal_phenotypes: np.ndarray, skeletal_local: np.ndarray,
                          target: np.ndarray) -> np.ndarray:
    """Height phenotypes that give each skeleton (reference tissue, its own age, proportions
    and segment changes) its drawn stature: each skeleton's own stature curve over 11 height
    values, inverted, then two secant steps on the skeleton itself (age and segment lengths
    change stature too)."""
    column = phenotype_index("height")
    grid = np.linspace(0.0, 1.0, 11)
    n = len(skeletal_phenotypes)
    reference = skeletal_phenotypes.copy()
    reference[:, [phenotype_index(name) for name in SOFT_PHENOTYPES]] = 0.5
    trial = np.repeat(reference, len(grid), 0)
    trial[:, column] = np.tile(grid, n)
    skins = body_model.rest_skins(trial, np.repeat(skeletal_local, len(grid), 0))
    curves = (skins[..., 2].max(1) - skins[..., 2].min(1)).reshape(n, len(grid))
    heights = np.array([np.interp(target[i], curves[i], grid) for i in range(n)])
    slopes = np.array([np.interp(heights[i], grid, np.gradient(curves[i], grid)) for i in range(n)])
    for _ in range(2):
        reference[:, column] = heights
        skins = body_model.rest_skins(reference, skeletal_local)
        actual = skins[..., 2].max(1) - skins[..., 2].min(1)
        heights = np.clip(heights + (target - actual) / np.maximum(slopes, 1e-3), 0.0, 1.0)
    return heights


def _sample_soft_tissue(rng: np.random.Generator, n: int, neutral: np.ndarray,
                        bmi_range: tuple[float, float], one_sided_share: float = 0.0
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Soft tissues stratified so that the template skeleton wearing them spans the BMI range
    evenly (one subject per BMI bin), and their BMIs there (at 980 kg/m^3). The test looks at
    the tissue alone, on the template skeleton, so skeleton and tissue of a subject stay
    independent."""
    edges = np.linspace(bmi_range[0], bmi_range[1], n + 1)
    chosen_p = np.full((n, 6), np.nan)
    chosen_c = np.zeros((n, 254))
    chosen_bmi = np.zeros(n)
    template = neutral.copy()
    template[[phenotype_index("muscle"), phenotype_index("weight")]] = 0.0
    for _ in range(200):
        missing = np.flatnonzero(np.isnan(chosen_p[:, 0]))
        if len(missing) == 0:
            return chosen_p, chosen_c, chosen_bmi
        batch = 256
        # One adiposity factor drives weight and regional fat together (fat correlates across
        # regions); muscle is drawn apart, lower when adiposity is high, because anny reaches
        # high BMI only with low muscle and high weight. Adiposity is Beta(1/2, 1/2): the
        # thinnest and heaviest bins fill as fast as the middle ones.
        adiposity = rng.beta(0.5, 0.5, batch)
        phenotypes = np.zeros((batch, 6))
        phenotypes[:, phenotype_index("weight")] = adiposity
        phenotypes[:, phenotype_index("muscle")] = rng.uniform(0.0, 1.0, batch) * (1 - 0.6 * adiposity)
        local = np.zeros((batch, 254))
        for name, lo, hi in SOFT_LOCAL_CHANGES:
            if name in ADIPOSITY_DRIVEN:
                share = np.clip(adiposity + rng.normal(0.0, 0.25, batch), 0.0, 1.0)
            else:
                share = rng.uniform(0.0, 1.0, batch)
            local[:, _local_indices(name)] = (lo + (hi - lo) * share)[:, None]
        for row in np.flatnonzero(rng.random(batch) < one_sided_share):
            _make_one_sided(rng, local[row])
        bmi = body_mass_index(body_model.rest_skins(template + phenotypes, local))
        bins = np.searchsorted(edges, bmi) - 1
        for candidate, b in enumerate(bins):
            if 0 <= b < n and np.isnan(chosen_p[b, 0]):
                chosen_p[b], chosen_c[b], chosen_bmi[b] = phenotypes[candidate], local[candidate], bmi[candidate]
    raise RuntimeError(f"could not fill the BMI range {bmi_range} with soft tissues; "
                       "widen the soft-tissue ranges or narrow bmi_range")


def _make_one_sided(rng: np.random.Generator, local: np.ndarray) -> None:
    """One to three regional changes made larger on one side only (l- or r-), in place."""
    for k in rng.choice(len(ONE_SIDED_CHANGES), rng.integers(1, 4), replace=False):
        left, right = _local_indices(ONE_SIDED_CHANGES[k])
        side = left if rng.random() < 0.5 else right
        local[side] = np.clip(local[side] + rng.uniform(*ONE_SIDED_OFFSET), -1.0, 1.0)


def sample_soft_tissues(config: PopulationConfig, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """`count` soft tissues from the population's soft-tissue distribution with their own seed
    (phenotypes with only muscle and weight set, soft local changes), drawn as rounds of 32
    BMI strata so that the rare high-BMI strata fill quickly."""
    neutral = neutral_phenotypes(config.sex, anny_age(config.age_years))
    rng = np.random.default_rng(seed)
    rounds = [_sample_soft_tissue(rng, 32, neutral, config.tissue_bmi_range(), config.one_sided_share)
              for _ in range(-(-count // 32))]
    return (np.concatenate([p for p, _, _ in rounds])[:count],
            np.concatenate([c for _, c, _ in rounds])[:count])
