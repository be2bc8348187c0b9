/** model.json's start-step count: read when present, 0 when absent, a clear error when corrupt. */
import { describe, expect, it } from 'vitest';
import { MAX_START_STEPS, startStepCount } from '../../src/fit/fitModel';
import { AssetError } from '../../src/model/assets';

describe('startStepCount', () => {
  it('reads the bundle\'s count, and 0 for a bundle without a start step', () => {
    expect(startStepCount({ start_step: { steps: 3 } }, 'female/model.json')).toBe(3);
    expect(startStepCount({}, 'female/model.json')).toBe(0);
  });

  it.each([-1, 2.5, MAX_START_STEPS + 1, Number.NaN, '3'])('refuses %s, naming the file', (steps) => {
    const info = { start_step: { steps: steps as number } };
    expect(() => startStepCount(info, 'male/model.json')).toThrow(AssetError);
    expect(() => startStepCount(info, 'male/model.json')).toThrow(/male\/model\.json: start_step\.steps must be a whole number/);
  });
});
