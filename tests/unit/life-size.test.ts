/** The life-size camera plan: checked by projecting points through three.js's own perspective
 * camera at the planned distance, so the formula and the camera agree on what a metre is. */
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { DEFAULT_BODY_SHARE, lifeSizePlan } from '../../src/view/lifeSize';

/** CSS px between two heights (m) on the plane the camera looks at, `distance` away. */
function projectedSpanPx(fovDeg: number, viewportHeightPx: number, distance: number, lowM: number, highM: number): number {
  const camera = new THREE.PerspectiveCamera(fovDeg, 0.6, 0.05, 50);
  camera.up.set(0, 0, 1);
  camera.position.set(0, -distance, 0);
  camera.lookAt(0, 0, 0);
  camera.updateMatrixWorld();
  const screenY = (z: number): number => (new THREE.Vector3(0, 0, z).project(camera).y * viewportHeightPx) / 2;
  return screenY(highM) - screenY(lowM);
}

describe('lifeSizePlan', () => {
  it('puts the camera where a metre on the body\'s plane spans pxPerCm × 100 CSS px', () => {
    // A portrait kiosk screen 1920 CSS px tall at 9.6 px/cm (2 m of glass): a 1.50 m body fits
    // in the share of the height the view gives a body.
    const plan = lifeSizePlan({ pxPerCm: 9.6, viewportHeightPx: 1920, fovDeg: 28, bodyHeightM: 1.5 });
    expect(plan.scale).toBe(1);
    expect(plan.pxPerMetre).toBeCloseTo(960, 9);
    expect(plan.bodyHeightPx).toBeCloseTo(1440, 9);
    expect(projectedSpanPx(28, 1920, plan.distanceM, -0.5, 0.5)).toBeCloseTo(960, 6);
    expect(projectedSpanPx(28, 1920, plan.distanceM, -0.75, 0.75)).toBeCloseTo(1440, 6);
  });

  it('matches the distance worked by hand for a 90° field of view', () => {
    // tan 45° = 1: d = H / (2 · px per metre) = 2000 / (2 · 1000) = 1 m.
    const plan = lifeSizePlan({ pxPerCm: 10, viewportHeightPx: 2000, fovDeg: 90, bodyHeightM: 1.5 });
    expect(plan.scale).toBe(1);
    expect(plan.distanceM).toBeCloseTo(1, 12);
  });

  it('shrinks to the largest scale that fits when the screen is shorter than the body', () => {
    // A laptop's 800 CSS px at 96 dpi (37.8 px/cm): 1.70 m would need 6426 px.
    const pxPerCm = 96 / 2.54;
    const plan = lifeSizePlan({ pxPerCm, viewportHeightPx: 800, fovDeg: 28, bodyHeightM: 1.7 });
    const expected = (800 * DEFAULT_BODY_SHARE) / (1.7 * pxPerCm * 100);
    expect(plan.scale).toBeCloseTo(expected, 12);
    expect(plan.scale).toBeCloseTo(0.0973, 4);
    expect(plan.bodyHeightPx).toBeCloseTo(800 * DEFAULT_BODY_SHARE, 9);
    expect(projectedSpanPx(28, 800, plan.distanceM, 0, 1)).toBeCloseTo(pxPerCm * 100 * expected, 6);
  });

  it('names each input that is not a usable number', () => {
    const good = { pxPerCm: 38, viewportHeightPx: 800, fovDeg: 28, bodyHeightM: 1.7 };
    expect(() => lifeSizePlan({ ...good, pxPerCm: 0 })).toThrow(/screen calibration \(CSS px per cm\) must be a positive number, got 0/);
    expect(() => lifeSizePlan({ ...good, viewportHeightPx: Number.NaN })).toThrow(/viewport height/);
    expect(() => lifeSizePlan({ ...good, bodyHeightM: -1 })).toThrow(/body height/);
    expect(() => lifeSizePlan({ ...good, fovDeg: 180 })).toThrow(/field of view/);
    expect(() => lifeSizePlan({ ...good, bodyShare: 1.5 })).toThrow(/share of the viewport/);
  });
});
