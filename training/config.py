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
class WrapConfig:
    # Gap between the bones and the wrap, meters: the wrap envelops the bones, not touches them.
    bone_margin_m: float = 0.0015
    # Tissue the wrap keeps under the innermost skin of its skeleton, meters (at least 2 mm).
    min_tissue_m: float = 0.004
    # Laplacian smoothing steps of the depth field (each clamped to the limits).
    smoothing_iterations: int = 30
    # Length (m) over which the skin normals are diffused: the directions of the wrap's offset.
    normal_smoothing_m: float = 0.006
    # Taubin relaxation steps of the wrap positions after the depth offset.
    relax_iterations: int = 60
    # Rounds that lift the wrap over bones still outside it (3 mm per round at most).
    enclose_rounds: int = 10
    # Depth at most this fraction of the distance at which neighbouring normals cross.
    focal_fraction: float = 0.5
    # Wrap depth inside region E (not part of the skeleton layer; shown as a thin shell), m.
    e_shell_m: float = 0.003
    # Soft tissues sampled (own seed) to find how far inward the skin can move per vertex.
    envelope_tissues: int = 160
    envelope_seed: int = 12345
    # Tissues of the same draw (its first `envelope_tissues` are the template's) worn by each
    # subject's skeleton to find its own innermost skin, which its carried wrap is pushed
    # under (layered_data.skeleton_layer). Larger than the template's: one anny batch of
    # these costs ~1 s a skeleton, while the template's bones are built around its envelope
    # (a wider one, 1,600 tissues, fails the skeleton build).
    skeleton_envelope_tissues: int = 320
    # That push goes at most this fraction of the way to the wrap's opposite wall, a limit
    # eroded and smoothed over the mesh (cut vertex by vertex, 0.25 left 4 self-intersecting
    # face pairs on the male N = 40 and 0.15 none but 58 inverted tets; smoothed, 0.1 and 0.2
    # leave none of either on both sexes, 0.15 16 pairs on one female; docs/notes/data.md).
    opposite_wall_fraction: float = 0.2
    # The sample misses the most extreme tissues: the inward reach is widened by this factor.
    envelope_safety: float = 1.25
    # Length (m) over which the skin normals are diffused for the innermost skin: its inward
    # reach is a per-vertex maximum over bodies, up to 4 cm at the male armpit, so its
    # directions must be smooth at that scale or the innermost skin folds through itself.
    envelope_normal_smoothing_m: float = 0.05
    # Beyond this bone distance (m) the depth is bridged, not followed to the far bone: the
    # abdomen between ribs and pelvis, where the nearest bone is the spine.
    bridge_distance_m: float = 0.06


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
