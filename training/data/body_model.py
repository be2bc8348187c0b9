"""The anny body model as this project uses it: one topology, rest-pose skins and rig, regions.

The skin is anny's triangulated body surface without eyes and tongue (13,348 vertices,
26,692 faces, watertight, genus 0). Region E (head, hands, feet) comes from anny's UV
segmentation; the skeleton layer does not model it, as in the paper (Section 3.1).
"""
from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterator

import numpy as np
import torch

TOPOLOGY = "anny-noeyes-notongue"
SEX_TO_GENDER = {"male": 0.0, "female": 1.0}
# Segmentation labels whose faces form region E (eye and mouth cavities belong to the head).
E_SEGMENTS = ("head", "hand.L", "hand.R", "foot.L", "foot.R", "eye_cavity.L", "eye_cavity.R",
              "mouth_cavity", "eye_back.L", "eye_back.R", "eye_front.L", "eye_front.R", "tongue")
# Bones (anny's label prefixes) of the body's regions: where a measurement's edit may change
# shape (model/edit_directions.py) and which rows an arm-length input moves.
ARM_BONES = ("upperarm", "lowerarm", "wrist", "finger", "metacarpal")
LEG_BONES = ("upperleg", "lowerleg", "foot", "toe")
TORSO_BONES = ("root", "pelvis", "spine", "neck", "clavicle", "shoulder")


@dataclasses.dataclass(frozen=True)
class RestBodies:
    """A batch of rest-pose bodies: skins (B, V, 3) and rig joints (B, bones, 3), meters."""

    skin_vertices: np.ndarray
    bone_heads: np.ndarray
    bone_poses: np.ndarray  # (B, bones, 4, 4) rest bone frames

    def __len__(self) -> int:
        return len(self.skin_vertices)


@functools.lru_cache(maxsize=1)
def anny_model():
    """The anny model (float64). The first build on a machine takes about a minute (cached)."""
    import anny

    model = anny.Anny(topology=TOPOLOGY, local_changes="default")
    model.eval()
    return model


@functools.lru_cache(maxsize=1)
def topology() -> "Topology":
    model = anny_model()
    faces = model.faces.numpy().astype(np.int64)
    parents = [int(p) for p in model.bone_parents]
    return Topology(
        faces=faces,
        bone_labels=list(model.bone_labels),
        bone_parents=parents,
        vertex_bone_indices=model.vertex_bone_indices.numpy().astype(np.int64),
        vertex_bone_weights=model.vertex_bone_weights.numpy().astype(np.float64),
        e_vertex_mask=_e_vertex_mask(model, faces),
        phenotype_labels=list(model.phenotype_labels),
        local_change_labels=list(model.local_change_labels),
    )


@dataclasses.dataclass(frozen=True)
class Topology:
    """What every body of the model shares: faces, skinning, region E, parameter names."""

    faces: np.ndarray  # (F, 3) int64
    bone_labels: list[str]
    bone_parents: list[int]
    vertex_bone_indices: np.ndarray  # (V, 9)
    vertex_bone_weights: np.ndarray  # (V, 9)
    e_vertex_mask: np.ndarray  # (V,) bool: head, hands, feet
    phenotype_labels: list[str]
    local_change_labels: list[str]

    @property
    def vertex_count(self) -> int:
        return len(self.vertex_bone_indices)

    def dense_skinning_weights(self) -> np.ndarray:
        """(V, bones) skinning weights."""
        dense = np.zeros((self.vertex_count, len(self.bone_labels)))
        np.add.at(dense, (np.arange(self.vertex_count)[:, None], self.vertex_bone_indices),
                  self.vertex_bone_weights)
        return dense


def _e_vertex_mask(model, faces: np.ndarray) -> np.ndarray:
    from anny.face_segmentation import get_face_segmentation_mask

    e_faces = get_face_segmentation_mask(model, E_SEGMENTS).numpy()
    mask = np.zeros(model.template_vertices.shape[0], dtype=bool)
    mask[faces[e_faces].ravel()] = True
    return mask


def rest_bodies(phenotypes: np.ndarray, local_changes: np.ndarray, batch: int = 32) -> RestBodies:
    """Rest-pose skins and rig of bodies given full parameter arrays.

    phenotypes: (B, 6) in anny's phenotype order; local_changes: (B, 254) in anny's order.
    """
    model = anny_model()
    skins, heads, poses = [], [], []
    with torch.no_grad():
        for coefficients in _coefficient_batches(phenotypes, local_changes, batch):
            rest = model.get_rest_model(coefficients)
            skins.append(rest["rest_vertices"].numpy())
            heads.append(rest["rest_bone_heads"].numpy())
            poses.append(rest["rest_bone_poses"].numpy())
    return RestBodies(np.concatenate(skins), np.concatenate(heads), np.concatenate(poses))


def rest_skin_batches(phenotypes: np.ndarray, local_changes: np.ndarray, batch: int = 32) -> Iterator[np.ndarray]:
    """Rest-pose skins (b, V, 3) of bodies, `batch` at a time and without the rig: what the BMI
    strata and the envelopes draw by the thousand (the rig's bone frames would cost a fifth
    more, and one array of all the bodies a tenth). The vertices are rest_bodies', bit for bit."""
    model = anny_model()
    for coefficients in _coefficient_batches(phenotypes, local_changes, batch):
        with torch.no_grad():  # never held across a yield: it would switch autograd off for the caller
            vertices = model.get_rest_vertices(coefficients).numpy()
        yield vertices


def rest_skins(phenotypes: np.ndarray, local_changes: np.ndarray, batch: int = 32) -> np.ndarray:
    """Rest-pose skins (B, V, 3) of bodies, without the rig (rest_skin_batches)."""
    return np.concatenate(list(rest_skin_batches(phenotypes, local_changes, batch)))


def _coefficient_batches(phenotypes: np.ndarray, local_changes: np.ndarray, batch: int) -> Iterator[torch.Tensor]:
    """anny's blendshape coefficients of the bodies, `batch` at a time (anny's blendshape sum is
    one matrix product per batch; every caller batches alike, so their vertices agree bit for bit)."""
    model = anny_model()
    for start in range(0, len(phenotypes), batch):
        p = torch.as_tensor(phenotypes[start:start + batch], dtype=torch.float64)
        c = torch.as_tensor(local_changes[start:start + batch], dtype=torch.float64)
        with torch.no_grad():
            coefficients = model._get_phenotype_blendshape_coefficients(p, c, torch.zeros((len(p), 0), dtype=torch.float64))
        yield coefficients


def region_membership(bone_indices: np.ndarray, bone_weights: np.ndarray, bone_labels: list[str],
                      prefixes: tuple[str, ...]) -> np.ndarray:
    """(V,) in [0, 1]: the skinning weight each vertex gives to the bones of a region."""
    in_region = np.array([label.startswith(prefixes) for label in bone_labels])
    return np.clip((bone_weights * in_region[bone_indices]).sum(1), 0.0, 1.0)
