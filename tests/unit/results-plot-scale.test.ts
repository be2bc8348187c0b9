/** The plots' axes: ticks on round numbers inside the range, and linear maps both ways up. */
import { describe, expect, it } from 'vitest';
import { extentOf, linearScale, niceTicks, padded, tickStep } from '../../src/ui/study/results/plotScale';

describe('plot scales', () => {
  it('maps a domain linearly onto a range, also an upside-down one', () => {
    const y = linearScale([0, 1], [260, 20]);
    expect(y(0)).toBe(260);
    expect(y(1)).toBe(20);
    expect(y(0.25)).toBe(200);
    expect(linearScale([3, 3], [0, 10])(3)).toBe(5);
  });

  it('puts ticks on 1, 2 or 5 × 10ⁿ', () => {
    expect(tickStep(40, 5)).toBe(10);
    expect(tickStep(23, 5)).toBe(5);
    expect(tickStep(0.9, 5)).toBe(0.2);
    expect(niceTicks(-22, 22)).toEqual([-20, -10, 0, 10, 20]);
    expect(niceTicks(0, 1, 4)).toEqual([0, 0.2, 0.4, 0.6, 0.8, 1]);
    expect(niceTicks(0.1, 0.7, 6)).toEqual([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]);
    expect(niceTicks(0, 38)).toEqual([0, 10, 20, 30]);
    expect(niceTicks(0, 37)).toEqual([0, 5, 10, 15, 20, 25, 30, 35]);
    expect(niceTicks(5, 5)).toEqual([5]);
  });

  it('finds and pads extents, skipping values that are not finite', () => {
    expect(extentOf([3, -2, Number.NaN, 7])).toEqual([-2, 7]);
    expect(extentOf([])).toBeNull();
    expect(padded([-10, 10], 0.1, 5)).toEqual([-12, 12]);
    expect(padded([4, 4], 0.1, 5)).toEqual([-1, 9]);
  });
});
