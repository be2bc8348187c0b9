/** The skeleton error of a fit against a body whose skeleton is known (the fit benchmark's
 * bodies): Eq. (10)'s mean absolute error over the listed wrap vertices (those outside region E)
 * and x, y, z, in millimetres, of the decoded wrap against the body's own wrap. The true body is
 * first moved onto the scan as fitted (Kabsch of its skin onto the scan, vertex to vertex, no
 * scale), so that only shape is measured, not where the scan was placed. The same definition as
 * training/benchmark/fit_benchmark.py. */
import { applyRigid, kabschTransform } from '../scan/rigidAlignment';

export interface SkeletonErrorInput {
  /** g(z̃): skin rows then wrap rows (2 × 3N), metres. */
  decoded: Float32Array;
  /** The scan as fitted (3N), metres. */
  scanSkin: Float32Array;
  /** The body's noise-free skin and its own wrap, in any one frame (3N each). */
  truthSkin: Float32Array;
  truthWrap: Float32Array;
  /** The wrap vertices measured. */
  vertices: ArrayLike<number>;
}

export function skeletonErrorMm({ decoded, scanSkin, truthSkin, truthWrap, vertices }: SkeletonErrorInput): number {
  const n = truthSkin.length;
  if (scanSkin.length !== n || truthWrap.length !== n || decoded.length !== 2 * n) {
    throw new Error(`the fitted geometry has ${scanSkin.length / 3} scan and ${decoded.length / 6} decoded vertices, the body ${n / 3}`);
  }
  if (vertices.length === 0) throw new Error('no wrap vertices to measure');
  const moved = applyRigid(truthWrap, kabschTransform(truthSkin, scanSkin));
  let sum = 0;
  for (let k = 0; k < vertices.length; k++) {
    const v = vertices[k];
    if (!(v >= 0 && 3 * v + 2 < n)) throw new Error(`wrap vertex ${v} is not one of the body's ${n / 3}`);
    for (let a = 0; a < 3; a++) sum += Math.abs(decoded[n + 3 * v + a] - moved[3 * v + a]);
  }
  return (1000 * sum) / (3 * vertices.length);
}
