/** Back-substitution with a sparse Cholesky factor computed at export (training/export/
 * head_stitch.py): P A Pᵀ = L Lᵀ with L in compressed columns, the diagonal first in each
 * column. Solving costs one forward and one backward sweep over L's nonzeros; the three
 * coordinates of a mesh are solved together, interleaved, so each entry of L is read once. */

export interface CholeskyFactor {
  size: number;
  /** Column c of L holds entries columnStarts[c] .. columnStarts[c+1]-1 (length size + 1). */
  columnStarts: Int32Array;
  /** Row of each entry (> c below the diagonal, c for the diagonal, which comes first). */
  rows: Uint16Array | Int32Array;
  values: Float32Array | Float64Array;
  /** Factor row k is unknown order[k] (the fill-reducing elimination order). */
  order: Int32Array;
  /** Scratch, 3·size. */
  work: Float64Array;
}

/** Checks the shape of a factor read from a file; returns what is wrong, or null. */
export function choleskyFactorProblem(factor: Omit<CholeskyFactor, 'work'>): string | null {
  const { size, columnStarts, rows, values, order } = factor;
  if (!Number.isInteger(size) || size < 0) return `size ${size} is not a count`;
  if (columnStarts.length !== size + 1 || columnStarts[0] !== 0) return `column starts: ${columnStarts.length} for ${size} columns`;
  const nonzeros = columnStarts[size];
  if (rows.length !== nonzeros || values.length !== nonzeros) {
    return `${rows.length} rows and ${values.length} values for ${nonzeros} nonzeros`;
  }
  if (order.length !== size) return `order has ${order.length} entries for ${size} unknowns`;
  const seen = new Uint8Array(size);
  for (const k of order) {
    if (!(k >= 0 && k < size) || seen[k]) return 'order is not a permutation of the unknowns';
    seen[k] = 1;
  }
  for (let c = 0; c < size; c++) {
    const start = columnStarts[c], end = columnStarts[c + 1];
    if (!(end > start && end <= nonzeros)) return `column ${c} is empty or out of range`;
    if (rows[start] !== c || !(values[start] > 0) || !Number.isFinite(values[start])) {
      return `column ${c} does not start with a positive diagonal`;
    }
    for (let p = start + 1; p < end; p++) {
      if (!(rows[p] > c && rows[p] < size)) return `column ${c} has row ${rows[p]} outside ${c + 1}..${size - 1}`;
      if (!Number.isFinite(values[p])) return `column ${c} holds a non-finite value`;
    }
  }
  return null;
}

/** Solves A x = b for three right-hand sides at once, in place (b indexed by unknown). */
export function solveCholesky3(factor: CholeskyFactor, bx: Float64Array, by: Float64Array, bz: Float64Array): void {
  const { size, columnStarts, rows, values, order, work: y } = factor;
  for (let k = 0; k < size; k++) {
    const u = order[k];
    y[3 * k] = bx[u];
    y[3 * k + 1] = by[u];
    y[3 * k + 2] = bz[u];
  }
  // L y = P b.
  for (let c = 0; c < size; c++) {
    const start = columnStarts[c], end = columnStarts[c + 1];
    const d = values[start];
    const y0 = (y[3 * c] /= d), y1 = (y[3 * c + 1] /= d), y2 = (y[3 * c + 2] /= d);
    for (let p = start + 1; p < end; p++) {
      const r = 3 * rows[p], v = values[p];
      y[r] -= v * y0;
      y[r + 1] -= v * y1;
      y[r + 2] -= v * y2;
    }
  }
  // Lᵀ (P x) = y.
  for (let c = size - 1; c >= 0; c--) {
    const start = columnStarts[c], end = columnStarts[c + 1];
    let s0 = y[3 * c], s1 = y[3 * c + 1], s2 = y[3 * c + 2];
    for (let p = start + 1; p < end; p++) {
      const r = 3 * rows[p], v = values[p];
      s0 -= v * y[r];
      s1 -= v * y[r + 1];
      s2 -= v * y[r + 2];
    }
    const d = values[start];
    y[3 * c] = s0 / d;
    y[3 * c + 1] = s1 / d;
    y[3 * c + 2] = s2 / d;
  }
  for (let k = 0; k < size; k++) {
    const u = order[k];
    bx[u] = y[3 * k];
    by[u] = y[3 * k + 1];
    bz[u] = y[3 * k + 2];
  }
}
