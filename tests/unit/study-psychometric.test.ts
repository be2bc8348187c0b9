import { describe, expect, it } from 'vitest';
import { fitPsychometric, jndPerSigma, probabilityHeavier, sigmoid, sigmoidQuantile, type PsychometricFit, type PsychometricTrial } from '../../src/study/psychometric';
import { SimulatedObserver, simulatedRecovery } from '../../src/study/simulatedObserver';
import { constantStimulusTrials } from '../../src/study/staircase';

const LEVELS = Array.from({ length: 9 }, (_, i) => -20 + 5 * i);

function session(observer: SimulatedObserver, repetitions: number, seed: number): PsychometricTrial[] {
  return constantStimulusTrials(LEVELS, repetitions, seed).map((stimulus) => ({ stimulus, heavier: observer.respond(stimulus) }));
}

function fitted(trials: readonly PsychometricTrial[], options: Parameters<typeof fitPsychometric>[1] = {}): PsychometricFit {
  const fit = fitPsychometric(trials, options);
  if (!fit.ok) throw new Error(`fit failed: ${fit.reason}`);
  return fit;
}

describe('psychometric function', () => {
  it('defines the JND as x75 − x50 of the lapse-free function', () => {
    expect(jndPerSigma('gaussian')).toBeCloseTo(0.6745, 4);
    expect(jndPerSigma('logistic')).toBeCloseTo(Math.log(3), 10);
    for (const shape of ['gaussian', 'logistic'] as const) {
      for (const p of [0.01, 0.3, 0.5, 0.707, 0.99]) expect(sigmoid(shape, sigmoidQuantile(shape, p))).toBeCloseTo(p, 9);
    }
    // Symmetric lapses: the function runs from λ/2 to 1 − λ/2 and passes 50 % at the PSE
    // (to the 1e-7 of the erfc approximation).
    const parameters = { pse: 3, sigma: 6, lapse: 0.08 };
    expect(probabilityHeavier('gaussian', parameters, 3)).toBeCloseTo(0.5, 6);
    expect(probabilityHeavier('gaussian', parameters, -1e3)).toBeCloseTo(0.04, 6);
    expect(probabilityHeavier('gaussian', parameters, 1e3)).toBeCloseTo(0.96, 6);
  });

  it('recovers a known observer from a long session, with intervals around the truth', () => {
    const observer = new SimulatedObserver({ pse: 4, jnd: 5, lapse: 0.02, seed: 3 });
    const fit = fitted(session(observer, 200, 5), { resamples: 200, seed: 9 });
    expect(fit.converged).toBe(true);
    expect(fit.trials).toBe(1800);
    expect(fit.levels).toBe(9);
    expect(Math.abs(fit.pse - 4)).toBeLessThan(0.5);
    expect(Math.abs(fit.jnd - 5) / 5).toBeLessThan(0.1);
    expect(fit.jnd).toBeCloseTo(fit.sigma * jndPerSigma('gaussian'), 12);
    expect(fit.lapse).toBeGreaterThanOrEqual(0);
    expect(fit.lapse).toBeLessThanOrEqual(0.1);
    expect(fit.jndDefinition).toMatch(/x75 − x50/);
    expect(Number.isFinite(fit.logLikelihood) && fit.logLikelihood < 0).toBe(true);
    const ci = fit.ci!;
    expect(ci.level).toBe(0.95);
    expect(ci.pse[0]).toBeLessThan(4);
    expect(ci.pse[1]).toBeGreaterThan(4);
    expect(ci.jnd[0]).toBeLessThan(5);
    expect(ci.jnd[1]).toBeGreaterThan(5);
    expect(ci.pse[0]).toBeLessThanOrEqual(fit.pse);
    expect(ci.pse[1]).toBeGreaterThanOrEqual(fit.pse);
  });

  it('fits the logistic shape and a large lapse rate', () => {
    const observer = new SimulatedObserver({ pse: -6, jnd: 4, lapse: 0.08, shape: 'logistic', seed: 21 });
    const fit = fitted(session(observer, 400, 22), { shape: 'logistic', resamples: 0 });
    expect(fit.ci).toBeNull();
    expect(Math.abs(fit.pse + 6)).toBeLessThan(0.5);
    expect(Math.abs(fit.jnd - 4) / 4).toBeLessThan(0.1);
    expect(Math.abs(fit.lapse - 0.08)).toBeLessThan(0.03);
  });

  it('is deterministic for a seed', () => {
    const trials = session(new SimulatedObserver({ pse: 1, jnd: 5, lapse: 0.01, seed: 4 }), 7, 8);
    const a = fitted(trials, { resamples: 100, seed: 12 });
    const b = fitted(trials, { resamples: 100, seed: 12 });
    const c = fitted(trials, { resamples: 100, seed: 13 });
    expect(b).toEqual(a);
    expect(c.pse).toBe(a.pse);
    expect(c.ci).not.toEqual(a.ci);
  });

  it('names the reason when the data cannot define a function', () => {
    const at = (stimuli: number[], answer: (x: number) => boolean): PsychometricTrial[] => stimuli.map((stimulus) => ({ stimulus, heavier: answer(stimulus) }));
    const spread = Array.from({ length: 40 }, (_, i) => -20 + (i % 9) * 5);
    const cases = [
      { trials: at(spread.slice(0, 9), (x) => x > 0), reason: 'too-few-trials' },
      { trials: Array.from({ length: 30 }, (_, i) => ({ stimulus: 5, heavier: i % 3 === 0 })), reason: 'single-stimulus-level' },
      { trials: at(spread, () => true), reason: 'all-same-response' },
      { trials: at(spread, () => false), reason: 'all-same-response' },
      { trials: [...at(spread, (x) => x > 0), { stimulus: Number.NaN, heavier: true }], reason: 'invalid-trial' },
    ];
    for (const { trials, reason } of cases) {
      const fit = fitPsychometric(trials);
      expect(fit.ok).toBe(false);
      if (fit.ok) continue;
      expect(fit.reason).toBe(reason);
      expect(fit.detail.length).toBeGreaterThan(0);
      expect(fit.trials).toBe(trials.length);
    }
    // Perfectly separated answers are data, not a failure: a steep function, bounded and finite.
    const steep = fitted(at(spread, (x) => x > 2), { resamples: 50 });
    expect(steep.pse).toBeGreaterThan(0);
    expect(steep.pse).toBeLessThan(5);
    expect(Number.isFinite(steep.jnd) && steep.jnd > 0).toBe(true);
  });

  it('rejects options outside their range', () => {
    const trials = session(new SimulatedObserver({ pse: 0, jnd: 5, lapse: 0, seed: 1 }), 3, 1);
    expect(() => fitPsychometric(trials, { maxLapse: 0 })).toThrow(RangeError);
    expect(() => fitPsychometric(trials, { level: 1 })).toThrow(RangeError);
    expect(() => fitPsychometric(trials, { resamples: -1 })).toThrow(RangeError);
  });
});

