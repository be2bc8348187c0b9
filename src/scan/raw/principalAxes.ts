/** The principal axes of a point set: the eigenvectors of its covariance, longest first, by
 * Jacobi sweeps on the 3×3 matrix. */

export interface PrincipalAxes {
  centre: Float64Array;
  /** Unit axes, longest spread first. */
  axes: [Float64Array, Float64Array, Float64Array];
  /** Variance along each axis, same order. */
  variances: Float64Array;
}

export function symmetricEigen3(input: Float64Array): { values: Float64Array; vectors: Float64Array[] } {
  const a = Float64Array.from(input);
  const v = Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]);
  for (let sweep = 0; sweep < 50; sweep++) {
    const off = a[1] ** 2 + a[2] ** 2 + a[5] ** 2;
    if (off < 1e-30 * (a[0] ** 2 + a[4] ** 2 + a[8] ** 2 + 1e-300)) break;
    for (let p = 0; p < 3; p++) {
      for (let q = p + 1; q < 3; q++) {
        const apq = a[3 * p + q];
        if (Math.abs(apq) < 1e-300) continue;
        const theta = (a[3 * q + q] - a[3 * p + p]) / (2 * apq);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1);
        const s = t * c;
        for (let k = 0; k < 3; k++) {
          const akp = a[3 * k + p], akq = a[3 * k + q];
          a[3 * k + p] = c * akp - s * akq;
          a[3 * k + q] = s * akp + c * akq;
        }
        for (let k = 0; k < 3; k++) {
          const apk = a[3 * p + k], aqk = a[3 * q + k];
          a[3 * p + k] = c * apk - s * aqk;
          a[3 * q + k] = s * apk + c * aqk;
        }
        for (let k = 0; k < 3; k++) {
          const vkp = v[3 * k + p], vkq = v[3 * k + q];
          v[3 * k + p] = c * vkp - s * vkq;
          v[3 * k + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  const order = [0, 1, 2].sort((i, j) => a[4 * j] - a[4 * i]);
  return {
    values: Float64Array.from(order, (i) => a[4 * i]),
    vectors: order.map((i) => Float64Array.from([v[i], v[3 + i], v[6 + i]])),
  };
}

/** Principal axes of the points listed in `indices` (all points when null). */
export function principalAxes(points: Float32Array | Float64Array, indices: ArrayLike<number> | null = null): PrincipalAxes {
  const count = indices ? indices.length : points.length / 3;
  const at = (i: number): number => 3 * (indices ? indices[i] : i);
  const centre = new Float64Array(3);
  for (let i = 0; i < count; i++) for (let k = 0; k < 3; k++) centre[k] += points[at(i) + k];
  for (let k = 0; k < 3; k++) centre[k] /= Math.max(count, 1);
  const cov = new Float64Array(9);
  for (let i = 0; i < count; i++) {
    const p = at(i);
    const d0 = points[p] - centre[0], d1 = points[p + 1] - centre[1], d2 = points[p + 2] - centre[2];
    cov[0] += d0 * d0; cov[1] += d0 * d1; cov[2] += d0 * d2;
    cov[4] += d1 * d1; cov[5] += d1 * d2; cov[8] += d2 * d2;
  }
  cov[3] = cov[1]; cov[6] = cov[2]; cov[7] = cov[5];
  for (let k = 0; k < 9; k++) cov[k] /= Math.max(count, 1);
  const { values, vectors } = symmetricEigen3(cov);
  return { centre, axes: [vectors[0], vectors[1], vectors[2]], variances: values };
}

export const dot3 = (a: ArrayLike<number>, b: ArrayLike<number>): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

export const cross3 = (a: ArrayLike<number>, b: ArrayLike<number>): Float64Array =>
  Float64Array.from([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]);

export function normalize3(a: ArrayLike<number>): Float64Array {
  const n = Math.hypot(a[0], a[1], a[2]) || 1;
  return Float64Array.from([a[0] / n, a[1] / n, a[2] / n]);
}

/** The value below which `fraction` of the values lie (values are copied, not reordered). */
export function quantile(values: Float64Array, fraction: number): number {
  const sorted = Float64Array.from(values).sort();
  if (sorted.length === 0) return NaN;
  const at = Math.min(sorted.length - 1, Math.max(0, Math.round(fraction * (sorted.length - 1))));
  return sorted[at];
}
