/** Head stitching's region on synthetic meshes, built here because the bundle's factor exists
 * only for anny's skin: the head, then `bandHops` rings around it, the restricted graph
 * Laplacian, and its dense Cholesky factor in natural order stored as the bundle stores one.
 * Also the ring distances the bundle tests check the shipped band against. */
import type { HeadStitchRegion } from '../../src/postprocess/headStitch';
import type { VertexAdjacency } from '../../src/postprocess/meshTopology';

/** Hop distance from the vertices where `seeds` is set, up to `maxHops` (unreached: −1). */
export function hopDistances(adjacency: VertexAdjacency, seeds: Uint8Array, maxHops: number): Int32Array {
  const hops = new Int32Array(adjacency.vertexCount).fill(-1);
  let frontier: number[] = [];
  seeds.forEach((s, v) => { if (s) { hops[v] = 0; frontier.push(v); } });
  for (let hop = 1; hop <= maxHops; hop++) {
    const next: number[] = [];
    for (const v of frontier) {
      for (let e = adjacency.offsets[v]; e < adjacency.offsets[v + 1]; e++) {
        const u = adjacency.neighbors[e];
        if (hops[u] < 0) { hops[u] = hop; next.push(u); }
      }
    }
    frontier = next;
  }
  return hops;
}

/** The restricted Laplacian A (m×m, dense, row-major) over `unknowns`. */
export function restrictedLaplacian(adjacency: VertexAdjacency, unknowns: Int32Array, slot: Int32Array): Float64Array {
  const m = unknowns.length;
  const a = new Float64Array(m * m);
  unknowns.forEach((i, k) => {
    a[k * m + k] = adjacency.offsets[i + 1] - adjacency.offsets[i];
    for (let e = adjacency.offsets[i]; e < adjacency.offsets[i + 1]; e++) {
      const j = slot[adjacency.neighbors[e]];
      if (j >= 0) a[k * m + j] = -1;
    }
  });
  return a;
}

export function syntheticHeadStitchRegion(adjacency: VertexAdjacency, head: Uint8Array, bandHops: number): HeadStitchRegion {
  const hops = hopDistances(adjacency, head, bandHops);
  const ids = Array.from(hops.keys());
  const unknowns = Int32Array.from([...ids.filter((v) => hops[v] === 0), ...ids.filter((v) => hops[v] > 0)]);
  const slot = new Int32Array(head.length).fill(-1);
  unknowns.forEach((v, k) => (slot[v] = k));
  const m = unknowns.length;
  const l = restrictedLaplacian(adjacency, unknowns, slot);
  for (let c = 0; c < m; c++) { // dense Cholesky, lower triangle in place (column c of L below)
    for (let k = 0; k < c; k++) l[c * m + c] -= l[c * m + k] ** 2;
    l[c * m + c] = Math.sqrt(l[c * m + c]);
    for (let r = c + 1; r < m; r++) {
      for (let k = 0; k < c; k++) l[r * m + c] -= l[r * m + k] * l[c * m + k];
      l[r * m + c] /= l[c * m + c];
    }
  }
  const columnStarts = new Int32Array(m + 1), rows: number[] = [], values: number[] = [];
  for (let c = 0; c < m; c++) {
    for (let r = c; r < m; r++) if (r === c || l[r * m + c] !== 0) { rows.push(r); values.push(l[r * m + c]); }
    columnStarts[c + 1] = rows.length;
  }
  const order = Int32Array.from({ length: m }, (_, k) => k);
  return { unknowns, head, slot, factor: { size: m, columnStarts, rows: Int32Array.from(rows), values: Float64Array.from(values),
    order, work: new Float64Array(3 * m) } };
}
