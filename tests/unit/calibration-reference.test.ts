/** The calibration's arithmetic: an ID-1 card 85.60 mm wide matched by 342.4 px is 40 px/cm,
 * the card keeps its aspect, and the range and keys behave as the dialog promises. */
import { describe, expect, it } from 'vitest';
import {
  clampPxPerCm, keyStepPx, lengthFromPxPerCm, NOMINAL_PX_PER_CM, pxPerCmFromLength, referenceHeightPx,
} from '../../src/ui/study/calibrationReference';

describe('calibration reference', () => {
  it('turns a matched length into px per cm for a card and a ruler', () => {
    expect(pxPerCmFromLength(342.4, 'card')).toBeCloseTo(40, 12);
    expect(pxPerCmFromLength(400, 'ruler')).toBeCloseTo(40, 12);
    expect(lengthFromPxPerCm(40, 'card')).toBeCloseTo(342.4, 12);
    expect(NOMINAL_PX_PER_CM).toBeCloseTo(37.795, 3);
  });

  it('keeps the card\'s 85.60 × 53.98 mm aspect and gives the ruler none', () => {
    expect(referenceHeightPx(856, 'card')).toBeCloseTo(539.8, 9);
    expect(referenceHeightPx(400, 'ruler')).toBeNull();
  });

  it('holds px per cm to the range and to the room the outline has', () => {
    expect(clampPxPerCm(1, 'card')).toBe(5);
    expect(clampPxPerCm(500, 'ruler')).toBe(150);
    expect(clampPxPerCm(100, 'card', 856)).toBeCloseTo(100, 12);
    expect(clampPxPerCm(120, 'card', 856)).toBeCloseTo(100, 12);
  });

  it('steps 1 px by arrow, 10 px with Shift or the Page keys, nothing for other keys', () => {
    expect(keyStepPx('ArrowRight', false)).toBe(1);
    expect(keyStepPx('ArrowDown', false)).toBe(-1);
    expect(keyStepPx('ArrowUp', true)).toBe(10);
    expect(keyStepPx('PageDown', false)).toBe(-10);
    expect(keyStepPx('Enter', false)).toBeNull();
  });
});
