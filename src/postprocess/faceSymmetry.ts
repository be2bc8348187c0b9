/** Face symmetrization, Section 5.1 (after Mitra et al.): the symmetry plane is x = 0 (the
 * model's sagittal plane; +x is the body's left). For each mirror pair (i, j) the partner's
 * mirror image m(p_j) = (−x_j, y_j, z_j) pulls p_i a quarter of the way:
 *   p_i' = ¾ p_i + ¼ m(p_j),  i.e.  x_i' = ¾ x_i − ¼ x_j,  y_i' = ¾ y_i + ¼ y_j,  z_i' = ¾ z_i + ¼ z_j.
 * The paper applies this to its up coordinate (its y, our z); we also apply it to depth (y)
 * and mirror the lateral coordinate, so the pair moves towards mirror symmetry in all three.
 * A face that is already symmetric (x_j = −x_i, y_j = y_i, z_j = z_i) is left exactly as it
 * is. Both vertices of a pair are updated from the input values (not in sequence). */

export function symmetrizePairs(positions: Float32Array, pairs: Int32Array, out = positions.slice()): Float32Array {
  for (let p = 0; p < pairs.length; p += 2) {
    const i = 3 * pairs[p], j = 3 * pairs[p + 1];
    const xi = positions[i], yi = positions[i + 1], zi = positions[i + 2];
    const xj = positions[j], yj = positions[j + 1], zj = positions[j + 2];
    out[i] = 0.75 * xi - 0.25 * xj;
    out[i + 1] = 0.75 * yi + 0.25 * yj;
    out[i + 2] = 0.75 * zi + 0.25 * zj;
    out[j] = 0.75 * xj - 0.25 * xi;
    out[j + 1] = 0.75 * yj + 0.25 * yi;
    out[j + 2] = 0.75 * zj + 0.25 * zi;
  }
  return out;
}

/** Mirror pairs (P×2, flat) with both vertices in `mask` (the head: the face is symmetrized). */
export function pairsInRegion(pairs: Int32Array, mask: Uint8Array): Int32Array {
  const kept: number[] = [];
  for (let p = 0; p < pairs.length; p += 2) {
    if (mask[pairs[p]] && mask[pairs[p + 1]]) kept.push(pairs[p], pairs[p + 1]);
  }
  return Int32Array.from(kept);
}
