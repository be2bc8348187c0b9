"""The global baseline of the locality test: PCA of the samples plus a linear regression from
the seven measurements to the PCA coefficients (the bodyvisualizer approach). Every change of a
measurement moves the whole body along the same global directions."""
from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class PcaRegression:
    mean: np.ndarray  # (D,)
    basis: np.ndarray  # (C, D) orthonormal rows
    coefficients_from_measurements: np.ndarray  # (8, C): rows [1, m_1..m_7]

    def displacement(self, measurement_change: np.ndarray) -> np.ndarray:
        """(D,) shape change for a change of the 7 measurements (m)."""
        return (measurement_change @ self.coefficients_from_measurements[1:]) @ self.basis


def fit_pca_regression(samples: np.ndarray, measurements: np.ndarray, components: int = 64) -> PcaRegression:
    """samples (S, D) flattened vertices, measurements (S, 7) m."""
    x = samples.astype(np.float64)
    mean = x.mean(0)
    centred = x - mean
    gram = centred @ centred.T  # (S, S): cheaper than the (D, D) covariance for S << D
    values, vectors = np.linalg.eigh(gram)
    order = np.argsort(values)[::-1][:components]
    basis = (vectors[:, order].T @ centred) / np.sqrt(np.maximum(values[order], 1e-30))[:, None]
    coefficients = centred @ basis.T
    design = np.hstack([np.ones((len(x), 1)), measurements])
    solution, *_ = np.linalg.lstsq(design, coefficients, rcond=None)
    return PcaRegression(mean, basis, solution)
