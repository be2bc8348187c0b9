"""The layered data set of one sex: subjects with skin, skeleton wrap and bones (Section 3.1).

Assembly only; each step lives in its own module:
  population (skeletal and soft-tissue parameters) -> anny rest bodies (skins, rig) ->
  template reference body -> high-resolution skeleton and wrap on the template ->
  per subject, the template carried to the subject's reference body (skeleton only), and
  the wrap pushed in under that skeleton's own innermost skin (skeleton only too) ->
  each subject's tissue stretched by its scale, and its skin lifted over its wrap where the
  thinnest pass inside it (soft tissue only).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from training.anatomy import carry, envelope, skeleton as skeleton_module, soft_tissue, wrap as wrap_module
from training.anatomy.wrap import WrapConfig
from training.data import body_model, population as population_module
from training.data.config import PopulationConfig
from training.geometry import operators


@dataclasses.dataclass
class Template:
    """The sex's template body with the reference tissue, its bones and its wrap."""

    skin: np.ndarray  # (V, 3)
    wrap: np.ndarray  # (V, 3)
    bone_heads: np.ndarray  # (bones, 3)
    bone_poses: np.ndarray  # (bones, 4, 4)
    skeleton: skeleton_module.Skeleton
    skin_weights: np.ndarray  # (V, bones) dense skinning weights
    bone_vertex_weights: np.ndarray  # (P, bones): weights of the nearest wrap vertex
    bone_nearest_wrap: np.ndarray  # (P,) the wrap vertex nearest each bone vertex
    # The soft tissues each skeleton's innermost skin is measured over (own seed): (T, 6), (T, 254).
    envelope_phenotypes: np.ndarray
    envelope_local_changes: np.ndarray


@dataclasses.dataclass
class SkeletonLayer:
    """Wraps and template-to-subject maps of a batch of bodies (skeletal parameters only)."""

    wraps: np.ndarray  # (B, V, 3)
    affines: np.ndarray  # (B, bones, 3, 4)
    # (B, V, 3) how far each wrap vertex was pushed in under its skeleton's innermost skin
    # after the carry; the bones move with their nearest wrap vertex.
    inward_shifts: np.ndarray
    reference_skins: np.ndarray  # (B, V, 3) the skeletons with the reference tissue
    ground_offsets: np.ndarray  # (B, 3) added to anny's frame: the reference body's soles at z = 0


@dataclasses.dataclass
class LayeredData:
    population: population_module.Population
    topology: body_model.Topology
    template: Template
    skins: np.ndarray  # (N, V, 3) each subject's own skin
    layer: SkeletonLayer  # each subject's skeleton layer
    wrap_config: WrapConfig = WrapConfig()

    @property
    def wraps(self) -> np.ndarray:
        return self.layer.wraps

    @property
    def carried_wraps(self) -> np.ndarray:
        """(N, V, 3) the wraps as the per-bone carry left them, before the push under each
        skeleton's innermost skin: their mean is what the prism split is chosen on
        (TransferSystem's split_wrap)."""
        return self.layer.wraps - self.layer.inward_shifts

    def subject_bones(self, subject: int) -> np.ndarray:
        """High-resolution bone vertices (P, 3) of one subject: the template's carried by the
        subject's bone maps, moved with their nearest wrap vertex where the wrap was pushed
        in, and pressed under the wrap where it is still within the margin of them."""
        template, layer = self.template, self.layer
        carried = (carry.blend_affines(template.skeleton.vertices, template.bone_vertex_weights,
                                       layer.affines[subject])
                   + layer.inward_shifts[subject][template.bone_nearest_wrap])
        return wrap_module.press_bones_under(carried, layer.wraps[subject], self.topology.faces,
                                             self.wrap_config.bone_margin_m)


