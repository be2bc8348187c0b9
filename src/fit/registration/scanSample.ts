/** The fixed subsample of a scan's points that scan → model pairs are drawn from, with their
 * normals where the scan has faces: a million points cost a million closest-point queries on
 * every iteration, and some tens of thousands, spread evenly over the scan, pull the model as
 * well. Drawn once, by a fixed rule, so the same scan registers the same way every time. */
import { vertexNormals } from '../../geometry/normals';

export interface ScanSample {
  points: Float32Array;
  /** Unit normals of the sampled points (either winding), or null for a point cloud. */
  normals: Float32Array | null;
  /** Index of each sampled point in the scan. */
  index: Int32Array;
}

/** Up to `size` of the scan's points: all of them when it has no more, else a random draw
 * without repeats from a fixed seed (a stride would alias with a scanner's row order). */
export function sampleScan(points: Float32Array, faces: Uint32Array | null, size: number): ScanSample {
  const count = points.length / 3;
  let index: Int32Array;
  if (count <= size) index = Int32Array.from({ length: count }, (_, i) => i);
  else {
    // Partial Fisher–Yates over the point numbers with a 32-bit linear congruential generator.
    const order = Int32Array.from({ length: count }, (_, i) => i);
    let state = 0x2545f491;
    for (let i = 0; i < size; i++) {
      state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
      const j = i + Math.floor((state / 4294967296) * (count - i));
      const swap = order[i]; order[i] = order[j]; order[j] = swap;
    }
    index = order.slice(0, size).sort();
  }
  const sampled = new Float32Array(3 * index.length);
  for (let k = 0; k < index.length; k++) sampled.set(points.subarray(3 * index[k], 3 * index[k] + 3), 3 * k);
  let normals: Float32Array | null = null;
  if (faces && faces.length > 0) {
    const all = vertexNormals(points, faces);
    normals = new Float32Array(3 * index.length);
    for (let k = 0; k < index.length; k++) normals.set(all.subarray(3 * index[k], 3 * index[k] + 3), 3 * k);
  }
  return { points: sampled, normals, index };
}
