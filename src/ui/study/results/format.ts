/** Numbers of the results with their units, in the page's language (decimal comma in German),
 * and the names of a condition. */
import { formatNumber, t } from '../../i18n';
import type { ConditionKey, MeanAndSd } from '../../../study/summary';

/** A change in % BMI with its sign: "+4.2", "−3.1" (a true minus sign), "0". */
export function signed(value: number, digits = 1): string {
  const text = formatNumber(Math.abs(value), digits);
  if (text === formatNumber(0, digits)) return text;
  return `${value > 0 ? '+' : '−'}${text}`;
}

export const pctBmi = (value: number, digits = 1): string => t('results.pctBmi', { value: signed(value, digits) });
export const pct = (value: number, digits = 1): string => t('results.pct', { value: formatNumber(value, digits) });
export const kgm2 = (value: number): string => t('results.kgm2', { value: formatNumber(value, 1) });
export const pxPerCm = (value: number): string => t('results.pxPerCm', { value: formatNumber(value, 2) });

/** "mean ± SD", each with its unit; the mean alone when one answer gives no SD. */
export function meanSd(value: MeanAndSd | null, unit: (v: number) => string, sdUnit: (v: number) => string): string {
  if (!value) return t('results.noAnswers');
  if (value.sd === null) return t('results.sdNeedsTwo', { mean: unit(value.mean) });
  return t('results.meanSd', { mean: unit(value.mean), sd: sdUnit(value.sd) });
}

/** "Forced choice · own body · front view · one body". */
export function conditionName(key: ConditionKey): string {
  const parts = [t(`results.kind.${key.blockKind}`), t(`results.identity.${key.identity}`), t(`results.view.${key.view}`)];
  if (key.display) parts.push(t(`results.display.${key.display}`));
  return parts.join(' · ');
}

/** A size in % BMI (an SD, a JND): no sign. */
export const pctBmiSize = (value: number, digits = 1): string => t('results.pctBmi', { value: formatNumber(value, digits) });
