/** Sparse symmetric positive definite solves by an envelope (profile) Cholesky factor in
 * reverse Cuthill–McKee order. Head stitching (Section 6.5) solves with the same graph
 * Laplacian on every edit, so the factor is computed once (it depends on the triangulation
 * only) and each edit costs two triangular sweeps per coordinate instead of a CG run. The
 * bundle ships no factor of this system (5.5 MB, see headStitch.ts); the scan worker computes
 * it once per loaded model. On a surface mesh RCM keeps the envelope near m·√m. */

export interface SymmetricPattern {
  /** Order of the matrix. */
  size: number;
  diagonal: Float64Array;
  /** Off-diagonal entries of row k: columns `columns[offsets[k] .. offsets[k+1])` with `values`
   * (both triangles listed, the matrix is symmetric). */
  offsets: Int32Array;
  columns: Int32Array;
  values: Float64Array;
}

export interface EnvelopeFactor {
  size: number;
  /** Row k of L (permuted order) holds columns first[k] .. k, at start[k] .. start[k+1). */
  first: Int32Array;
  start: Int32Array;
  entries: Float64Array;
  /** permutation[k] = original index of permuted row k. */
  permutation: Int32Array;
  /** Scratch of length `size` for a solve, 3·size for a three-coordinate solve. */
  work: Float64Array;
  work3: Float64Array;
}

/** Reverse Cuthill–McKee: BFS by increasing degree from a low-degree start, per component. */
export function reverseCuthillMcKee(pattern: SymmetricPattern): Int32Array {
  const { size, offsets, columns } = pattern;
  const order = new Int32Array(size);
  const seen = new Uint8Array(size);
  const degree = (k: number): number => offsets[k + 1] - offsets[k];
  const byDegree = Array.from({ length: size }, (_, k) => k).sort((a, b) => degree(a) - degree(b));
  let count = 0;
  for (const seed of byDegree) {
    if (seen[seed]) continue;
    seen[seed] = 1;
    order[count++] = seed;
    for (let head = count - 1; head < count; head++) {
      const k = order[head];
      const next: number[] = [];
      for (let e = offsets[k]; e < offsets[k + 1]; e++) if (!seen[columns[e]]) {
        seen[columns[e]] = 1;
        next.push(columns[e]);
      }
      next.sort((a, b) => degree(a) - degree(b));
      for (const j of next) order[count++] = j;
    }
  }
  return order.reverse();
}

export function factorEnvelope(pattern: SymmetricPattern): EnvelopeFactor {
  const { size, offsets, columns, values, diagonal } = pattern;
  const permutation = reverseCuthillMcKee(pattern);
  const rank = new Int32Array(size);
  for (let k = 0; k < size; k++) rank[permutation[k]] = k;
  const first = new Int32Array(size);
  for (let r = 0; r < size; r++) {
    let lowest = r;
    const k = permutation[r];
    for (let e = offsets[k]; e < offsets[k + 1]; e++) lowest = Math.min(lowest, rank[columns[e]]);
    first[r] = lowest;
  }
  const start = new Int32Array(size + 1);
  for (let r = 0; r < size; r++) start[r + 1] = start[r] + (r - first[r] + 1);
  const entries = new Float64Array(start[size]);
  for (let r = 0; r < size; r++) {
    const k = permutation[r];
    entries[start[r] + r - first[r]] = diagonal[k];
    for (let e = offsets[k]; e < offsets[k + 1]; e++) {
      const c = rank[columns[e]];
      if (c < r) entries[start[r] + c - first[r]] += values[e];
    }
  }
  // Row-by-row Cholesky inside the envelope: L[r][c] = (A[r][c] − Σ_k L[r][k] L[c][k]) / L[c][c].
  for (let r = 0; r < size; r++) {
    const rowStart = start[r] - first[r];
    for (let c = first[r]; c <= r; c++) {
      const colStart = start[c] - first[c];
      let sum = entries[rowStart + c];
      for (let k = Math.max(first[r], first[c]); k < c; k++) sum -= entries[rowStart + k] * entries[colStart + k];
      if (c < r) entries[rowStart + c] = sum / entries[colStart + c];
      else {
        if (!(sum > 0)) throw new Error(`envelope Cholesky: the matrix is not positive definite (row ${r})`);
        entries[rowStart + r] = Math.sqrt(sum);
      }
    }
  }
  return { size, first, start, entries, permutation, work: new Float64Array(size), work3: new Float64Array(3 * size) };
}

/** Solves A x = b for one right-hand side (original order), in place in `b`. */
export function solveEnvelope(factor: EnvelopeFactor, b: Float64Array): Float64Array {
  const { size, first, start, entries, permutation, work: y } = factor;
  for (let r = 0; r < size; r++) y[r] = b[permutation[r]];
  for (let r = 0; r < size; r++) {
    const rowStart = start[r] - first[r];
    let sum = y[r];
    for (let k = first[r]; k < r; k++) sum -= entries[rowStart + k] * y[k];
    y[r] = sum / entries[rowStart + r];
  }
  for (let r = size - 1; r >= 0; r--) {
    const rowStart = start[r] - first[r];
    const value = y[r] / entries[rowStart + r];
    y[r] = value;
    for (let k = first[r]; k < r; k++) y[k] -= entries[rowStart + k] * value;
  }
  for (let r = 0; r < size; r++) b[permutation[r]] = y[r];
  return b;
}

/** Solves A X = B for three right-hand sides at once (x, y, z of a layer), in place: one pass
 * over the factor per sweep instead of three. */
export function solveEnvelope3(factor: EnvelopeFactor, bx: Float64Array, by: Float64Array, bz: Float64Array): void {
  const { size, first, start, entries, permutation, work3: y } = factor;
  for (let r = 0; r < size; r++) {
    const k = permutation[r];
    y[3 * r] = bx[k]; y[3 * r + 1] = by[k]; y[3 * r + 2] = bz[k];
  }
  for (let r = 0; r < size; r++) {
    const rowStart = start[r] - first[r];
    let sx = y[3 * r], sy = y[3 * r + 1], sz = y[3 * r + 2];
    for (let k = first[r]; k < r; k++) {
      const l = entries[rowStart + k];
      sx -= l * y[3 * k]; sy -= l * y[3 * k + 1]; sz -= l * y[3 * k + 2];
    }
    const d = entries[rowStart + r];
    y[3 * r] = sx / d; y[3 * r + 1] = sy / d; y[3 * r + 2] = sz / d;
  }
  for (let r = size - 1; r >= 0; r--) {
    const rowStart = start[r] - first[r];
    const d = entries[rowStart + r];
    const vx = y[3 * r] / d, vy = y[3 * r + 1] / d, vz = y[3 * r + 2] / d;
    y[3 * r] = vx; y[3 * r + 1] = vy; y[3 * r + 2] = vz;
    for (let k = first[r]; k < r; k++) {
      const l = entries[rowStart + k];
      y[3 * k] -= l * vx; y[3 * k + 1] -= l * vy; y[3 * k + 2] -= l * vz;
    }
  }
  for (let r = 0; r < size; r++) {
    const k = permutation[r];
    bx[k] = y[3 * r]; by[k] = y[3 * r + 1]; bz[k] = y[3 * r + 2];
  }
}