def innermost_skin_of_skeleton(skin: np.ndarray, phenotypes: np.ndarray, local_changes: np.ndarray,
                               tissues: tuple[np.ndarray, np.ndarray], wrap_config: WrapConfig,
                               laplacian: sp.csr_matrix, offset: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The innermost skin (and its inward directions) of one skeleton, given by the full
    parameters (1, 6), (1, 254) of its body `skin` (V, 3), over the envelope's tissues
    (see anatomy/envelope.py). offset: (3,) added to anny's frame, as to `skin`."""
    soft_p, soft_c = tissues
    bodies = population_module.with_soft_tissue(np.repeat(phenotypes, len(soft_p), axis=0),
                                                np.repeat(local_changes, len(soft_p), axis=0), soft_p, soft_c)
    variants = body_model.rest_skin_batches(*bodies)
    if offset is not None:
        variants = (batch + offset for batch in variants)
    return envelope.innermost_skin(skin, body_model.topology().faces, variants, wrap_config.envelope_safety,
                                   wrap_config.envelope_normal_smoothing_m, laplacian)


def inner_skin(skin: np.ndarray, phenotypes: np.ndarray, tissues: tuple[np.ndarray, np.ndarray],
               wrap_config: WrapConfig) -> np.ndarray:
    """The innermost skin of the template skeleton over the envelope's tissues, which the
    template's bones and wrap are built under.

    (A strict bound, the sum over the linear local-change blend shapes of their most inward
    pull, was tried: it shrinks the chest so far that the wrap's prisms turn into slivers.)
    """
    laplacian = operators.uniform_laplacian(body_model.topology().faces, len(skin))
    innermost, _ = innermost_skin_of_skeleton(skin, phenotypes, np.zeros((1, 254)), tissues, wrap_config, laplacian)
    return innermost


def build_template(config: PopulationConfig, wrap_config: WrapConfig = WrapConfig()) -> Template:
    topology = body_model.topology()
    phenotypes, local_changes = population_module.template_parameters(config)
    body = body_model.rest_bodies(phenotypes, local_changes)
    skin = body.skin_vertices[0]
    # One seeded draw of envelope tissues, those of BMI at least envelope_min_bmi on the
    # template kept: its first `envelope_tissues` for the template, those of them whose limb
    # fat is at least envelope_min_regional_fat for each subject's skeleton (skeleton_layer).
    if wrap_config.skeleton_envelope_tissues < wrap_config.envelope_tissues:
        raise ValueError("skeleton_envelope_tissues must hold the template's envelope_tissues")
    tissue_p, tissue_c = population_module.sample_soft_tissues(
        config, wrap_config.skeleton_envelope_tissues, wrap_config.envelope_seed)
    worn = population_module.with_soft_tissue(np.repeat(phenotypes, len(tissue_p), 0),
                                              np.repeat(local_changes, len(tissue_p), 0), tissue_p, tissue_c)
    heavy_enough = population_module.body_mass_index(body_model.rest_skins(*worn)) >= wrap_config.envelope_min_bmi
    chosen = np.flatnonzero(heavy_enough)[:wrap_config.envelope_tissues]
    innermost = inner_skin(skin, phenotypes, (tissue_p[chosen], tissue_c[chosen]), wrap_config)
    fat = tissue_c[:, population_module.regional_fat_indices()]
    worn_by_skeletons = heavy_enough & (fat >= wrap_config.envelope_min_regional_fat).all(1)
    tissue_p, tissue_c = tissue_p[worn_by_skeletons], tissue_c[worn_by_skeletons]
    skeleton = skeleton_module.build_skeleton(innermost, topology.faces, body.bone_heads[0],
                                              topology.bone_labels, topology.bone_parents,
                                              config.sex)
    wrap = wrap_module.build_wrap(innermost, topology.faces, skeleton.vertices, skeleton.faces,
                                  topology.e_vertex_mask, wrap_config)
    weights = topology.dense_skinning_weights()
    _, nearest = cKDTree(wrap).query(skeleton.vertices)
    return Template(skin, wrap, body.bone_heads[0], body.bone_poses[0], skeleton, weights,
                    weights[nearest], nearest, tissue_p, tissue_c)


def skeleton_layer(template: Template, phenotypes: np.ndarray, local_changes: np.ndarray,
                   wrap_config: WrapConfig = WrapConfig()) -> SkeletonLayer:
    """Skeleton layers of bodies given by their full parameters: the soft-tissue entries are
    replaced by the reference tissue first, so the result depends on the skeleton alone.

    The carried wrap is then pushed in, with the bones, where it lies less than the minimum
    tissue under the skeleton's own innermost skin (the template's envelope tissues worn by
    this skeleton); the bones move with it (LayeredData.subject_bones).

    Every body is also stood on the ground: anny places a body by its rig, and the soles of
    our population lie anywhere between z = -0.91 and -0.75 m, 16 cm of placement that a model
    must learn and that it then ties to whatever input correlates with it (an arm-length edit
    moved the whole body 18 mm down). The offset lifts the reference body's lowest point to
    z = 0, so it too depends on the skeleton alone; the subject's own skin gets the same offset
    (``build_layered_data``), which keeps anny's skin-to-skeleton relation."""
    reference_p, reference_c = population_module.with_reference_tissue(phenotypes, local_changes)
    reference = body_model.rest_bodies(reference_p, reference_c)
    offsets = np.zeros((len(reference.skin_vertices), 3))
    offsets[:, 2] = -reference.skin_vertices[:, :, 2].min(1)
    affines = np.stack([
        carry.fit_bone_affines(template.skin, skin, template.skin_weights, template.bone_heads,
                               template.bone_poses, poses)
        for skin, poses in zip(reference.skin_vertices, reference.bone_poses)])
    affines[..., 3] += offsets[:, None, :]  # the skinning weights sum to 1: a pure translation
    reference_skins = reference.skin_vertices + offsets[:, None, :]
    tissues = (template.envelope_phenotypes, template.envelope_local_changes)
    topology = body_model.topology()
    laplacian = operators.uniform_laplacian(topology.faces, topology.vertex_count)
    wraps, shifts = [], []
    for body, (a, reference_skin) in enumerate(zip(affines, reference_skins)):
        carried = carry.blend_affines(template.wrap, template.skin_weights, a)
        innermost, directions = innermost_skin_of_skeleton(
            reference_skin, reference_p[body:body + 1], reference_c[body:body + 1], tissues, wrap_config,
            laplacian, offsets[body])
        push = wrap_module.push_under_innermost_skin(carried, innermost, directions, topology.faces, laplacian,
                                                     topology.e_vertex_mask, wrap_config.min_tissue_m,
                                                     wrap_config.focal_fraction,
                                                     wrap_config.opposite_wall_fraction)
        shift = -push[:, None] * directions
        wraps.append(carried + shift)
        shifts.append(shift)
    return SkeletonLayer(np.stack(wraps), affines, np.stack(shifts), reference_skins, offsets)


def layered_skins(anny_skins: np.ndarray, wraps: np.ndarray, tissue_scales: np.ndarray,
                  wrap_config: WrapConfig = WrapConfig()) -> np.ndarray:
    """Skins (B, V, 3) of bodies as the layered data holds them, from anny's (stood on the
    ground) over their skeletons' wraps (B, V, 3): their tissue stretched by its scale (B,),
    then lifted to the skin floor where the thinnest pass inside the wrap
    (anatomy/soft_tissue.py). A subject's skin and a pair's ground truth are both made here."""
    topology = body_model.topology()
    laplacian = operators.uniform_laplacian(topology.faces, topology.vertex_count)
    scaled = soft_tissue.thicken_tissue(anny_skins, wraps, tissue_scales, topology.faces, laplacian,
                                        wrap_config.focal_fraction)
    return np.stack([soft_tissue.lift_skin_over_wrap(skin, wrap, topology.faces, laplacian, topology.e_vertex_mask,
                                                     wrap_config.skin_floor_m, wrap_config.normal_smoothing_m)
                     for skin, wrap in zip(scaled, wraps)])


def build_layered_data(config: PopulationConfig, wrap_config: WrapConfig = WrapConfig()) -> LayeredData:
    population = population_module.sample_population(config)
    template = build_template(config, wrap_config)
    phenotypes, local_changes = population.subjects()
    layer = skeleton_layer(template, phenotypes, local_changes, wrap_config)
    anny_skins = body_model.rest_skins(phenotypes, local_changes) + layer.ground_offsets[:, None, :]
    skins = layered_skins(anny_skins, layer.wraps, population.tissue_scales, wrap_config)
    return LayeredData(population, body_model.topology(), template, skins, layer, wrap_config)
