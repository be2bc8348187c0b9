/** The detail step of registration: per-vertex offsets d (rest frame) that take the model's skin
 * the rest of the way onto the scan, smooth over the template's edges:
 *
 *   minimize Σ_v w_v |x_v + d_v − t_v|² + λ Σ_edges |d_i − d_j|² + ε Σ_v |d_v|²
 *
 * i.e. (W + λ L + ε I) d = W (t − x), with L the edge graph's Laplacian, solved for the three
 * coordinates together by conjugate gradients with a Jacobi preconditioner. Where the scan has a
 * hole (w = 0) the offsets fade smoothly from its rim, so the hole takes the model's shape; ε
 * makes the system definite where a whole part has no target and sends its offsets to zero.
 * Each offset is bounded afterwards, so that one stray pair cannot pull a spike. */

export interface DetailSettings {
  /** λ, per unit of target weight: higher follows the scan's noise less and its detail less. */
  smoothness: number;
  /** Largest offset, metres. */
  maxOffsetM: number;
  /** Conjugate-gradient iterations at most, and the relative residual that ends them. */
  maxIterations: number;
  tolerance: number;
  /** ε per unit of target weight, the pull of every offset toward zero (1e-4 unless given). */
  prior?: number;
}

/** λ = 2 averages a vertex's target with its ring's, which on 1 mm of scan noise leaves about a
 * third of it (measured in tests/unit/registration-parts.test.ts); 3 cm is more than a
 * registered model body is off anywhere but less than a stray pair would pull. */
export const DEFAULT_DETAIL: DetailSettings = { smoothness: 2, maxOffsetM: 0.03, maxIterations: 200, tolerance: 1e-4 };

/** The template's edges as adjacency lists (CSR): neighbours of v at offsets[v] … offsets[v + 1] − 1. */
export interface EdgeGraph {
  offsets: Int32Array;
  neighbours: Int32Array;
}

export function edgeGraph(faces: Uint32Array, vertexCount: number): EdgeGraph {
  const seen = new Set<number>();
  const pairs: number[] = [];
  for (let f = 0; f < faces.length; f += 3) {
    for (let k = 0; k < 3; k++) {
      const a = faces[f + k], b = faces[f + ((k + 1) % 3)];
      const key = a < b ? a * vertexCount + b : b * vertexCount + a;
      if (seen.has(key)) continue;
      seen.add(key);
      pairs.push(a, b);
    }
  }
  const degree = new Int32Array(vertexCount + 1);
  for (const v of pairs) degree[v + 1]++;
  for (let v = 0; v < vertexCount; v++) degree[v + 1] += degree[v];
  const offsets = degree.slice();
  const fill = degree.slice(0, vertexCount);
  const neighbours = new Int32Array(pairs.length);
  for (let e = 0; e < pairs.length; e += 2) {
    const a = pairs[e], b = pairs[e + 1];
    neighbours[fill[a]++] = b;
    neighbours[fill[b]++] = a;
  }
  return { offsets, neighbours };
}

export interface DetailResult {
  /** 3 per vertex, metres. */
  offsets: Float32Array;
  iterations: number;
  /** Offsets cut to maxOffsetM. */
  bounded: number;
}

/** The offsets for the model's rest skin `rest`, its targets and weights (unpaired: weight 0).
 * With `normals`, only the part of each residual along the vertex's normal is followed, so the
 * skin moves onto the scan's surface without sliding along it. With `start`, conjugate gradients
 * begin from those offsets instead of zero: a system that changes little from one solve to the
 * next then needs few iterations. */
