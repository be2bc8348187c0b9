/** Names of the bundle's measurements and latents in the page's language (the bundle's names
 * stay the keys), and the UI's precision for centimeters. */
import { formatFixed, hasString, language, t } from './i18n';

/** A measurement's name as a label ("Waist circumference"); a name the catalogs do not know
 * (a retrained bundle's) is spelled out from the bundle's own name. */
export function measurementLabel(name: string): string {
  const key = `body.measure.${name}`;
  if (hasString(key)) return t(key);
  const words = name.replace(/_circumference$/, ' circumference').replace(/_length$/, ' length').replace(/_/g, ' ');
  return words.charAt(0).toUpperCase() + words.slice(1);
}

/** A measurement's name inside a sentence: English lowers its first letter, German nouns keep theirs. */
export function measurementInSentence(name: string): string {
  const label = measurementLabel(name);
  return language() === 'de' ? label : label.charAt(0).toLowerCase() + label.slice(1);
}

/** A learned latent's label ("skeleton 03"): its group and number from the bundle's name. */
export function latentLabel(name: string): string {
  const match = /^(skeleton|soft)_(\w+)$/.exec(name);
  if (!match) return name.replace(/_/g, ' ');
  return t(match[1] === 'skeleton' ? 'body.latentSkeleton' : 'body.latentSoft', { number: match[2] });
}

/** One decimal, the UI's precision for centimeters, in the page's number convention. */
export const formatCm = (value: number): string => formatFixed(value, 1);
