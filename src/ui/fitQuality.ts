/** A fit's quality and range in words a clinician reads at a glance: how close the fitted skin
 * lies to the scan, and whether the fitted body lies outside the bodies the model was trained
 * on (named by the measurements and their range in cm). Pure: no DOM. */
import type { LatentInfo, Sex } from '../model/bundleTypes';
import { codeToCentimeters, toSigma } from '../model/latentSpace';
import { formatFixed, formatNumber, t } from './i18n';
import { measurementInSentence } from './labels';

/** Skin errors (mm, Eq. 10) for the words: the model's own test bodies fit at about 2–3 mm;
 * beyond 4 mm the fitted body visibly departs from the scan somewhere, beyond 8 mm everywhere. */
export const GOOD_FIT_MM = 4;
export const POOR_FIT_MM = 8;
/** Training codes lie within about ±3 σ of their mean (a measurement latent's σ is the
 * population's spread of that measurement); a fitted body beyond is outside the model's range. */
export const RANGE_SIGMAS = 3;
/** The learned latents are looser (their spread is what the training codes took). */
const LEARNED_RANGE_SIGMAS = 4;

export type FitQualityLevel = 'good' | 'fair' | 'poor';

export interface FitQualityInput {
  maeMm: number;
  code: ArrayLike<number>;
  latents: readonly LatentInfo[];
  sex: Sex;
  heightM: number;
}

export interface FitQuality {
  level: FitQualityLevel;
  /** Measurement latents outside the range, by name (for tests and the panel). */
  outsideRange: string[];
  text: string;
}

export function describeFitQuality({ maeMm, code, latents, sex, heightM }: FitQualityInput): FitQuality {
  const level: FitQualityLevel = !(maeMm <= POOR_FIT_MM) ? 'poor' : maeMm <= GOOD_FIT_MM ? 'good' : 'fair';
  const sentences: string[] = [];
  const female = sex === 'female';
  if (level === 'good') sentences.push(t('scan.good', { mm: formatFixed(maeMm, 1) }));
  else if (level === 'fair') sentences.push(t(female ? 'scan.fairFemale' : 'scan.fairMale', { mm: formatFixed(maeMm, 1), good: GOOD_FIT_MM }));
  else {
    sentences.push(t(female ? 'scan.poorFemale' : 'scan.poorMale',
      { mm: Number.isFinite(maeMm) ? formatFixed(maeMm, 0) : '?', good: GOOD_FIT_MM }));
  }
  const outside: string[] = [];
  const outsideRange: string[] = [];
  let learnedOutside = 0;
  latents.forEach((latent, i) => {
    const z = toSigma(latent, code[i]);
    if (latent.kind === 'measurement' && latent.measurement) {
      if (Math.abs(z) <= RANGE_SIGMAS) return;
      const low = codeToCentimeters(latent, latent.mean - RANGE_SIGMAS * latent.sigma);
      const high = codeToCentimeters(latent, latent.mean + RANGE_SIGMAS * latent.sigma);
      const value = codeToCentimeters(latent, code[i]);
      outsideRange.push(latent.name);
      outside.push(t('scan.outsideItem', { name: measurementInSentence(latent.name), value: formatFixed(value, 1),
        low: formatFixed(Math.min(low, high), 1), high: formatFixed(Math.max(low, high), 1) }));
    } else if (Math.abs(z) > LEARNED_RANGE_SIGMAS) learnedOutside++;
  });
  if (outside.length > 0 || learnedOutside > 0) {
    const parts = [...outside];
    if (learnedOutside > 0) {
      parts.push(t(learnedOutside === 1 ? 'scan.learnedOne' : 'scan.learnedMany', { count: learnedOutside, limit: LEARNED_RANGE_SIGMAS }));
    }
    sentences.push(t('scan.outside', { height: formatNumber(heightM * 100, 0), parts: parts.join('; ') }));
  }
  return { level: outside.length > 0 && level === 'good' ? 'fair' : level, outsideRange, text: sentences.join(' ') };
}
