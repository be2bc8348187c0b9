/** Rigid alignment (rotation + translation, no scale) of a scan onto the model's mean skin,
 * minimizing the sum of squared distances between corresponding vertices (Kabsch). The
 * optimal rotation is found with Horn's closed form (largest eigenvector of a symmetric 4×4
 * matrix, by Jacobi sweeps), which gives the same rotation as Kabsch's SVD and never a
 * reflection. */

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

/** Eigenvector of the largest eigenvalue of a symmetric 4×4 matrix (row-major, modified). */
function dominantEigenvector(a: Float64Array): Float64Array {
  const v = new Float64Array(16);
  for (let i = 0; i < 4; i++) v[5 * i] = 1;
  for (let sweep = 0; sweep < 50; sweep++) {
    let off = 0;
    for (let p = 0; p < 4; p++) for (let q = p + 1; q < 4; q++) off += a[4 * p + q] ** 2;
    if (off < 1e-30) break;
    for (let p = 0; p < 4; p++) {
      for (let q = p + 1; q < 4; q++) {
        const apq = a[4 * p + q];
        if (Math.abs(apq) < 1e-300) continue;
        const theta = (a[4 * q + q] - a[4 * p + p]) / (2 * apq);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1);
        const s = t * c;
        for (let k = 0; k < 4; k++) {
          const akp = a[4 * k + p];
          const akq = a[4 * k + q];
          a[4 * k + p] = c * akp - s * akq;
          a[4 * k + q] = s * akp + c * akq;
        }
        for (let k = 0; k < 4; k++) {
          const apk = a[4 * p + k];
          const aqk = a[4 * q + k];
          a[4 * p + k] = c * apk - s * aqk;
          a[4 * q + k] = s * apk + c * aqk;
        }
        for (let k = 0; k < 4; k++) {
          const vkp = v[4 * k + p];
          const vkq = v[4 * k + q];
          v[4 * k + p] = c * vkp - s * vkq;
          v[4 * k + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  let best = 0;
  for (let i = 1; i < 4; i++) if (a[5 * i] > a[5 * best]) best = i;
  return Float64Array.from([v[best], v[4 + best], v[8 + best], v[12 + best]]);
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
  const [w, x, y, z] = dominantEigenvector(n);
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
