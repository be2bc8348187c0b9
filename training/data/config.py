"""Typed configurations of the data pipeline. Defaults carry their reason in a comment."""
from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class PopulationConfig:
    sex: str = "female"
    subjects: int = 40
    seed: int = 0
    # Morphological age of the template, years (35 maps to anny age 0.792): the mid-range adult
    # every subject's skeleton is carried from.
    age_years: float = 35.0
    # Subjects' morphological ages, years, uniform: adolescents to older adults, as the patients
    # of body-image therapy (eating disorders begin in adolescence). Age is a skeletal parameter
    # (stature and proportions change with it); its effect on the tissue rides with the soft
    # tissue, whose shape the transfer carries relative to its own skeleton.
    age_range_years: tuple[float, float] = (14.0, 80.0)
    # Stature range per sex, meters (about the 1st to 99th percentile of the patients).
    stature_range_m: tuple[float, float] | None = None
    # Stature of the template, meters: the former population's mid-range, so that the template
    # and its bones stay where they were measured.
    template_stature_m: float | None = None
    # BMI window (at anny's 980 kg/m^3) in which a soft tissue is accepted on the template
    # skeleton, per sex: about the thinnest and heaviest that anny reaches on the template
    # (female 11.8-39.6 over 512 random tissues, male 13.5-48.5 over 3,072, the extremes too
    # rare to fill a bin); on taller skeletons the same tissues weigh more.
    bmi_range: tuple[float, float] | None = None
    # anny's proportions phenotype over its whole range.
    proportions_range: tuple[float, float] = (0.0, 1.0)
    # Share of soft tissues with one to three regional fat or muscle changes larger on one side.
    one_sided_share: float = 0.3

    # Template BMIs (at anny's 980 kg/m^3) from which the soft tissues are stretched along
    # their fibers, and the BMI the heaviest reaches then, per sex: anny's female tissues end
    # at 39 on the template, the male at 46, bariatric patients reach 55.
    scaled_bmi_range_980: tuple[float, float] | None = None
    # The BMI the thinnest tissue is thinned to and the template BMI below which tissues are
    # thinned, per sex: anny's thinnest male tissue is BMI 13.6 on the template (14.4 on the
    # subjects, at the bundle's density), the female 12.5, which needs none.
    thinned_bmi_range_980: tuple[float, float] | None = None
    # Share of the body's volume that lies between skin and wrap on the heaviest (0.75-0.78 on
    # the heaviest five of the former N = 100 population) and the thinnest (0.46-0.52): a
    # tissue scale s takes BMI b to about b (1 + fraction (s - 1)).
    tissue_volume_fraction: float = 0.77
    thin_tissue_volume_fraction: float = 0.48

    def scaled_bmi_range(self) -> tuple[float, float]:
        if self.scaled_bmi_range_980 is not None:
            return self.scaled_bmi_range_980
        return (30.0, 52.0) if self.sex == "female" else (38.0, 52.0)

    def thinned_bmi_range(self) -> tuple[float, float] | None:
        if self.thinned_bmi_range_980 is not None:
            return self.thinned_bmi_range_980
        return None if self.sex == "female" else (12.3, 17.0)

    def stature_range(self) -> tuple[float, float]:
        if self.stature_range_m is not None:
            return self.stature_range_m
        return (1.40, 1.90) if self.sex == "female" else (1.50, 2.05)

    def template_stature(self) -> float:
        if self.template_stature_m is not None:
            return self.template_stature_m
        return 1.675 if self.sex == "female" else 1.775

    def tissue_bmi_range(self) -> tuple[float, float]:
        if self.bmi_range is not None:
            return self.bmi_range
        return (12.5, 39.0) if self.sex == "female" else (13.6, 46.0)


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
