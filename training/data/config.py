"""Typed configurations of the data pipeline. Defaults carry their reason in a comment."""
from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class PopulationConfig:
    sex: str = "female"
    subjects: int = 40
    seed: int = 0
    # Morphological age in years, fixed: anny's stature still grows with its age phenotype, and
    # the paper's CAESAR subjects are adults (18-65). 35 years maps to anny age 0.792.
    age_years: float = 35.0
    # Stature range per sex, meters (about 1.50-1.95 m overall).
    stature_range_m: tuple[float, float] | None = None
    # BMI window in which a soft tissue is accepted on the template skeleton (17-40).
    bmi_range: tuple[float, float] = (17.0, 40.0)

    def stature_range(self) -> tuple[float, float]:
        if self.stature_range_m is not None:
            return self.stature_range_m
        return (1.50, 1.85) if self.sex == "female" else (1.60, 1.95)


@dataclasses.dataclass(frozen=True)
class TransferConfig:
    # Tets within this distance of region E blend toward the target's own gradients (w^t).
    e_blend_distance_m: float = 0.08
    # Stacked prisms between each wrap face and its skin face (tets.py); the paper uses 1.
    tissue_layers: int = 2
    # Interior levels move off the straight fibers until every tet keeps this fraction of its
    # upright prism volume (tets.untangle_interior); at most this many sweeps.
    min_tet_volume_fraction: float = 0.02
    untangle_iterations: int = 3000
