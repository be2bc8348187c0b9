/** The triharmonic RBF space warp of the paper's Section 5.3, which carries the template's
 * high-resolution bones into a decoded skeleton wrap. The system matrix depends only on the
 * template wrap, so the bundle ships its LU factors (scipy.linalg.lu_factor layout); a new
 * wrap costs one permutation + forward + back substitution per coordinate, then the warp is
 * evaluated at every bone vertex:
 *   x' = x + sum_k w_k |x - c_k|^3 + a_0 + a_1 x + a_2 y + a_3 z. */
import { decodeFloat32, decodeFloat64, decodeInt32 } from '../io/base64';
import { validateRbfWarpInput } from '../postprocess/collisionInput';

export interface RbfSystem {
  centerCount: number;
  /** Indices of the centers into the wrap (K). */
  centers: Int32Array;
  /** Center positions on the template wrap, flat 3K, meters. */
  templateCenters: Float32Array;
  /** (K+4)^2 LU factors, row-major: unit-lower L strictly below the diagonal, U on and above
   * (float64 in the bundle: the r^3 system's condition number is ~1e6). */
  lu: Float64Array | Float32Array;
  /** LAPACK-style 0-based pivots: row i was swapped with row pivots[i], applied for i = 0..n-1. */
  pivots: Int32Array;
  /** The whole template wrap (flat 3V) the centers were drawn from, for the residual of the
   * warp at the wrap's own vertices (boneEmbedding.ts); null in bundles without it. */
  templateWrap: Float32Array | null;
}

/** Solves A x = b in place for one right-hand side from the LU factors (float64 arithmetic). */
export function luSolveInPlace(lu: Float64Array | Float32Array, pivots: Int32Array, b: Float64Array): Float64Array {
  const n = b.length;
  for (let i = 0; i < n; i++) {
    const p = pivots[i];
    if (p !== i) {
      const t = b[i];
      b[i] = b[p];
      b[p] = t;
    }
  }
  for (let i = 1; i < n; i++) {
    let s = b[i];
    const row = i * n;
    for (let j = 0; j < i; j++) s -= lu[row + j] * b[j];
    b[i] = s;
  }
  for (let i = n - 1; i >= 0; i--) {
    let s = b[i];
    const row = i * n;
    for (let j = i + 1; j < n; j++) s -= lu[row + j] * b[j];
    b[i] = s / lu[row + i];
  }
  return b;
}

/** Warp coefficients for a decoded wrap: per coordinate, K kernel weights then 4 polynomial
 * terms [1, x, y, z]; laid out as coefficients[c * (K + 4) + i]. */
export function rbfCoefficients(system: RbfSystem, wrap: Float32Array): Float64Array {
  const k = system.centerCount;
  const n = k + 4;
  const coefficients = new Float64Array(3 * n);
  for (let c = 0; c < 3; c++) {
    const rhs = coefficients.subarray(c * n, (c + 1) * n);
    for (let i = 0; i < k; i++) {
      rhs[i] = wrap[3 * system.centers[i] + c] - system.templateCenters[3 * i + c];
    }
    luSolveInPlace(system.lu, system.pivots, rhs);
  }
  return coefficients;
}

/** An evaluator of the warp: the TypeScript reference below, or the WebAssembly build
 * (src/wasm/rbfWarpWasm.ts), which gives the same bits; src/wasm/kernelBackend.ts chooses. */
export interface PointWarpKernel {
  warp(system: RbfSystem, coefficients: Float64Array, points: Float32Array, out: Float32Array): Float32Array;
}

export const REFERENCE_POINT_WARP: PointWarpKernel = {
  warp: (system, coefficients, points, out) => warpPointsReference(system, coefficients, points, out),
};

/** Applies the warp to template points (flat 3P), writing the warped points into `out`, with
 * `kernel` (by default the TypeScript reference). */