export function detailOffsets(rest: ArrayLike<number>, graph: EdgeGraph, targets: ArrayLike<number>, weights: ArrayLike<number>,
  settings: DetailSettings = DEFAULT_DETAIL, normals: ArrayLike<number> | null = null,
  start: ArrayLike<number> | null = null): DetailResult {
  const count = rest.length / 3;
  const { offsets: starts, neighbours } = graph;
  let meanWeight = 0, weighted = 0;
  for (let v = 0; v < count; v++) if (weights[v] > 0) { meanWeight += weights[v]; weighted++; }
  meanWeight = weighted > 0 ? meanWeight / weighted : 1;
  const lambda = settings.smoothness * meanWeight;
  const epsilon = (settings.prior ?? 1e-4) * meanWeight;
  const rhs = new Float64Array(3 * count);
  for (let v = 0; v < count; v++) {
    const w = weights[v];
    if (!(w > 0)) continue;
    let rx = targets[3 * v] - rest[3 * v], ry = targets[3 * v + 1] - rest[3 * v + 1], rz = targets[3 * v + 2] - rest[3 * v + 2];
    if (normals) {
      const nx = normals[3 * v], ny = normals[3 * v + 1], nz = normals[3 * v + 2];
      const along = rx * nx + ry * ny + rz * nz;
      rx = along * nx; ry = along * ny; rz = along * nz;
    }
    rhs[3 * v] = w * rx; rhs[3 * v + 1] = w * ry; rhs[3 * v + 2] = w * rz;
  }
  const diagonal = new Float64Array(count);
  for (let v = 0; v < count; v++) diagonal[v] = (weights[v] > 0 ? weights[v] : 0) + lambda * (starts[v + 1] - starts[v]) + epsilon;
  const apply = (x: Float64Array, out: Float64Array): void => {
    for (let v = 0; v < count; v++) {
      const d = diagonal[v];
      let sx = d * x[3 * v], sy = d * x[3 * v + 1], sz = d * x[3 * v + 2];
      for (let e = starts[v]; e < starts[v + 1]; e++) {
        const u = 3 * neighbours[e];
        sx -= lambda * x[u]; sy -= lambda * x[u + 1]; sz -= lambda * x[u + 2];
      }
      out[3 * v] = sx; out[3 * v + 1] = sy; out[3 * v + 2] = sz;
    }
  };
  const x = new Float64Array(3 * count);
  const r = rhs.slice();
  if (start) {
    for (let i = 0; i < x.length; i++) x[i] = start[i];
    const ax = new Float64Array(3 * count);
    apply(x, ax);
    for (let i = 0; i < r.length; i++) r[i] -= ax[i];
  }
  const z = new Float64Array(3 * count);
  const precondition = (): void => {
    for (let i = 0; i < z.length; i++) z[i] = r[i] / diagonal[(i / 3) | 0];
  };
  precondition();
  const p = z.slice();
  const q = new Float64Array(3 * count);
  let rz = 0, norm0 = 0;
  for (let i = 0; i < r.length; i++) { rz += r[i] * z[i]; norm0 += r[i] * r[i]; }
  let iterations = 0;
  if (norm0 > 0) {
    const stop = settings.tolerance * settings.tolerance * norm0;
    for (; iterations < settings.maxIterations; iterations++) {
      apply(p, q);
      let pq = 0;
      for (let i = 0; i < p.length; i++) pq += p[i] * q[i];
      if (!(pq > 0)) break;
      const alpha = rz / pq;
      let norm = 0;
      for (let i = 0; i < x.length; i++) {
        x[i] += alpha * p[i];
        r[i] -= alpha * q[i];
        norm += r[i] * r[i];
      }
      if (norm < stop) { iterations++; break; }
      precondition();
      let next = 0;
      for (let i = 0; i < r.length; i++) next += r[i] * z[i];
      const beta = next / rz;
      rz = next;
      for (let i = 0; i < p.length; i++) p[i] = z[i] + beta * p[i];
    }
  }
  const offsets = new Float32Array(3 * count);
  let bounded = 0;
  for (let v = 0; v < count; v++) {
    const length = Math.hypot(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
    const scale = length > settings.maxOffsetM ? settings.maxOffsetM / length : 1;
    if (scale < 1) bounded++;
    offsets[3 * v] = scale * x[3 * v];
    offsets[3 * v + 1] = scale * x[3 * v + 1];
    offsets[3 * v + 2] = scale * x[3 * v + 2];
  }
  return { offsets, iterations, bounded };
}