describe('recovery over simulated sessions', () => {
  // Observers draw PSE −5…+5 %, JND 4…7 %, lapse 0…4 %; 60 trials are 6 × 10 levels
  // (−22.5…+22.5 %). The Cramér–Rao bound of that design puts the mean absolute error of any
  // unbiased estimate at about 1.2–1.6 % BMI for the PSE and 28 % for the JND, so 60 trials
  // cannot reach 1 % / 20 %; four times the trials can.
  it('200 sessions of 60 trials: errors at the information bound of the design', () => {
    const figures = simulatedRecovery({ sessions: 200, trials: 60, seed: 7 });
    expect(figures.failures).toBe(0);
    expect(figures.pseErrorPct).toBeLessThan(2);
    expect(figures.jndErrorRel).toBeLessThan(0.3);
  });

  it('200 sessions of 240 trials: PSE within 1 % BMI and JND within 20 % on average', () => {
    const figures = simulatedRecovery({ sessions: 200, trials: 240, seed: 7 });
    expect(figures.failures).toBe(0);
    expect(figures.pseErrorPct).toBeLessThan(1);
    expect(figures.jndErrorRel).toBeLessThan(0.2);
  });

  it('bootstrap intervals of 60-trial sessions cover the true values in most sessions', () => {
    const figures = simulatedRecovery({ sessions: 100, trials: 60, seed: 11, resamples: 200 });
    expect(figures.pseCoverage!).toBeGreaterThanOrEqual(0.85);
    expect(figures.jndCoverage!).toBeGreaterThanOrEqual(0.8);
  });
});
