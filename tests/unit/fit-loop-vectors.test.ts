/** The browser's fit loop against the shared vectors that training/benchmark/loop_vectors.py
 * writes with the Python mirror of the same loop: both must take the same steps, so that the
 * Python fit benchmark measures what the page does. */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { BROWSER_FIT, fitCode, type FitSettings, type Objective } from '../../src/fit/fitLoop';

interface VectorCase {
  name: string;
  objective: { kind: 'quadratic'; curvature: number; center: number[] } | { kind: 'scripted'; losses: number[] };
  start: number[];
  settings: { learning_rate: number; beta1: number; beta2: number; weight_decay: number; epsilon: number;
    max_steps: number; min_relative_improvement: number; max_relative_rise: number; max_step_halvings: number; falling_step: boolean;
    bound: number | null };
  expected: { losses: number[]; code: number[]; loss: number; steps: number; stop_reason: string; step_halvings: number };
}

const vectors = JSON.parse(readFileSync(new URL('../vectors/fit-loop.json', import.meta.url), 'utf8')) as { cases: VectorCase[] };

function objectiveOf(spec: VectorCase['objective']): Objective {
  if (spec.kind === 'quadratic') {
    return async (u) => ({
      loss: Array.from(u).reduce((sum, v, i) => sum + spec.curvature * (v - spec.center[i]) ** 2, 0),
      gradient: Array.from(u, (v, i) => 2 * spec.curvature * (v - spec.center[i])),
    });
  }
  let calls = 0;
  return async (u) => ({ loss: spec.losses[Math.min(calls++, spec.losses.length - 1)], gradient: new Array<number>(u.length).fill(1) });
}

function settingsOf(s: VectorCase['settings']): FitSettings {
  return {
    adam: { learningRate: s.learning_rate, beta1: s.beta1, beta2: s.beta2, weightDecay: s.weight_decay, epsilon: s.epsilon },
    maxSteps: s.max_steps, minRelativeImprovement: s.min_relative_improvement, maxRelativeRise: s.max_relative_rise,
    maxStepHalvings: s.max_step_halvings, fallingStep: s.falling_step, ...(s.bound === null ? {} : { bound: s.bound }),
  };
}

describe('the fit loop matches its Python mirror on the shared vectors', () => {
  it('the vectors use the browser\'s own settings where they do not say otherwise', () => {
    const defaults = vectors.cases[0].settings;
    expect(settingsOf(defaults)).toEqual(BROWSER_FIT);
  });
  it.each(vectors.cases.map((c) => [c.name, c] as const))('%s', async (_, c) => {
    const result = await fitCode(Float32Array.from(c.start), objectiveOf(c.objective), settingsOf(c.settings));
    expect(result.steps).toBe(c.expected.steps);
    expect(result.stopReason).toBe(c.expected.stop_reason);
    expect(result.stepHalvings).toBe(c.expected.step_halvings);
    result.losses.forEach((loss, i) => expect(loss).toBeCloseTo(c.expected.losses[i], 7));
    Array.from(result.code).forEach((v, i) => expect(v).toBeCloseTo(c.expected.code[i], 6));
  });
});
