import { describe, expect, it } from 'vitest';
import { adamStep, createAdamState, PAPER_ADAM } from '../../src/fit/adam';
import { applyDelta, displacementMm, meanDistanceMm } from '../../src/fit/deltaEdit';
import { BROWSER_FIT, fitCode, PAPER_FIT, type Objective } from '../../src/fit/fitLoop';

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

describe('fitting a toy linear decoder with the browser settings', () => {
  const dim = 8;
  const { decode, objective } = linearDecoder(dim, 60);
  const truth = Float64Array.from({ length: dim }, (_, i) => 0.8 * Math.sin(i + 1));
  const target = decode(truth);

  it('lowers the loss a lot, keeps the best code, stops by its rules', async () => {
    const progress: number[] = [];
    const result = await fitCode(new Float32Array(dim), objective(target), BROWSER_FIT, { onProgress: (p) => progress.push(p.loss) });
    expect(result.steps).toBeLessThanOrEqual(100);
    expect(result.loss).toBeLessThan(0.2 * result.losses[0]);
    expect(result.loss).toBe(Math.min(...result.losses));
    expect(progress).toEqual(result.losses);
    expect(result.stepHalvings).toBeLessThanOrEqual(BROWSER_FIT.maxStepHalvings);
    expect(['converged', 'step-size', 'max-steps']).toContain(result.stopReason);
  });
  it('ends at least as low as the paper\'s loop from the same start', async () => {
    const paper = await fitCode(new Float32Array(dim), objective(target), PAPER_FIT);
    const browser = await fitCode(new Float32Array(dim), objective(target), BROWSER_FIT);
    expect(browser.loss).toBeLessThanOrEqual(paper.loss);
  });
  it('stops at once when cancelled and returns the initial code', async () => {
    const start = new Float32Array(dim).fill(0.1);
    const result = await fitCode(start, objective(target), BROWSER_FIT, { isCancelled: () => true });
    expect(result.stopReason).toBe('cancelled');
    expect(result.steps).toBe(0);
    expect(Array.from(result.code)).toEqual(Array.from(start));
  });
  it('stops when the improvement drops below 0.15 %', async () => {
    let calls = 0;
    const flat: Objective = async () => ({ loss: [1, 0.5, 0.4995][Math.min(calls++, 2)], gradient: new Float64Array(dim).fill(1) });
    const result = await fitCode(new Float32Array(dim), flat, { ...BROWSER_FIT, minRelativeImprovement: 0.0015, fallingStep: false });
    expect(result.stopReason).toBe('converged');
    expect(result.steps).toBe(3);
    expect(result.stepHalvings).toBe(0);
  });
});

/** The browser's backtracking at a constant step, with the paper's stop on a small improvement:
 * the mechanics of a rise, apart from the falling step. */
const CONSTANT_STEP = { ...BROWSER_FIT, maxSteps: 100, minRelativeImprovement: 0.0015, fallingStep: false };

/** f(z) = Σ (z_i − c_i)², its minimum at c. */
const quadratic = (center: ArrayLike<number>): Objective => async (z) => ({
  loss: Array.from(z).reduce((sum, v, i) => sum + (v - center[i]) ** 2, 0),
  gradient: Array.from(z, (v, i) => 2 * (v - center[i])),
});

/** An objective that answers `losses` in turn (the last one from then on), with the gradient
 * `gradientOf(evaluation)`, and records every code it was asked about. */
function scripted(losses: number[], dim: number, gradientOf: (evaluation: number) => number[] = () => new Array<number>(dim).fill(1)) {
  const codes: Float32Array[] = [];
  const objective: Objective = async (code) => {
    const evaluation = codes.length;
    codes.push(code.slice());
    return { loss: losses[Math.min(evaluation, losses.length - 1)], gradient: gradientOf(evaluation) };
  };
  return { objective, codes };
}

