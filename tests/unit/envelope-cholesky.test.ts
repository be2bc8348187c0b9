import { describe, expect, it } from 'vitest';
import { factorEnvelope, solveEnvelope, solveEnvelope3, type SymmetricPattern } from '../../src/postprocess/envelopeCholesky';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { icosphere } from './meshFixtures';

/** A mesh Laplacian plus a varying diagonal shift (SPD), as a pattern and as a product. */
function meshSystem(): { pattern: SymmetricPattern; multiply: (x: Float64Array) => Float64Array } {
  const mesh = icosphere(3);
  const n = mesh.positions.length / 3;
  const { offsets, neighbors } = vertexAdjacency(mesh.faces, n);
  const diagonal = new Float64Array(n).map((_, k) => offsets[k + 1] - offsets[k] + 0.1 + (k % 7) * 0.05);
  const values = new Float64Array(neighbors.length).fill(-1);
  const multiply = (x: Float64Array): Float64Array => x.map((_, k) => {
    let s = diagonal[k] * x[k];
    for (let e = offsets[k]; e < offsets[k + 1]; e++) s += values[e] * x[neighbors[e]];
    return s;
  });
  return { pattern: { size: n, diagonal, offsets, columns: neighbors, values }, multiply };
}

describe('envelope Cholesky', () => {
  it('solves a sparse SPD system to rounding, several right-hand sides with one factor', () => {
    const { pattern, multiply } = meshSystem();
    const factor = factorEnvelope(pattern);
    expect(factor.entries.length).toBeLessThan(pattern.size * pattern.size / 4); // the envelope, not a dense factor
    for (let trial = 0; trial < 3; trial++) {
      const truth = new Float64Array(pattern.size).map((_, k) => Math.sin(0.37 * k + trial) + trial);
      const x = solveEnvelope(factor, multiply(truth));
      let worst = 0;
      for (let k = 0; k < x.length; k++) worst = Math.max(worst, Math.abs(x[k] - truth[k]));
      expect(worst).toBeLessThan(1e-9);
    }
  });
  it('the three-coordinate solve equals three single solves', () => {
    const { pattern, multiply } = meshSystem();
    const factor = factorEnvelope(pattern);
    const b = [0, 1, 2].map((a) => multiply(new Float64Array(pattern.size).map((_, k) => Math.cos(0.11 * k * (a + 1)))));
    const single = b.map((v) => solveEnvelope(factor, v.slice()));
    solveEnvelope3(factor, b[0], b[1], b[2]);
    for (let a = 0; a < 3; a++) for (let k = 0; k < pattern.size; k++) expect(b[a][k]).toBeCloseTo(single[a][k], 12);
  });
  it('refuses a matrix that is not positive definite', () => {
    const { pattern } = meshSystem();
    expect(() => factorEnvelope({ ...pattern, diagonal: pattern.diagonal.map(() => 1) })).toThrow(/positive definite/);
  });
});
