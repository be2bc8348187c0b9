"""Triharmonic RBF warp (Section 5.3): carries the template's high-res bones into any wrap.

The warp is f(p) = p + Σ_k w_k |p - c_k|³ + a_0 + a_1 x + a_2 y + a_3 z, with centers c_k a
farthest-point subset of the template's wrap outside region E. For a decoded wrap, the weights solve

    [Φ  P] [w]   [d]
    [Pᵀ 0] [a] = [0],   Φ_jk = |c_j - c_k|³,  P_k = [1, c_k],  d_k = wrap[center_k] - c_k,

one right-hand side per coordinate. The matrix depends only on the template, so it is
LU-factorized once here and the browser does permutation + two triangular solves per decode.
Coordinates stay in meters; the factors travel as float64, since r³ spans six decades.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg


@dataclasses.dataclass(frozen=True)
class RbfSystem:
    center_ids: np.ndarray  # (K,) int64 into the full wrap
    centers: np.ndarray  # (K, 3) m, template wrap at center_ids
    lu: np.ndarray  # (K + 4, K + 4) float64, scipy.linalg.lu_factor layout
    pivots: np.ndarray  # (K + 4,) int32, LAPACK 0-based row swaps in order

    def weights(self, wrap: np.ndarray) -> np.ndarray:
        """(K + 4, 3): [w; a] for a full wrap (V, 3) m."""
        d = wrap[self.center_ids] - self.centers
        rhs = np.vstack([d, np.zeros((4, 3))])
        return scipy.linalg.lu_solve((self.lu, self.pivots), rhs)

    def warp(self, points: np.ndarray, wrap: np.ndarray, chunk: int = 8192) -> np.ndarray:
        """points (P, 3) m, given in the template, carried into ``wrap`` (V, 3) m."""
        coefficients = self.weights(wrap)
        w, a = coefficients[:-4], coefficients[-4:]
        out = np.empty_like(points, dtype=np.float64)
        for start in range(0, len(points), chunk):
            p = points[start:start + chunk].astype(np.float64)
            r = np.linalg.norm(p[:, None] - self.centers[None], axis=-1)
            out[start:start + chunk] = p + (r ** 3) @ w + a[0] + p @ a[1:]
        return out


def farthest_points(points: np.ndarray, count: int, start: int = 0) -> np.ndarray:
    """Greedy farthest-point sample of ``count`` row ids (deterministic from ``start``)."""
    chosen = [start]
    distance = np.linalg.norm(points - points[start], axis=1)
    for _ in range(count - 1):
        nxt = int(distance.argmax())
        chosen.append(nxt)
        distance = np.minimum(distance, np.linalg.norm(points - points[nxt], axis=1))
    return np.array(chosen, np.int64)


def build_rbf_system(template_wrap: np.ndarray, centers: int = 400,
                     candidates: np.ndarray | None = None) -> RbfSystem:
    """candidates: the wrap vertices centers may be drawn from. The export passes the decoded
    wrap outside region E: inside E the wrap follows the skin, so a center there would carry
    soft-tissue changes into the skull, hand and foot bones; from outside E the bones depend
    on the skeleton code alone."""
    pool = np.arange(len(template_wrap)) if candidates is None else np.asarray(candidates)
    ids = pool[farthest_points(np.asarray(template_wrap, np.float64)[pool], centers)]
    c = np.asarray(template_wrap, np.float64)[ids]
    k = len(c)
    a = np.zeros((k + 4, k + 4))
    a[:k, :k] = np.linalg.norm(c[:, None] - c[None], axis=-1) ** 3
    poly = np.hstack([np.ones((k, 1)), c])
    a[:k, k:] = poly
    a[k:, :k] = poly.T
    lu, piv = scipy.linalg.lu_factor(a)
    return RbfSystem(ids, c, lu, piv.astype(np.int32))