describe('the browser loop: a shorter step where the loss rose', () => {
  const dim = 100;
  // A close start: every latent 0.03 from the minimum, less than Adam's sign-like first step
  // of 0.075 in each, which lands 0.045 past it (the loss more than doubles).
  const start = Float32Array.from({ length: dim }, (_, i) => 0.03 * (i % 2 === 0 ? 1 : -1));
  const center = new Float64Array(dim);

  it('the paper\'s loop stops after its first step overshoots, at the start code', async () => {
    const paper = await fitCode(start, quadratic(center), PAPER_FIT);
    expect(paper.losses[1]).toBeGreaterThan(1.1 * paper.losses[0]);
    expect(paper.stopReason).toBe('step-size');
    expect(paper.steps).toBe(2);
    expect(paper.stepHalvings).toBe(0);
    expect(paper.loss).toBe(paper.losses[0]);
    expect(Array.from(paper.code)).toEqual(Array.from(start));
  });
  it('backtracks, halves the step, and ends far below the start', async () => {
    const browser = await fitCode(start, quadratic(center), CONSTANT_STEP);
    expect(browser.losses[1]).toBeGreaterThan(1.1 * browser.losses[0]);
    expect(browser.stepHalvings).toBeGreaterThanOrEqual(1);
    expect(browser.stepHalvings).toBeLessThanOrEqual(CONSTANT_STEP.maxStepHalvings);
    // The first shorter step (0.0375 per latent) lands 0.0075 from the minimum: the loss falls to 1/16.
    expect(browser.losses[2]).toBeCloseTo(browser.losses[0] / 16, 6);
    expect(browser.loss).toBeLessThan(0.1 * browser.losses[0]);
    expect(browser.loss).toBe(Math.min(...browser.losses.filter(Number.isFinite)));
    expect(browser.steps).toBe(browser.losses.length);
  });
  it('steps again from the best code with the best code\'s gradient and a fresh Adam at half the rate', async () => {
    // Evaluation 0 at the start (best), 1 rises, 2 is the shorter step from the start, with the
    // start's gradient (+1) and not evaluation 1's (−1): a first, sign-like step of lr / 2.
    const { objective, codes } = scripted([1, 2, 0.5, 0.4], 4, (e) => new Array<number>(4).fill(e === 1 ? -1 : 1));
    const initial = new Float32Array(4).fill(0.2);
    const result = await fitCode(initial, objective, { ...CONSTANT_STEP, maxSteps: 3 });
    expect(codes[1][0]).toBeCloseTo(0.2 - 0.075, 5);
    expect(codes[2][0]).toBeCloseTo(0.2 - 0.0375, 5);
    expect(result.stepHalvings).toBe(1);
    expect(result.loss).toBe(0.5);
    expect(result.stopReason).toBe('max-steps');
  });
  it('measures the improvement after a backtrack against the best loss', async () => {
    // 1 → 2 (a rise: back to 1) → 0.9995, 0.05 % below the best: converged.
    const { objective } = scripted([1, 2, 0.9995, 0.5], dim);
    const result = await fitCode(start, objective, CONSTANT_STEP);
    expect(result.stopReason).toBe('converged');
    expect(result.steps).toBe(3);
    expect(result.stepHalvings).toBe(1);
    expect(result.loss).toBe(0.9995);
  });
  it('a rise of less than 10 % goes on at the same rate', async () => {
    const { objective, codes } = scripted([1, 1.05, 0.9, 0.89999], 1);
    const result = await fitCode(new Float32Array(1), objective, CONSTANT_STEP);
    expect(result.stepHalvings).toBe(0);
    expect(result.stopReason).toBe('converged');
    expect(result.steps).toBe(4);
    expect(codes[2][0]).toBeCloseTo(-0.15, 5);
  });
  it('stops with \'step-size\' after exactly maxStepHalvings halvings when every step makes it worse', async () => {
    // The start scores 1, every other code 2: one evaluation at the start, the full first step,
    // then one shorter step per halving; the rise after the last halving ends the fit.
    const initial = new Float32Array(dim).fill(0.5);
    const codes: Float32Array[] = [];
    const worse: Objective = async (code) => {
      codes.push(code.slice());
      return { loss: code.every((v, i) => v === initial[i]) ? 1 : 2, gradient: new Float64Array(dim).fill(1) };
    };
    const result = await fitCode(initial, worse, CONSTANT_STEP);
    expect(result.stopReason).toBe('step-size');
    expect(result.stepHalvings).toBe(BROWSER_FIT.maxStepHalvings);
    expect(result.steps).toBe(2 + BROWSER_FIT.maxStepHalvings);
    expect(result.losses).toEqual([1, ...new Array<number>(1 + BROWSER_FIT.maxStepHalvings).fill(2)]);
    expect(Array.from(result.code)).toEqual(Array.from(initial));
    expect(result.loss).toBe(1);
    // Each probe a step half as long as the one before, from the start code.
    const lengths = codes.slice(1).map((code) => initial[0] - code[0]);
    lengths.forEach((length, k) => expect(length).toBeCloseTo(0.075 / 2 ** k, 6));
  });
  it('a loss that is not finite at the start: \'diverged\', the initial code kept', async () => {
    for (const bad of [NaN, Infinity]) {
      const { objective } = scripted([bad, 0.1], dim);
      const result = await fitCode(start, objective);
      expect(result.stopReason).toBe('diverged');
      expect(result.steps).toBe(1);
      expect(result.stepHalvings).toBe(0);
      expect(result.loss).toBe(Infinity);
      expect(Array.from(result.code)).toEqual(Array.from(start));
    }
  });
  it('a loss that is not finite later counts as a rise, not as divergence', async () => {
    const { objective } = scripted([1, NaN, 0.5, 0.4999], dim);
    const result = await fitCode(start, objective, CONSTANT_STEP);
    expect(result.stepHalvings).toBe(1);
    expect(result.stopReason).toBe('converged');
    expect(result.loss).toBe(0.4999);
    expect(result.steps).toBe(4);
  });
  it('cancelled after some steps: the best code so far', async () => {
    let evaluations = 0;
    const objective = quadratic(center);
    const counted: Objective = (code) => {
      evaluations++;
      return objective(code);
    };
    const far = new Float32Array(dim).fill(2);
    const result = await fitCode(far, counted, BROWSER_FIT, { isCancelled: () => evaluations >= 5 });
    expect(result.stopReason).toBe('cancelled');
    expect(result.steps).toBe(5);
    expect(result.loss).toBe(Math.min(...result.losses));
    expect(result.loss).toBeLessThan(result.losses[0]);
  });
  it('stops at maxSteps evaluations, without a step after the last', async () => {
    const codes: Float32Array[] = [];
    const objective = quadratic(center);
    const recorded: Objective = (code) => {
      codes.push(code.slice());
      return objective(code);
    };
    const far = new Float32Array(dim).fill(10);
    const result = await fitCode(far, recorded, { ...BROWSER_FIT, maxSteps: 20 });
    expect(result.stopReason).toBe('max-steps');
    expect(result.steps).toBe(20);
    expect(codes.length).toBe(20);
    expect(result.loss).toBe(result.losses[19]);
    expect(Array.from(result.code)).toEqual(Array.from(codes[19]));
  });
});

