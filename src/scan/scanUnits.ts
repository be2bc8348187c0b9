/** Guesses the unit of a scan from its height and converts to meters. The height is the
 * extent along the scan's longest principal axis, not along z: a scan may come lying down,
 * upside down or turned, and a standing person in the A-pose is longer head to foot than across
 * (on the mean bodies 1.70 m against 1.07 m). Adult heights are 1.2–2.3 m, so the three
 * plausible units do not overlap. */
import { dominantEigenvector } from './rigidAlignment';
import { ScanError } from './scanError';

export type LengthUnit = 'm' | 'cm' | 'mm';

export interface UnitGuess {
  unit: LengthUnit;
  /** Multiply by this to get meters. */
  toMeters: number;
  heightM: number;
}

const UNITS: readonly { unit: LengthUnit; toMeters: number }[] = [
  { unit: 'm', toMeters: 1 },
  { unit: 'cm', toMeters: 0.01 },
  { unit: 'mm', toMeters: 0.001 },
];
/** Heights accepted as a person, in meters (children and very tall adults included). */
const MIN_HEIGHT_M = 0.8;
const MAX_HEIGHT_M = 2.6;

export function zExtent(positions: Float32Array): number {
  let lo = Infinity;
  let hi = -Infinity;
  for (let i = 2; i < positions.length; i += 3) {
    if (positions[i] < lo) lo = positions[i];
    if (positions[i] > hi) hi = positions[i];
  }
  return hi - lo;
}

/** The extent of the points along their longest principal axis (the covariance's dominant
 * eigenvector), in their own units: the same whichever way the points are turned. */
export function principalExtent(positions: Float32Array): number {
  const n = positions.length / 3;
  const c = [0, 0, 0];
  for (let i = 0; i < positions.length; i += 3) for (let a = 0; a < 3; a++) c[a] += positions[i + a] / n;
  const cov = new Float64Array(9);
  for (let i = 0; i < positions.length; i += 3) {
    for (let a = 0; a < 3; a++) {
      const da = positions[i + a] - c[a];
      for (let b = 0; b < 3; b++) cov[3 * a + b] += da * (positions[i + b] - c[b]);
    }
  }
  const axis = dominantEigenvector(cov, 3);
  let lo = Infinity;
  let hi = -Infinity;
  for (let i = 0; i < positions.length; i += 3) {
    const d = axis[0] * positions[i] + axis[1] * positions[i + 1] + axis[2] * positions[i + 2];
    if (d < lo) lo = d;
    if (d > hi) hi = d;
  }
  return hi - lo;
}

export function guessUnits(positions: Float32Array): UnitGuess {
  const extent = principalExtent(positions);
  for (const { unit, toMeters } of UNITS) {
    const heightM = extent * toMeters;
    if (heightM >= MIN_HEIGHT_M && heightM <= MAX_HEIGHT_M) return { unit, toMeters, heightM };
  }
  throw new ScanError('implausible-size',
    `the scan is ${extent.toPrecision(4)} units tall (along its longest axis), which is no person's height in meters, centimeters or millimeters`);
}

export function scalePositions(positions: Float32Array, factor: number): Float32Array {
  const out = new Float32Array(positions.length);
  for (let i = 0; i < positions.length; i++) out[i] = positions[i] * factor;
  return out;
}
