/** Delta editing, Eq. (11): after a fit with code z̃, an edit to code z moves the person's own
 * geometry by the decoder's difference, X' = X + g(z) − g(z̃), so the scan's detail that the
 * model cannot express is kept. Used for the skin (X = the scan) and for the wrap (X = the
 * post-processed fitted wrap). */

/** base + current − reference, all flat 3N arrays of the same length. */
export function applyDelta(base: Float32Array, current: Float32Array, reference: Float32Array,
  out = new Float32Array(base.length)): Float32Array {
  if (current.length !== base.length || reference.length !== base.length) {
    throw new Error(`delta editing needs equal lengths (${base.length}, ${current.length}, ${reference.length})`);
  }
  for (let i = 0; i < base.length; i++) out[i] = base[i] + (current[i] - reference[i]);
  return out;
}

/** Per-vertex distance between two layers in millimeters (the Fig. 11 heatmap). */
export function displacementMm(a: Float32Array, b: Float32Array, out = new Float32Array(a.length / 3)): Float32Array {
  for (let v = 0; v < out.length; v++) {
    const dx = a[3 * v] - b[3 * v], dy = a[3 * v + 1] - b[3 * v + 1], dz = a[3 * v + 2] - b[3 * v + 2];
    out[v] = 1000 * Math.sqrt(dx * dx + dy * dy + dz * dz);
  }
  return out;
}

/** Mean per-vertex Euclidean distance in millimeters (the readout's "skin error"). */
export function meanDistanceMm(a: Float32Array, b: Float32Array): number {
  const d = displacementMm(a, b);
  let sum = 0;
  for (let i = 0; i < d.length; i++) sum += d[i];
  return sum / d.length;
}
