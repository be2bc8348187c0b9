"""Volumetric deformation transfer on a two-layer sphere, against its known answers."""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from training.data.transfer import SurfaceTransfer, TransferSystem, offset_transfer
from training.geometry import tets
from training.tests.conftest import deformed


def _subjects(sphere_layers):
    skin, wrap, faces, e_mask = sphere_layers
    skeletons = [deformed(wrap, (1.0, 1.0, 1.0)), deformed(wrap, (0.8, 1.1, 1.3))]
    tissues = [deformed(skin, (1.0, 1.0, 1.0)), deformed(skin, (1.25, 1.1, 1.0), bulge=0.3)]
    # Subject s: skeleton s with tissue s. Skin of subject 1 is built over wrap 1.
    skins = np.stack([tissues[0], deformed(tissues[1] / (1.0, 1.0, 1.0), (0.8, 1.1, 1.3))])
    wraps = np.stack(skeletons)
    return skins, wraps, faces, e_mask


def test_identity_transfer_gives_the_subject_back(sphere_layers):
    skins, wraps, faces, e_mask = _subjects(sphere_layers)
    system = TransferSystem(skins.mean(0), wraps.mean(0), faces, e_mask)
    layers = system.layers(skins, wraps)
    for i in range(2):
        np.testing.assert_allclose(system.transfer(layers, i, i), skins[i], atol=1e-9)


def test_sparse_solve_equals_dense_least_squares(sphere_layers):
    skins, wraps, faces, e_mask = _subjects(sphere_layers)
    system = TransferSystem(skins.mean(0), wraps.mean(0), faces, e_mask)
    layers = system.layers(skins, wraps)
    result = system.transfer(layers, 0, 1)
    # Oracle: minimize sum_t vol_t |G_t X - F_t|^2 densely over the free vertices.
    from training.geometry import operators

    mean_points = system.points(skins.mean(0), wraps.mean(0))
    gradient, volumes = operators.gradient_matrix(mean_points, system.tets)
    target = layers.wrap_frames[0] @ layers.frame_free_gradient[1]
    w = system.blend_weight[:, None, None]
    target = w * target + (1 - w) * layers.mean_to_subject[0]
    b = np.swapaxes(target, -1, -2).reshape(-1, 3)
    known = system.points(skins[0], wraps[0])
    sqrt_d = sp.diags(np.sqrt(np.repeat(volumes, 3)))
    a_free = (sqrt_d @ gradient[:, system.free]).toarray()
    rhs = sqrt_d @ (b - gradient[:, system.constrained] @ known[system.constrained])
    dense, *_ = np.linalg.lstsq(a_free, rhs, rcond=None)
    np.testing.assert_allclose(result[system.free[system.skin_free]], dense[system.skin_free], atol=1e-8)


def test_transfer_keeps_tets_positive_and_e_fixed(sphere_layers):
    skins, wraps, faces, e_mask = _subjects(sphere_layers)
    system = TransferSystem(skins.mean(0), wraps.mean(0), faces, e_mask)
    layers = system.layers(skins, wraps)
    for j, i in ((0, 1), (1, 0)):
        skin = system.transfer(layers, j, i)
        np.testing.assert_array_equal(skin[e_mask], skins[j][e_mask])
        volumes = tets.tet_signed_volumes(system.points(skin, wraps[j]), system.tets)
        assert (volumes > 0).all()
        # Away from E the tissue of i is carried over: thickness changes with it.
        assert not np.allclose(skin[~e_mask], skins[j][~e_mask])


def test_baselines_identity(sphere_layers):
    skins, wraps, faces, e_mask = _subjects(sphere_layers)
    surface = SurfaceTransfer(skins.mean(0), faces, e_mask)
    for i in range(2):
        np.testing.assert_allclose(surface.transfer(skins[i], wraps[i], skins[i], wraps[i]),
                                   skins[i], atol=1e-8)
        np.testing.assert_allclose(offset_transfer(skins[i], wraps[i], wraps[i]), skins[i])
