import { describe, expect, it } from 'vitest';
import { LatentUnits } from '../../src/fit/latentUnits';

describe('LatentUnits', () => {
  const units = new LatentUnits(Float32Array.of(1, -2), Float32Array.of(0.5, 4));

  it('round-trips a code through sigma units', () => {
    const code = Float32Array.of(1.5, 6);
    expect(Array.from(units.toUnits(code))).toEqual([1, 2]);
    expect(Array.from(units.toCode(units.toUnits(code)))).toEqual([1.5, 6]);
  });

  it('scales the gradient by sigma (chain rule) and keeps the loss', async () => {
    const seen: number[][] = [];
    const objective = units.objectiveInUnits(async (code) => {
      seen.push(Array.from(code));
      return { loss: 0.25, gradient: Float32Array.of(2, -1) };
    });
    const { loss, gradient } = await objective(Float32Array.of(0, 1));
    expect(seen).toEqual([[1, 2]]);
    expect(loss).toBe(0.25);
    expect(Array.from(gradient)).toEqual([1, -4]);
  });

  it('rejects a zero sigma', () => {
    expect(() => new LatentUnits(Float32Array.of(0), Float32Array.of(0))).toThrow(/sigma/);
  });
});
