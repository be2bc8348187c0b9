/** Pairs in both directions turned into one target and one weight per model vertex, the form
 * the pose step and fit.onnx take.
 *
 * A model vertex paired with the scan (model → scan) wants to be at its scan point. A scan point
 * paired with the model's surface (scan → model) wants the surface point it landed on moved onto
 * it: each corner of that triangle is asked to move by the same offset, with the point's
 * barycentric coordinate as its weight, so a pull spreads over the corners as the surface point
 * lies among them. This second direction is what reaches the parts of the scan that no vertex's
 * closest point lands on (a raised arm the model's arm lies below). A vertex's target is the
 * weighted mean of what both directions ask of it; its weight is half for each direction it
 * has, the scan → model half capped at one full point's worth so that a dense scan does not
 * outweigh the model's own vertices. Vertices without a pair keep their own position as target
 * and weight 0. */
import type { ModelToScanPairs, ScanToModelPairs } from '../../geometry/correspondences';

export interface VertexTargets {
  /** 3 per model vertex, in the frame of `posed` (unpaired vertices: their own position). */
  targets: Float32Array;
  /** Per model vertex, 0 to 1. */
  weights: Float32Array;
}

export function pairTargets(posed: ArrayLike<number>, faces: Uint32Array, modelToScan: ModelToScanPairs,
  scanToModel: ScanToModelPairs, scanPoints: Float32Array): VertexTargets {
  const count = posed.length / 3;
  const direct = new Float64Array(3 * count);
  const hasDirect = new Uint8Array(count);
  for (let k = 0; k < modelToScan.kept; k++) {
    const v = modelToScan.vertex[k];
    direct[3 * v] = modelToScan.target[3 * k];
    direct[3 * v + 1] = modelToScan.target[3 * k + 1];
    direct[3 * v + 2] = modelToScan.target[3 * k + 2];
    hasDirect[v] = 1;
  }
  const spread = new Float64Array(3 * count);
  const spreadWeight = new Float64Array(count);
  for (let k = 0; k < scanToModel.kept; k++) {
    const f = 3 * scanToModel.triangle[k], s = 3 * scanToModel.scanPoint[k];
    const a = 3 * faces[f], b = 3 * faces[f + 1], c = 3 * faces[f + 2];
    const ba = scanToModel.barycentric[3 * k], bb = scanToModel.barycentric[3 * k + 1], bc = scanToModel.barycentric[3 * k + 2];
    for (let axis = 0; axis < 3; axis++) {
      const surface = ba * posed[a + axis] + bb * posed[b + axis] + bc * posed[c + axis];
      const offset = scanPoints[s + axis] - surface;
      spread[a + axis] += ba * (posed[a + axis] + offset);
      spread[b + axis] += bb * (posed[b + axis] + offset);
      spread[c + axis] += bc * (posed[c + axis] + offset);
    }
    spreadWeight[a / 3] += ba;
    spreadWeight[b / 3] += bb;
    spreadWeight[c / 3] += bc;
  }
  const targets = new Float32Array(3 * count);
  const weights = new Float32Array(count);
  for (let v = 0; v < count; v++) {
    const wDirect = hasDirect[v];
    const wSpread = Math.min(1, spreadWeight[v]);
    const total = wDirect + wSpread;
    if (!(total > 1e-6)) {
      targets[3 * v] = posed[3 * v];
      targets[3 * v + 1] = posed[3 * v + 1];
      targets[3 * v + 2] = posed[3 * v + 2];
      continue;
    }
    for (let axis = 0; axis < 3; axis++) {
      const fromSpread = spreadWeight[v] > 0 ? spread[3 * v + axis] / spreadWeight[v] : 0;
      targets[3 * v + axis] = (wDirect * direct[3 * v + axis] + wSpread * fromSpread) / total;
    }
    weights[v] = total / 2;
  }
  return { targets, weights };
}
