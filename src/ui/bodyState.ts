/** The body a link or a file reproduces: which model (sex), its latent code, and the tissue
 * density used for the mass estimate. View settings (opacity, toggles) are not part of it. */
import type { Sex } from '../model/bundleTypes';

export interface BodyState {
  readonly sex: Sex;
  /** Latent code in code units, in the bundle's latent order (103 values). */
  readonly code: readonly number[];
  readonly densityKgPerM3: number;
}

export const DEFAULT_DENSITY_KG_PER_M3 = 1010;

export function sameState(a: BodyState, b: BodyState): boolean {
  return a.sex === b.sex && a.densityKgPerM3 === b.densityKgPerM3 &&
    a.code.length === b.code.length && a.code.every((v, i) => v === b.code[i]);
}
