"""The layered data set of one sex: subjects with skin, skeleton wrap and bones (Section 3.1).

Assembly only; each step lives in its own module:
  population (skeletal and soft-tissue parameters) -> anny rest bodies (skins, rig) ->
  template reference body -> high-resolution skeleton and wrap on the template ->
  per subject, the template carried to the subject's reference body (skeleton only).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial import cKDTree

from training import body_model, population as population_module
from training.anatomy import carry, skeleton as skeleton_module, wrap as wrap_module
from training.config import PopulationConfig, WrapConfig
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


@dataclasses.dataclass
class SkeletonLayer:
    """Wraps and template-to-subject maps of a batch of bodies (skeletal parameters only)."""

    wraps: np.ndarray  # (B, V, 3)
    affines: np.ndarray  # (B, bones, 3, 4)
    reference_skins: np.ndarray  # (B, V, 3) the skeletons with the reference tissue
    ground_offsets: np.ndarray  # (B, 3) added to anny's frame: the reference body's soles at z = 0


@dataclasses.dataclass
class LayeredData:
    population: population_module.Population
    topology: body_model.Topology
    template: Template
    skins: np.ndarray  # (N, V, 3) each subject's own skin
    layer: SkeletonLayer  # each subject's skeleton layer

    @property
    def wraps(self) -> np.ndarray:
        return self.layer.wraps

    def subject_bones(self, subject: int) -> np.ndarray:
        """High-resolution bone vertices (P, 3) of one subject."""
        return carry.blend_affines(self.template.skeleton.vertices,
                                   self.template.bone_vertex_weights, self.layer.affines[subject])


def inner_skin(config: PopulationConfig, wrap_config: WrapConfig, skin: np.ndarray,
               phenotypes: np.ndarray) -> np.ndarray:
    """The innermost skin of the template skeleton over the soft-tissue distribution.

    Soft tissues differ in where they are thin (a lean body with strong pectorals is not
    inside an average one), so no single body bounds them all. Per vertex, the skin is moved
    inward along its normal by the most that any of `envelope_tissues` tissues drawn from the
    population's distribution (own seed) moves it relative to the reference tissue, widened
    by `envelope_safety` for the tissues the sample misses. Bones and wrap are built under
    this skin, so the tissue of every subject keeps its thickness.

    The reach is measured along the skin's own normals but applied along normals diffused
    over `envelope_normal_smoothing_m`: the reach jumps from vertex to vertex (it is a
    maximum), and moved centimetres along the raw normals the skin folds through itself
    (male upper arm, female breasts), which every surface built under it then inherits.

    (A strict bound, the sum over the linear local-change blend shapes of their most inward
    pull, was tried: it shrinks the chest so far that the wrap's prisms turn into slivers.)
    """
    topology = body_model.topology()
    soft_p, soft_c = population_module.sample_soft_tissues(config, wrap_config.envelope_tissues,
                                                           wrap_config.envelope_seed)
    bodies = population_module.with_soft_tissue(np.repeat(phenotypes, len(soft_p), axis=0),
                                                np.zeros((len(soft_p), 254)), soft_p, soft_c)
    variants = body_model.rest_bodies(*bodies).skin_vertices
    normals = operators.vertex_normals(skin, topology.faces)
    inward = wrap_config.envelope_safety * np.maximum(
        0.0, -np.einsum("bvi,vi->bv", variants - skin, normals)).max(0)
    laplacian = operators.uniform_laplacian(topology.faces, len(skin))
    for _ in range(3):  # widen a little, never below the measured value
        inward = np.maximum(inward, inward - 0.5 * (laplacian @ inward))
    directions = operators.diffused_vertex_normals(skin, topology.faces,
                                                   wrap_config.envelope_normal_smoothing_m)
    return skin - inward[:, None] * directions


def build_template(config: PopulationConfig, wrap_config: WrapConfig = WrapConfig()) -> Template:
    topology = body_model.topology()
    phenotypes, local_changes = population_module.template_parameters(config)
    body = body_model.rest_bodies(phenotypes, local_changes)
    skin = body.skin_vertices[0]
    innermost = inner_skin(config, wrap_config, skin, phenotypes)
    skeleton = skeleton_module.build_skeleton(innermost, topology.faces, body.bone_heads[0],
                                              topology.bone_labels, topology.bone_parents,
                                              config.sex)
    wrap = wrap_module.build_wrap(innermost, topology.faces, skeleton.vertices, skeleton.faces,
                                  topology.e_vertex_mask, wrap_config)
    weights = topology.dense_skinning_weights()
    _, nearest = cKDTree(wrap).query(skeleton.vertices)
    return Template(skin, wrap, body.bone_heads[0], body.bone_poses[0], skeleton, weights,
                    weights[nearest])


def skeleton_layer(template: Template, phenotypes: np.ndarray, local_changes: np.ndarray) -> SkeletonLayer:
    """Skeleton layers of bodies given by their full parameters: the soft-tissue entries are
    replaced by the reference tissue first, so the result depends on the skeleton alone.

    Every body is also stood on the ground: anny places a body by its rig, and the soles of
    our population lie anywhere between z = -0.91 and -0.75 m, 16 cm of placement that a model
    must learn and that it then ties to whatever input correlates with it (an arm-length edit
    moved the whole body 18 mm down). The offset lifts the reference body's lowest point to
    z = 0, so it too depends on the skeleton alone; the subject's own skin gets the same offset
    (``build_layered_data``), which keeps anny's skin-to-skeleton relation."""
    reference = body_model.rest_bodies(*population_module.with_reference_tissue(phenotypes, local_changes))
    offsets = np.zeros((len(reference.skin_vertices), 3))
    offsets[:, 2] = -reference.skin_vertices[:, :, 2].min(1)
    affines = np.stack([
        carry.fit_bone_affines(template.skin, skin, template.skin_weights, template.bone_heads,
                               template.bone_poses, poses)
        for skin, poses in zip(reference.skin_vertices, reference.bone_poses)])
    affines[..., 3] += offsets[:, None, :]  # the skinning weights sum to 1: a pure translation
    wraps = np.stack([carry.blend_affines(template.wrap, template.skin_weights, a) for a in affines])
    return SkeletonLayer(wraps, affines, reference.skin_vertices + offsets[:, None, :], offsets)


def build_layered_data(config: PopulationConfig, wrap_config: WrapConfig = WrapConfig()) -> LayeredData:
    population = population_module.sample_population(config)
    template = build_template(config, wrap_config)
    phenotypes, local_changes = population.subjects()
    layer = skeleton_layer(template, phenotypes, local_changes)
    skins = body_model.rest_bodies(phenotypes, local_changes).skin_vertices + layer.ground_offsets[:, None, :]
    return LayeredData(population, body_model.topology(), template, skins, layer)
