/** The one check every body state from outside (a link, a state file, a fit) passes before it
 * reaches the store and so the decoder: a code of the model's length, every latent a finite
 * number inside the model's range (latentSpace.latentRange, the sliders' own limits), and a
 * density a human body can have. Out-of-range values are clamped and said; a code that cannot
 * be read is refused, with a sentence saying why. Pure: no DOM, testable in node. */
import type { LatentInfo, Sex } from '../model/bundleTypes';
import { LATENT_LIMIT_SIGMAS, latentRange } from '../model/latentSpace';
import { DEFAULT_DENSITY_KG_PER_M3, type BodyState } from './bodyState';
import { formatFixed, formatNumber, t } from './i18n';

/** Whole-body density lies between that of fat (900 kg/m³) and of fat-free mass (1100 kg/m³),
 * the two compartments of Siri's densitometry: no body is lighter or heavier per litre. */
export const DENSITY_RANGE_KG_PER_M3 = { low: 900, high: 1100 } as const;

/** A state as read from outside, not yet trusted: values may be NaN, out of range, or missing. */
export interface StateCandidate {
  sex: Sex;
  code: readonly number[];
  /** null: the source gave none (the model's default is used). */
  densityKgPerM3: number | null;
}

export interface CheckedState {
  /** The state to show, or null when the code was refused (the caller keeps another body). */
  state: BodyState | null;
  /** Sentences for the user: what was refused or clamped. Empty when all was in order. */
  notes: string[];
}

/** Beyond the range by less than this (in σ) is float32 rounding, clamped without a word. */
const ROUNDING_SIGMAS = 1e-5;

const formatValue = (value: number): string => {
  if (Number.isNaN(value)) return 'NaN';
  if (!Number.isFinite(value)) return value > 0 ? 'Infinity' : '−Infinity';
  if (Math.abs(value) >= 1e4 || (Math.abs(value) < 1e-3 && value !== 0)) {
    const [mantissa, exponent] = value.toExponential(2).split('e');
    return `${formatFixed(Number(mantissa), 2)}e${exponent}`;
  }
  return formatNumber(value, 3);
};

/** The latents beyond the model's range, listed for a sentence (at most three named). */
function listClamped(clamped: { name: string; from: number; to: number }[]): string {
  const named = clamped.slice(0, 3).map((c) => `${c.name} ${formatValue(c.from)} → ${formatValue(c.to)}`).join(', ');
  return clamped.length > 3 ? t('notes.clampedList', { named, count: clamped.length - 3 }) : named;
}

/** Checks a density; returns the density to use and a note when it was not usable as given. */
export function checkDensity(density: number | null, fallback: number, what: string): { densityKgPerM3: number; note: string | null } {
  const { low, high } = DENSITY_RANGE_KG_PER_M3;
  if (density === null) return { densityKgPerM3: fallback, note: null };
  if (!Number.isFinite(density)) {
    return { densityKgPerM3: fallback, note: t('notes.densityNotNumber', { what, value: formatValue(density), fallback: formatValue(fallback) }) };
  }
  if (density < low || density > high) {
    const clamped = Math.min(high, Math.max(low, density));
    return { densityKgPerM3: clamped, note: t('notes.densityOutside', { what, value: formatValue(density), low, high, clamped: formatValue(clamped) }) };
  }
  return { densityKgPerM3: density, note: null };
}

/** Validates `candidate` against a model's latents. `what` names the source in the sentences
 * ("The link", "The state file"). */
export function checkBodyState(candidate: StateCandidate, latents: readonly LatentInfo[], what: string,
  defaultDensity = DEFAULT_DENSITY_KG_PER_M3): CheckedState {
  const notes: string[] = [];
  const density = checkDensity(candidate.densityKgPerM3, defaultDensity, what);
  if (density.note) notes.push(density.note);
  const { code } = candidate;
  if (code.length !== latents.length) {
    notes.unshift(t(candidate.sex === 'female' ? 'notes.codeLengthFemale' : 'notes.codeLengthMale',
      { what, count: code.length, expected: latents.length }));
    return { state: null, notes };
  }
  const unreadable = latents.filter((_, i) => !Number.isFinite(code[i]));
  if (unreadable.length > 0) {
    const first = unreadable[0];
    const more = unreadable.length > 1 ? t('notes.unreadableMore', { count: unreadable.length - 1 }) : '';
    notes.unshift(t('notes.unreadable', { what, name: first.name, value: formatValue(code[first.index]), more }));
    return { state: null, notes };
  }
  const clamped: { name: string; from: number; to: number }[] = [];
  const checked = latents.map((latent, i) => {
    const { low, high } = latentRange(latent);
    const value = Math.min(high, Math.max(low, code[i]));
    // A link stores float32: a value clamped once may come back a rounding step outside.
    if (Math.abs(value - code[i]) > ROUNDING_SIGMAS * (latent.sigma || 1)) clamped.push({ name: latent.name, from: code[i], to: value });
    return value;
  });
  if (clamped.length > 0) {
    notes.unshift(t(clamped.length === 1 ? 'notes.clampedOne' : 'notes.clampedMany',
      { what, count: clamped.length, limit: LATENT_LIMIT_SIGMAS, list: listClamped(clamped) }));
  }
  return { state: { sex: candidate.sex, code: checked, densityKgPerM3: density.densityKgPerM3 }, notes };
}
