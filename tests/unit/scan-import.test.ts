import { describe, expect, it } from 'vitest';
import { describeUnits, importScan } from '../../src/scan/importScan';
import { alignRigid, applyRigid } from '../../src/scan/rigidAlignment';
import { ScanError } from '../../src/scan/scanError';
import { guessUnits } from '../../src/scan/scanUnits';
import { personCloud, toBinaryPly, toObj } from './scanFixtures';

const N = 400;
const mean = personCloud(N, 3);

function rotationZY(angleZ: number, angleY: number): Float64Array {
  const cz = Math.cos(angleZ), sz = Math.sin(angleZ), cy = Math.cos(angleY), sy = Math.sin(angleY);
  const rz = [cz, -sz, 0, sz, cz, 0, 0, 0, 1];
  const ry = [cy, 0, sy, 0, 1, 0, -sy, 0, cy];
  const r = new Float64Array(9);
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) r[3 * i + j] += rz[3 * i + k] * ry[3 * k + j];
  return r;
}

const maxDiff = (a: Float32Array, b: Float32Array): number => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);

describe('rigid alignment (Kabsch)', () => {
  it('undoes a rotation and translation exactly', () => {
    const moved = applyRigid(mean, { rotation: rotationZY(2.4, 0.3), translation: Float64Array.from([0.4, -1.2, 0.05]) });
    const { aligned, transform } = alignRigid(moved, mean);
    expect(maxDiff(aligned, mean)).toBeLessThan(1e-5);
    const r = transform.rotation;
    const det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) + r[2] * (r[3] * r[7] - r[4] * r[6]);
    expect(det).toBeCloseTo(1, 6);
  });
  it('a 180° turn is undone too (the eigenvector case Kabsch handles with a sign fix)', () => {
    const moved = applyRigid(mean, { rotation: rotationZY(Math.PI, 0), translation: new Float64Array(3) });
    expect(maxDiff(alignRigid(moved, mean).aligned, mean)).toBeLessThan(1e-5);
  });
});

describe('unit guess from the height', () => {
  it.each([['m', 1], ['cm', 100], ['mm', 1000]] as const)('%s', (unit, factor) => {
    const scaled = mean.map((v) => v * factor);
    const guess = guessUnits(scaled);
    expect(guess.unit).toBe(unit);
    expect(guess.heightM).toBeCloseTo(1.7, 1);
  });
  it('refuses a size that is no person in any unit', () => {
    expect(() => guessUnits(mean.map((v) => v * 10))).toThrow(/no person's height/);
  });
});

describe('importScan: bytes to an aligned scan in meters', () => {
  it('millimeter OBJ, rotated and shifted, comes back on the mean skin', () => {
    const moved = applyRigid(mean, { rotation: rotationZY(0.5, 0.05), translation: Float64Array.from([0.3, 0.2, 0.1]) });
    const bytes = new TextEncoder().encode(toObj(moved.map((v) => v * 1000)));
    const scan = importScan('person-mm.obj', bytes, mean);
    expect(scan.unit).toBe('mm');
    expect(scan.format).toBe('obj');
    expect(maxDiff(scan.skin, mean)).toBeLessThan(1e-4);
    expect(describeUnits(scan)).toMatch(/millimeters \(height 1\d\d\.\d cm\), aligned to the model/);
  });
  it('binary PLY in meters', () => {
    const scan = importScan('p.ply', toBinaryPly(mean, true), mean);
    expect(scan.unit).toBe('m');
    expect(scan.alignedRmsM).toBeLessThan(1e-5);
  });
  it('a scan already in the model frame (2 cm off, 1°) is left as it is', () => {
    const near = applyRigid(mean, { rotation: rotationZY(0.017, 0), translation: Float64Array.from([0, 0, 0.02]) });
    const scan = importScan('near.obj', new TextEncoder().encode(toObj(near)), mean);
    expect(scan.moved).toBe(false);
    expect(maxDiff(scan.skin, near)).toBeLessThan(1e-6);
  });
  it('a scan of the wrong vertex count is refused before anything else', () => {
    expect(() => importScan('p.obj', new TextEncoder().encode(toObj(personCloud(N - 1))), mean)).toThrow(ScanError);
  });
});
