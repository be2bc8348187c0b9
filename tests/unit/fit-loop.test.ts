import { describe, expect, it } from 'vitest';
import { adamStep, createAdamState, PAPER_ADAM } from '../../src/fit/adam';
import { applyDelta, displacementMm, meanDistanceMm } from '../../src/fit/deltaEdit';
import { fitCode, PAPER_FIT, type Objective } from '../../src/fit/fitLoop';

/** A toy linear decoder g(z) = A z + b with a weighted-mean L1 skin loss, as fit.onnx computes
 * it: loss = mean_i w_i |g(z)_i − t_i|, gradient = Aᵀ (w ⊙ sign(g − t)) / n. */
function linearDecoder(dim: number, outputs: number, seed = 1) {
  let s = seed;
  const rand = (): number => ((s = (s * 1664525 + 1013904223) >>> 0) / 4294967296) - 0.5;
  const a = Float64Array.from({ length: outputs * dim }, rand);
  const b = Float64Array.from({ length: outputs }, rand);
  const decode = (z: ArrayLike<number>): Float64Array => {
    const out = Float64Array.from(b);
    for (let o = 0; o < outputs; o++) for (let d = 0; d < dim; d++) out[o] += a[o * dim + d] * z[d];
    return out;
  };
  const objective = (target: Float64Array): Objective => async (z) => {
    const y = decode(z);
    let loss = 0;
    const gradient = new Float64Array(dim);
    for (let o = 0; o < outputs; o++) {
      const r = y[o] - target[o];
      loss += Math.abs(r) / outputs;
      const sign = Math.sign(r) / outputs;
      for (let d = 0; d < dim; d++) gradient[d] += a[o * dim + d] * sign;
    }
    return { loss, gradient };
  };
  return { decode, objective };
}

describe('Adam', () => {
  it('matches a hand-computed first step (torch semantics: decay in the gradient)', () => {
    const z = Float32Array.from([1, -2]);
    adamStep(z, [0.5, 0.25], createAdamState(2), PAPER_ADAM);
    // First step: m̂ = g, v̂ = g², update = lr · sign(g) (up to eps).
    expect(z[0]).toBeCloseTo(1 - 0.075, 6);
    expect(z[1]).toBeCloseTo(-2 - 0.075, 6);
  });
  it('minimizes a quadratic', async () => {
    const target = [0.3, -1.2, 2.0];
    const objective: Objective = async (z) => ({
      loss: z.reduce((sum, v, i) => sum + (v - target[i]) ** 2, 0),
      gradient: Array.from(z, (v, i) => 2 * (v - target[i])),
    });
    const result = await fitCode(new Float32Array(3), objective, { ...PAPER_FIT, maxSteps: 300, minRelativeImprovement: 0 });
    result.code.forEach((v, i) => expect(v).toBeCloseTo(target[i], 1));
  });
});

describe('fitting a toy linear decoder with the paper settings', () => {
  const dim = 8;
  const { decode, objective } = linearDecoder(dim, 60);
  const truth = Float64Array.from({ length: dim }, (_, i) => 0.8 * Math.sin(i + 1));
  const target = decode(truth);

  it('lowers the loss a lot, keeps the best code, stops by its rules', async () => {
    const progress: number[] = [];
    const result = await fitCode(new Float32Array(dim), objective(target), PAPER_FIT, { onProgress: (p) => progress.push(p.loss) });
    expect(result.steps).toBeLessThanOrEqual(100);
    expect(result.loss).toBeLessThan(0.2 * result.losses[0]);
    expect(result.loss).toBe(Math.min(...result.losses));
    expect(progress).toEqual(result.losses);
    expect(['converged', 'diverged', 'max-steps']).toContain(result.stopReason);
  });
  it('stops at once when cancelled and returns the initial code', async () => {
    const start = new Float32Array(dim).fill(0.1);
    const result = await fitCode(start, objective(target), PAPER_FIT, { isCancelled: () => true });
    expect(result.stopReason).toBe('cancelled');
    expect(Array.from(result.code)).toEqual(Array.from(start));
  });
  it('stops when the loss rises more than 10 % above the best', async () => {
    let calls = 0;
    const rising: Objective = async () => ({ loss: [1, 0.5, 0.56][Math.min(calls++, 2)], gradient: new Float64Array(dim) });
    const result = await fitCode(new Float32Array(dim), rising);
    expect(result.stopReason).toBe('diverged');
    expect(result.loss).toBe(0.5);
    expect(result.steps).toBe(3);
  });
  it('stops when the improvement drops below 0.15 %', async () => {
    let calls = 0;
    const flat: Objective = async () => ({ loss: [1, 0.5, 0.4995][Math.min(calls++, 2)], gradient: new Float64Array(dim) });
    expect((await fitCode(new Float32Array(dim), flat)).stopReason).toBe('converged');
  });
});

describe('delta editing, Eq. (11)', () => {
  const scan = Float32Array.from({ length: 30 }, (_, i) => Math.cos(i));
  const fitted = Float32Array.from({ length: 30 }, (_, i) => Math.cos(i) + 0.01 * Math.sin(3 * i));
  it('z = z̃ gives the scan back exactly', () => {
    expect(applyDelta(scan, fitted, fitted)).toEqual(scan);
  });
  it('moves the scan by the decoder difference', () => {
    const edited = fitted.map((v, i) => (i % 3 === 2 ? v + 0.05 : v));
    const out = applyDelta(scan, edited, fitted);
    expect(meanDistanceMm(out, scan)).toBeCloseTo(50, 3);
    expect(displacementMm(out, scan)[4]).toBeCloseTo(50, 3);
  });
});
