/** Guesses the unit of a scan from its height (the z extent; z is up) and converts to meters.
 * Adult heights are 1.2–2.3 m, so the three plausible units do not overlap. */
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

export function guessUnits(positions: Float32Array): UnitGuess {
  const extent = zExtent(positions);
  for (const { unit, toMeters } of UNITS) {
    const heightM = extent * toMeters;
    if (heightM >= MIN_HEIGHT_M && heightM <= MAX_HEIGHT_M) return { unit, toMeters, heightM };
  }
  throw new ScanError('implausible-size',
    `the scan is ${extent.toPrecision(4)} units tall (z up), which is no person's height in meters, centimeters or millimeters`);
}

export function scalePositions(positions: Float32Array, factor: number): Float32Array {
  const out = new Float32Array(positions.length);
  for (let i = 0; i < positions.length; i++) out[i] = positions[i] * factor;
  return out;
}
