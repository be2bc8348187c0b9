/** A fit's quality and range in words a clinician reads at a glance: how close the fitted skin
 * lies to the scan, and whether the fitted body lies outside the bodies the model was trained
 * on (named by the measurements and their range in cm). Pure: no DOM. */
import type { LatentInfo, Sex } from '../model/bundleTypes';
import { codeToCentimeters, toSigma } from '../model/latentSpace';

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

const other = (sex: Sex): Sex => (sex === 'female' ? 'male' : 'female');

export function describeFitQuality({ maeMm, code, latents, sex, heightM }: FitQualityInput): FitQuality {
  const level: FitQualityLevel = !(maeMm <= POOR_FIT_MM) ? 'poor' : maeMm <= GOOD_FIT_MM ? 'good' : 'fair';
  const sentences: string[] = [];
  if (level === 'good') sentences.push(`Good fit: the fitted skin lies on average ${maeMm.toFixed(1)} mm from the scan.`);
  else if (level === 'fair') {
    sentences.push(`Fair fit: the fitted skin lies on average ${maeMm.toFixed(1)} mm from the scan (good fits are under ${GOOD_FIT_MM} mm); ` +
      `check the overlay and the heatmap before relying on it. If the scan is of a ${other(sex)} body, fit it with the ${other(sex)} model ` +
      `(this is the ${sex} model).`);
  } else {
    sentences.push(`Poor fit: the fitted skin lies on average ${Number.isFinite(maeMm) ? maeMm.toFixed(0) : '?'} mm from the scan ` +
      `(good fits are under ${GOOD_FIT_MM} mm). The scan may be of a ${other(sex)} body (this is the ${sex} model), lie outside ` +
      'the bodies the model was trained on, or not be registered to the template.');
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
      outside.push(`${latent.name.replace(/_/g, ' ')} ${value.toFixed(1)} cm (the model covers ` +
        `${Math.min(low, high).toFixed(1)}–${Math.max(low, high).toFixed(1)} cm)`);
    } else if (Math.abs(z) > LEARNED_RANGE_SIGMAS) learnedOutside++;
  });
  if (outside.length > 0 || learnedOutside > 0) {
    const parts = [...outside];
    if (learnedOutside > 0) parts.push(`${learnedOutside} shape latent${learnedOutside === 1 ? '' : 's'} beyond ±${LEARNED_RANGE_SIGMAS} σ`);
    sentences.push(`Outside the model's range: this ${(heightM * 100).toFixed(0)} cm body needs ${parts.join('; ')}. ` +
      'Fit and edits are less reliable there.');
  }
  return { level: outside.length > 0 && level === 'good' ? 'fair' : level, outsideRange, text: sentences.join(' ') };
}
