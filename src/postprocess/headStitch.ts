/** Head stitching with differential coordinates (Section 6.5, after Döllinger et al.): after a
 * delta edit the scan's own head is put back and blended into the edited body. Unknowns are
 * the head and a band of `bandHops` rings below it; the vertices just outside stay at the
 * edited body. We solve the graph-Laplacian system
 *   Σ_{j∈N(i)} (x_i − x_j) = Σ_{j∈N(i)} (s_i − s_j)  for every unknown i,
 * s = the scan: the region keeps the scan's differential coordinates, and the displacement
 * x − s is harmonic there, fading from the edited neck into the head (a uniform move of the
 * neck moves the scan's head rigidly along).
 * The matrix is the graph Laplacian restricted to the unknowns (symmetric positive definite
 * since every part touches the fixed ring) and depends on the triangulation only, so it is
 * factorized once per loaded model (envelope Cholesky, envelopeCholesky.ts) and each edit is
 * back-substitution, as the issue asks. The factor is computed here, in the scan worker when a
 * model loads, not shipped: anny's head is dense (4,200 of the 13,348 skin vertices, 4,326
 * unknowns with the band), and its envelope factor has 683,727 float64 entries, 5.5 MB,
 * against the 0.3 MB the 15 MB bundle per sex has left; computing it takes about 0.25 s once
 * (node, female model). */
import { factorEnvelope, solveEnvelope3, type EnvelopeFactor } from './envelopeCholesky';
import { hopDistances, type VertexAdjacency } from './meshTopology';

export interface HeadStitchRegion {
  /** Unknown vertices (head first, then the band). */
  unknowns: Int32Array;
  /** 1 for head vertices among all vertices. */
  head: Uint8Array;
  /** Index into `unknowns` per vertex, or −1. */
  slot: Int32Array;
  /** Cholesky factor of the Laplacian over the unknowns (null when there are none). */
  factor: EnvelopeFactor | null;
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
  const m = unknowns.length;
  const { offsets, neighbors } = adjacency;
  const rowOffsets = new Int32Array(m + 1);
  const columns: number[] = [];
  const diagonal = new Float64Array(m);
  for (let k = 0; k < m; k++) {
    const i = unknowns[k];
    diagonal[k] = offsets[i + 1] - offsets[i];
    for (let e = offsets[i]; e < offsets[i + 1]; e++) if (slot[neighbors[e]] >= 0) columns.push(slot[neighbors[e]]);
    rowOffsets[k + 1] = columns.length;
  }
  const factor = m > 0 ? factorEnvelope({ size: m, diagonal, offsets: rowOffsets, columns: Int32Array.from(columns),
    values: new Float64Array(columns.length).fill(-1) }) : null;
  return { unknowns: Int32Array.from(unknowns), head, slot, factor };
}

export function stitchHead(edited: Float32Array, scan: Float32Array, adjacency: VertexAdjacency, region: HeadStitchRegion): Float32Array {
  const { offsets, neighbors } = adjacency;
  const { unknowns, slot, factor } = region;
  const m = unknowns.length;
  const out = edited.slice();
  if (m === 0 || !factor) return out;
  // Right-hand side per coordinate: the scan's differential coordinates, plus the fixed
  // neighbours' edited positions moved over from the left side.
  const b = [new Float64Array(m), new Float64Array(m), new Float64Array(m)];
  for (let k = 0; k < m; k++) {
    const i = unknowns[k];
    for (let e = offsets[i]; e < offsets[i + 1]; e++) {
      const j = neighbors[e];
      const fixed = slot[j] < 0;
      for (let a = 0; a < 3; a++) {
        b[a][k] += scan[3 * i + a] - scan[3 * j + a];
        if (fixed) b[a][k] += edited[3 * j + a];
      }
    }
  }
  solveEnvelope3(factor, b[0], b[1], b[2]);
  for (let a = 0; a < 3; a++) for (let k = 0; k < m; k++) out[3 * unknowns[k] + a] = b[a][k];
  return out;
}
