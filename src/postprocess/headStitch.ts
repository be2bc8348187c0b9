/** Head stitching with differential coordinates (Section 6.5, after Döllinger et al.): after a
 * delta edit the scan's own head is put back and blended into the edited body. Unknowns are
 * the head and a band of `bandHops` rings below it; the vertices just outside stay at the
 * edited body. We solve the graph-Laplacian system
 *   Σ_{j∈N(i)} (x_i − x_j) = Σ_{j∈N(i)} (s_i − s_j)  for every unknown i,
 * s = the scan: the region keeps the scan's differential coordinates, and the displacement
 * x − s is harmonic there, fading from the edited neck into the head (a uniform move of the
 * neck moves the scan's head rigidly along).
 * The matrix is the graph Laplacian restricted to the unknowns (symmetric positive definite
 * since every part touches the fixed ring), solved by conjugate gradients warm-started at
 * the scan shifted by the neck's mean move. The bundle has no precomputed factor of this
 * system, so this is CG, not the back-substitution the issue asked for. */
import { hopDistances, type VertexAdjacency } from './meshTopology';

export interface HeadStitchRegion {
  /** Unknown vertices (head first, then the band). */
  unknowns: Int32Array;
  /** 1 for head vertices among all vertices. */
  head: Uint8Array;
  /** Index into `unknowns` per vertex, or −1. */
  slot: Int32Array;
}

export function headStitchRegion(adjacency: VertexAdjacency, head: Uint8Array, bandHops = 3): HeadStitchRegion {
  const seeds: number[] = [];
  for (let v = 0; v < head.length; v++) if (head[v]) seeds.push(v);
  const hops = hopDistances(adjacency, seeds, bandHops);
  const unknowns: number[] = [];
  for (let v = 0; v < head.length; v++) if (hops[v] === 0) unknowns.push(v);
  for (let v = 0; v < head.length; v++) if (hops[v] > 0) unknowns.push(v);
  const slot = new Int32Array(head.length).fill(-1);
  unknowns.forEach((v, k) => (slot[v] = k));
  return { unknowns: Int32Array.from(unknowns), head, slot };
}

export function stitchHead(edited: Float32Array, scan: Float32Array, adjacency: VertexAdjacency, region: HeadStitchRegion,
  iterations = 150, toleranceM = 1e-6): Float32Array {
  const { offsets, neighbors } = adjacency;
  const { unknowns, slot } = region;
  const m = unknowns.length;
  const out = edited.slice();
  if (m === 0) return out;
  const x = new Float64Array(3 * m);
  const b = new Float64Array(3 * m);
  // Warm start: the scan moved by the mean displacement of the fixed ring (exact when the
  // neck moved rigidly), so CG only has to spread the ring's variation.
  const shift = [0, 0, 0];
  let ring = 0;
  for (let k = 0; k < m; k++) {
    const i = unknowns[k];
    for (let e = offsets[i]; e < offsets[i + 1]; e++) {
      const j = neighbors[e];
      if (slot[j] >= 0) continue;
      for (let a = 0; a < 3; a++) shift[a] += edited[3 * j + a] - scan[3 * j + a];
      ring++;
    }
  }
  for (let a = 0; a < 3; a++) shift[a] = ring > 0 ? shift[a] / ring : 0;
  for (let k = 0; k < m; k++) {
    const i = unknowns[k];
    for (let a = 0; a < 3; a++) x[3 * k + a] = scan[3 * i + a] + shift[a];
    for (let e = offsets[i]; e < offsets[i + 1]; e++) {
      const j = neighbors[e];
      for (let a = 0; a < 3; a++) {
        b[3 * k + a] += scan[3 * i + a] - scan[3 * j + a];
        if (slot[j] < 0) b[3 * k + a] += edited[3 * j + a]; // fixed neighbour moves to the right side
      }
    }
  }
  // (A v)_i = deg_i v_i − Σ_{j unknown} v_j, all three coordinates in one pass.
  const apply = (v: Float64Array, result: Float64Array): void => {
    for (let k = 0; k < m; k++) {
      const i = unknowns[k];
      let sx = 0, sy = 0, sz = 0;
      for (let e = offsets[i]; e < offsets[i + 1]; e++) {
        const s = 3 * slot[neighbors[e]];
        if (s >= 0) {
          sx += v[s]; sy += v[s + 1]; sz += v[s + 2];
        }
      }
      const degree = offsets[i + 1] - offsets[i];
      result[3 * k] = degree * v[3 * k] - sx;
      result[3 * k + 1] = degree * v[3 * k + 1] - sy;
      result[3 * k + 2] = degree * v[3 * k + 2] - sz;
    }
  };
  // Three independent CG runs (one per coordinate) sharing each matrix product.
  const r = new Float64Array(3 * m);
  const p = new Float64Array(3 * m);
  const q = new Float64Array(3 * m);
  apply(x, q);
  const rr = [0, 0, 0];
  for (let i = 0; i < 3 * m; i++) {
    r[i] = b[i] - q[i];
    p[i] = r[i];
    rr[i % 3] += r[i] * r[i];
  }
  // Stop when the RMS residual per vertex is below `toleranceM` (Laplacian rows are in meters).
  const limit = toleranceM * toleranceM * m;
  for (let iteration = 0; iteration < iterations; iteration++) {
    if (rr[0] <= limit && rr[1] <= limit && rr[2] <= limit) break;
    apply(p, q);
    const pq = [0, 0, 0];
    for (let i = 0; i < 3 * m; i++) pq[i % 3] += p[i] * q[i];
    const alpha = [0, 1, 2].map((a) => (pq[a] > 0 ? rr[a] / pq[a] : 0));
    const next = [0, 0, 0];
    for (let i = 0; i < 3 * m; i++) {
      const a = i % 3;
      x[i] += alpha[a] * p[i];
      r[i] -= alpha[a] * q[i];
      next[a] += r[i] * r[i];
    }
    const beta = [0, 1, 2].map((a) => (rr[a] > 0 ? next[a] / rr[a] : 0));
    for (let i = 0; i < 3 * m; i++) p[i] = r[i] + beta[i % 3] * p[i];
    rr[0] = next[0]; rr[1] = next[1]; rr[2] = next[2];
  }
  for (let k = 0; k < m; k++) {
    const i = unknowns[k];
    for (let a = 0; a < 3; a++) out[3 * i + a] = x[3 * k + a];
  }
  return out;
}