export function warpPoints(system: RbfSystem, coefficients: Float64Array, points: Float32Array,
  out: Float32Array = new Float32Array(points.length), kernel: PointWarpKernel = REFERENCE_POINT_WARP): Float32Array {
  return kernel.warp(system, coefficients, points, out);
}

/** The warp in TypeScript: the oracle of the WebAssembly kernel, and its fallback. Throws a
 * CollisionInputError (src/postprocess/collisionInput.ts) for arrays it cannot run on, as the
 * kernel does. */
export function warpPointsReference(system: RbfSystem, coefficients: Float64Array, points: Float32Array,
  out: Float32Array = new Float32Array(points.length)): Float32Array {
  validateRbfWarpInput(system, coefficients, points, out);
  const k = system.centerCount;
  const n = k + 4;
  const centers = system.templateCenters;
  const wx = coefficients.subarray(0, n);
  const wy = coefficients.subarray(n, 2 * n);
  const wz = coefficients.subarray(2 * n, 3 * n);
  for (let p = 0; p < points.length; p += 3) {
    const x = points[p];
    const y = points[p + 1];
    const z = points[p + 2];
    let dx = wx[k] + wx[k + 1] * x + wx[k + 2] * y + wx[k + 3] * z;
    let dy = wy[k] + wy[k + 1] * x + wy[k + 2] * y + wy[k + 3] * z;
    let dz = wz[k] + wz[k + 1] * x + wz[k + 2] * y + wz[k + 3] * z;
    for (let i = 0; i < k; i++) {
      const ex = x - centers[3 * i];
      const ey = y - centers[3 * i + 1];
      const ez = z - centers[3 * i + 2];
      const r2 = ex * ex + ey * ey + ez * ez;
      const r3 = r2 * Math.sqrt(r2);
      dx += wx[i] * r3;
      dy += wy[i] * r3;
      dz += wz[i] * r3;
    }
    out[p] = x + dx;
    out[p + 1] = y + dy;
    out[p + 2] = z + dz;
  }
  return out;
}

/** The bundle's rbf.json. */
export interface RbfJson {
  kernel: string;
  center_count: number;
  centers_i32_base64: string;
  template_centers_f32_base64: string;
  system_size: number;
  /** One of the two: float64 factors (what training writes) or float32 ones. */
  lu_f64_base64?: string;
  lu_f32_base64?: string;
  pivots_i32_base64: string;
  wrap_vertex_count?: number;
  template_wrap_f32_base64?: string;
  test?: { wrap_f32_base64: string; bone_indices: number[]; expected_f32_base64: string };
}

/** The system of an rbf.json (typed arrays decoded from base64). */
export function parseRbfSystem(json: RbfJson): RbfSystem {
  const lu = json.lu_f64_base64 ? decodeFloat64(json.lu_f64_base64)
    : json.lu_f32_base64 ? decodeFloat32(json.lu_f32_base64) : null;
  if (!lu) throw new Error('rbf.json holds no LU factors (lu_f64_base64)');
  const system: RbfSystem = {
    centerCount: json.center_count,
    centers: decodeInt32(json.centers_i32_base64),
    templateCenters: decodeFloat32(json.template_centers_f32_base64),
    lu,
    pivots: decodeInt32(json.pivots_i32_base64),
    templateWrap: json.template_wrap_f32_base64 ? decodeFloat32(json.template_wrap_f32_base64) : null,
  };
  const n = json.center_count + 4;
  if (json.system_size !== n || lu.length !== n * n || system.pivots.length !== n || system.centers.length !== json.center_count) {
    throw new Error(`rbf.json: factors, pivots or centers do not match system_size ${json.system_size}`);
  }
  if (system.templateWrap && system.templateWrap.length !== 3 * (json.wrap_vertex_count ?? -1)) {
    throw new Error(`rbf.json: the template wrap holds ${system.templateWrap.length / 3} vertices, wrap_vertex_count ${json.wrap_vertex_count}`);
  }
  return system;
}
