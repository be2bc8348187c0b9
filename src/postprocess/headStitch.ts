/** Head stitching with differential coordinates (Section 6.5, after Döllinger et al.): after a
 * delta edit the scan's own head is put back and blended into the edited body. Unknowns are
 * the head and a band of rings below it; the vertices just outside stay at the edited body.
 * With d = x − s the displacement from the scan s, every unknown i satisfies
 *   deg(i) d_i − Σ_{j∈N(i), unknown} d_j = Σ_{j∈N(i), fixed} d_j,
 * i.e. Σ_{j∈N(i)} (x_i − x_j) = Σ_{j∈N(i)} (s_i − s_j): the region keeps the scan's differential
 * coordinates, and the displacement is harmonic there, fading from the edited neck into the
 * head (a uniform move of the neck moves the scan's head rigidly along).
 * The matrix depends on the triangulation only, so the export factorizes it once
 * (training/export/head_stitch.py, the bundle's head_stitch.json) and each edit is
 * back-substitution. */
import { decodeFloat32, decodeFloat64, decodeInt32, decodeUint16 } from '../io/base64';
import type { VertexAdjacency } from './meshTopology';
import { choleskyFactorProblem, solveCholesky3, type CholeskyFactor } from './sparseCholesky';

export interface HeadStitchRegion {
  /** Unknown vertices (head first, then the band). */
  unknowns: Int32Array;
  /** 1 for head vertices among all vertices. */
  head: Uint8Array;
  /** Index into `unknowns` per vertex, or −1. */
  slot: Int32Array;
  /** Cholesky factor of the Laplacian over the unknowns (null when there are none). */
  factor: CholeskyFactor | null;
}

/** public/models/<sex>/head_stitch.json: head stitching's region and the Cholesky factor of
 * its Laplacian (training/export/head_stitch.py). */
export interface HeadStitchJson {
  band_hops: number;
  unknown_count: number;
  head_count: number;
  nonzeros: number;
  /** Skin vertex ids, the head's first. */
  unknowns_i32_base64: string;
  order_i32_base64: string;
  column_starts_i32_base64: string;
  rows_u16_base64?: string;
  rows_i32_base64?: string;
  values_f32_base64?: string;
  values_f64_base64?: string;
  /** A right-hand side (float64, unknowns' order) and its solution by float64 elimination. */
  test?: { rhs_f64_base64: string; solution_f64_base64: string };
}

/** The region and factor of head_stitch.json; throws an Error saying what is wrong. */
export function parseHeadStitch(json: HeadStitchJson, vertexCount: number): HeadStitchRegion {
  const unknowns = decodeInt32(json.unknowns_i32_base64);
  const m = json.unknown_count;
  if (unknowns.length !== m || !(json.head_count >= 0 && json.head_count <= m)) {
    throw new Error(`${unknowns.length} unknowns listed for unknown_count ${m}, head_count ${json.head_count}`);
  }
  const slot = new Int32Array(vertexCount).fill(-1);
  const head = new Uint8Array(vertexCount);
  unknowns.forEach((v, k) => {
    if (!(v >= 0 && v < vertexCount) || slot[v] >= 0) throw new Error(`unknown ${v} is repeated or not one of the ${vertexCount} skin vertices`);
    slot[v] = k;
    if (k < json.head_count) head[v] = 1;
  });
  const rows = json.rows_u16_base64 ? decodeUint16(json.rows_u16_base64)
    : json.rows_i32_base64 ? decodeInt32(json.rows_i32_base64) : null;
  if (!rows) throw new Error('no factor rows (rows_u16_base64)');
  const values = json.values_f32_base64 ? decodeFloat32(json.values_f32_base64)
    : json.values_f64_base64 ? decodeFloat64(json.values_f64_base64) : null;
  if (!values) throw new Error('no factor values (values_f32_base64)');
  const factor = { size: m, columnStarts: decodeInt32(json.column_starts_i32_base64), rows, values,
    order: decodeInt32(json.order_i32_base64) };
  const problem = choleskyFactorProblem(factor);
  if (problem) throw new Error(`the factor is corrupt: ${problem}`);
  return { unknowns, head, slot, factor: m > 0 ? { ...factor, work: new Float64Array(3 * m) } : null };
}

export function stitchHead(edited: Float32Array, scan: Float32Array, adjacency: VertexAdjacency, region: HeadStitchRegion): Float32Array {
  const { offsets, neighbors } = adjacency;
  const { unknowns, slot, factor } = region;
  const m = unknowns.length;
  const out = edited.slice();
  if (m === 0 || !factor) return out;
  // Right-hand side per coordinate: the fixed neighbours' displacement from the scan.
  const b = [new Float64Array(m), new Float64Array(m), new Float64Array(m)];
  for (let k = 0; k < m; k++) {
    const i = unknowns[k];
    for (let e = offsets[i]; e < offsets[i + 1]; e++) {
      const j = neighbors[e];
      if (slot[j] >= 0) continue;
      for (let a = 0; a < 3; a++) b[a][k] += edited[3 * j + a] - scan[3 * j + a];
    }
  }
  solveCholesky3(factor, b[0], b[1], b[2]);
  for (let a = 0; a < 3; a++) for (let k = 0; k < m; k++) out[3 * unknowns[k] + a] = scan[3 * unknowns[k] + a] + b[a][k];
  return out;
}
