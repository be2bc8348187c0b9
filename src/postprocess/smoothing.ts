/** One explicit Laplacian smoothing step on the skin, Section 5.1 [DMSB99]: each vertex moves
 * `lambda` of the way to the mean of its neighbours (the umbrella operator), which removes
 * high-frequency noise from drastic latent edits and leaves smooth regions nearly unchanged. */
import type { VertexAdjacency } from './meshTopology';

export const SMOOTHING_LAMBDA = 0.5;

export function laplacianSmoothingStep(positions: Float32Array, adjacency: VertexAdjacency, lambda = SMOOTHING_LAMBDA,
  mask?: Uint8Array): Float32Array {
  const out = positions.slice();
  const { offsets, neighbors } = adjacency;
  for (let v = 0; v < adjacency.vertexCount; v++) {
    const begin = offsets[v], end = offsets[v + 1];
    if (end === begin || (mask && !mask[v])) continue;
    let sx = 0, sy = 0, sz = 0;
    for (let e = begin; e < end; e++) {
      const u = 3 * neighbors[e];
      sx += positions[u]; sy += positions[u + 1]; sz += positions[u + 2];
    }
    const inv = 1 / (end - begin);
    out[3 * v] += lambda * (sx * inv - positions[3 * v]);
    out[3 * v + 1] += lambda * (sy * inv - positions[3 * v + 1]);
    out[3 * v + 2] += lambda * (sz * inv - positions[3 * v + 2]);
  }
  return out;
}
