/** Rigid alignment (rotation + translation, no scale) of a scan onto a skin of the model,
 * minimizing the sum of squared distances between corresponding vertices (Kabsch). The
 * optimal rotation is found with Horn's closed form (largest eigenvector of a symmetric 4×4
 * matrix, by Jacobi sweeps), which gives the same rotation as Kabsch's SVD and never a
 * reflection. `alignToSkin` sets the height by the soles instead of the centroid, which is how
 * the model places its bodies (see there). */

export interface RigidTransform {
  /** Row-major 3×3 rotation. */
  rotation: Float64Array;
  translation: Float64Array;
}

function centroid(points: Float32Array): Float64Array {
  const c = new Float64Array(3);
  const n = points.length / 3;
  for (let i = 0; i < points.length; i += 3) {
    c[0] += points[i]; c[1] += points[i + 1]; c[2] += points[i + 2];
  }
  c[0] /= n; c[1] /= n; c[2] /= n;
  return c;
}

/** Eigenvector of the largest eigenvalue of a symmetric size×size matrix (row-major; `a` is
 * overwritten), by cyclic Jacobi sweeps. */
export function dominantEigenvector(a: Float64Array, size = 4): Float64Array {
  const v = new Float64Array(size * size);
  for (let i = 0; i < size; i++) v[(size + 1) * i] = 1;
  for (let sweep = 0; sweep < 50; sweep++) {
    let off = 0;
    for (let p = 0; p < size; p++) for (let q = p + 1; q < size; q++) off += a[size * p + q] ** 2;
    if (off < 1e-30) break;
    for (let p = 0; p < size; p++) {
      for (let q = p + 1; q < size; q++) {
        const apq = a[size * p + q];
        if (Math.abs(apq) < 1e-300) continue;
        const theta = (a[size * q + q] - a[size * p + p]) / (2 * apq);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1);
        const s = t * c;
        for (let k = 0; k < size; k++) {
          const akp = a[size * k + p];
          const akq = a[size * k + q];
          a[size * k + p] = c * akp - s * akq;
          a[size * k + q] = s * akp + c * akq;
        }
        for (let k = 0; k < size; k++) {
          const apk = a[size * p + k];
          const aqk = a[size * q + k];
          a[size * p + k] = c * apk - s * aqk;
          a[size * q + k] = s * apk + c * aqk;
        }
        for (let k = 0; k < size; k++) {
          const vkp = v[size * k + p];
          const vkq = v[size * k + q];
          v[size * k + p] = c * vkp - s * vkq;
          v[size * k + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  let best = 0;
  for (let i = 1; i < size; i++) if (a[(size + 1) * i] > a[(size + 1) * best]) best = i;
  return Float64Array.from({ length: size }, (_, k) => v[size * k + best]);
}

/** The rotation and translation taking `source` onto `target` (same vertex order). */
export function kabschTransform(source: Float32Array, target: Float32Array): RigidTransform {
  if (source.length !== target.length) throw new Error('rigid alignment needs corresponding vertices');
  const cs = centroid(source);
  const ct = centroid(target);
  const m = new Float64Array(9); // m[3a+b] = Σ s_a t_b
  for (let i = 0; i < source.length; i += 3) {
    for (let a = 0; a < 3; a++) {
      const s = source[i + a] - cs[a];
      for (let b = 0; b < 3; b++) m[3 * a + b] += s * (target[i + b] - ct[b]);
    }
  }
  const [sxx, sxy, sxz, syx, syy, syz, szx, szy, szz] = m;
  const n = Float64Array.from([
    sxx + syy + szz, syz - szy, szx - sxz, sxy - syx,
    syz - szy, sxx - syy - szz, sxy + syx, szx + sxz,
    szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy,
    sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz,
  ]);
  const [w, x, y, z] = dominantEigenvector(n, 4);
  const rotation = Float64Array.from([
    w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),
    2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
    2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z,
  ]);
  const translation = new Float64Array(3);
  for (let a = 0; a < 3; a++) {
    translation[a] = ct[a] - (rotation[3 * a] * cs[0] + rotation[3 * a + 1] * cs[1] + rotation[3 * a + 2] * cs[2]);
  }
  return { rotation, translation };
}

export function applyRigid(points: Float32Array, transform: RigidTransform): Float32Array {
  const { rotation: r, translation: t } = transform;
  const out = new Float32Array(points.length);
  for (let i = 0; i < points.length; i += 3) {
    const x = points[i], y = points[i + 1], z = points[i + 2];
    out[i] = r[0] * x + r[1] * y + r[2] * z + t[0];
    out[i + 1] = r[3] * x + r[4] * y + r[5] * z + t[1];
    out[i + 2] = r[6] * x + r[7] * y + r[8] * z + t[2];
  }
  return out;
}

/** `source` moved rigidly onto `target`. */
export function alignRigid(source: Float32Array, target: Float32Array): { aligned: Float32Array; transform: RigidTransform } {
  const transform = kabschTransform(source, target);
  return { aligned: applyRigid(source, transform), transform };
}

/** Rotation angle of a row-major 3×3 rotation, in degrees. */
export function rotationDegrees(rotation: ArrayLike<number>): number {
  const cos = Math.min(1, Math.max(-1, (rotation[0] + rotation[4] + rotation[8] - 1) / 2));
  return (Math.acos(cos) * 180) / Math.PI;
}

export const IDENTITY_RIGID: Readonly<RigidTransform> = {
  rotation: Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]), translation: new Float64Array(3),
};

/** `second` after `first`: p ↦ second(first(p)). */
export function composeRigid(second: RigidTransform, first: RigidTransform): RigidTransform {
  const a = second.rotation, b = first.rotation;
  const rotation = new Float64Array(9);
  const translation = Float64Array.from(second.translation);
  for (let i = 0; i < 3; i++) {
    for (let j = 0; j < 3; j++) rotation[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    translation[i] += a[3 * i] * first.translation[0] + a[3 * i + 1] * first.translation[1] + a[3 * i + 2] * first.translation[2];
  }
  return { rotation, translation };
}

/** RMS distance (m) between corresponding vertices. */
export function rmsDistance(a: Float32Array, b: Float32Array): number {
  let sum = 0;
  for (let i = 0; i < a.length; i++) sum += (a[i] - b[i]) ** 2;
  return Math.sqrt(sum / (a.length / 3));
}

/** The points with x negated (a mirror image; vertex labels unchanged). */
export function reflectX(points: Float32Array): Float32Array {
  const out = points.slice();
  for (let i = 0; i < out.length; i += 3) out[i] = -out[i];
  return out;
}

/** The band above a skin's lowest point whose vertices are its soles (m). */
export const SOLE_BAND_M = 0.01;

/** Mean height of the reference's soles and the same mean over `points`, with weights falling
 * from 1 at the reference's lowest point to 0 at SOLE_BAND_M above it. The weights are
 * continuous in the reference, so a reference that moves by a rounding error moves the anchor by
 * as little (no vertex jumps in or out of a hard band). */
function soleHeights(reference: Float32Array, points: Float32Array): { reference: number; points: number } {
  let lowest = Infinity;
  for (let i = 2; i < reference.length; i += 3) lowest = Math.min(lowest, reference[i]);
  let weight = 0, ref = 0, pts = 0;
  for (let i = 2; i < reference.length; i += 3) {
    const w = 1 - (reference[i] - lowest) / SOLE_BAND_M;
    if (w <= 0) continue;
    weight += w;
    ref += w * reference[i];
    pts += w * points[i];
  }
  return { reference: ref / weight, points: pts / weight };
}

/** `source` moved rigidly onto the skin `reference` (z up): the Kabsch rotation, the centroid
 * across (x, y), and the height that puts the source's soles at the reference's. The model
 * stands every body on the ground (its soles near z = 0, whatever its height), so a taller or
 * heavier person's centroid lies above the mean body's: matching centroids along z would sink
 * the scan by centimeters, a placement the model cannot decode, where matching the soles keeps
 * it within a millimeter of the model's frame. */
export function alignToSkin(source: Float32Array, reference: Float32Array): { aligned: Float32Array; transform: RigidTransform } {
  const transform = kabschTransform(source, reference);
  const turned = applyRigid(source, { rotation: transform.rotation, translation: new Float64Array(3) });
  const soles = soleHeights(reference, turned);
  transform.translation[2] = soles.reference - soles.points;
  return { aligned: applyRigid(source, transform), transform };
}