describe('the browser loop: a falling step', () => {
  it('takes the step after evaluation e at lr × (1 − (e + 1) / maxSteps), and every evaluation', async () => {
    const { objective, codes } = scripted([1, 0.9, 0.8, 0.7, 0.6], 1, () => [1]);
    const result = await fitCode(new Float32Array(1), objective, { ...BROWSER_FIT, maxSteps: 5 });
    expect(result.steps).toBe(5);
    expect(result.stopReason).toBe('max-steps');
    // Constant gradient: each Adam update is the full (normalized) step of its rate.
    const steps = codes.slice(1).map((code, k) => codes[k][0] - code[0]);
    steps.forEach((step, e) => expect(step).toBeCloseTo(0.075 * (1 - (e + 1) / 5), 6));
  });
  it('after a rise, halves the falling rate of that evaluation', async () => {
    const { codes, objective } = scripted([1, 2, 0.5], 1, () => [1]);
    await fitCode(new Float32Array(1), objective, { ...BROWSER_FIT, maxSteps: 4 });
    expect(codes[1][0]).toBeCloseTo(-0.075 * (3 / 4), 6);
    expect(codes[2][0]).toBeCloseTo(-0.0375 * (2 / 4), 6);
  });
  // That the falling step makes a moved scan fit to the same body is checked on the real
  // bundle (fit-placement.test.ts), where the constant step ended 0.2–1.4 mm apart.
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
