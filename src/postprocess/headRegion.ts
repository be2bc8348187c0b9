/** The head region: the part of the bundle's E mask (head, hands, feet) that is connected to
 * the body's highest vertex. The bundle has no separate head mask, and in the A-pose the
 * hands and feet are separate components of E, so the component at the top is the head. */
import { maskedComponents, type VertexAdjacency } from './meshTopology';

export function headMask(eMask: Uint8Array, adjacency: VertexAdjacency, skin: Float32Array): Uint8Array {
  let top = -1;
  for (let v = 0; v < eMask.length; v++) {
    if (eMask[v] && (top < 0 || skin[3 * v + 2] > skin[3 * top + 2])) top = v;
  }
  const mask = new Uint8Array(eMask.length);
  if (top < 0) return mask;
  const labels = maskedComponents(adjacency, eMask);
  for (let v = 0; v < mask.length; v++) mask[v] = labels[v] === labels[top] ? 1 : 0;
  return mask;
}

/** Mirror pairs (P×2, flat) with both vertices in `mask`. */
export function pairsInRegion(pairs: Int32Array, mask: Uint8Array): Int32Array {
  const kept: number[] = [];
  for (let p = 0; p < pairs.length; p += 2) {
    if (mask[pairs[p]] && mask[pairs[p + 1]]) kept.push(pairs[p], pairs[p + 1]);
  }
  return Int32Array.from(kept);
}
