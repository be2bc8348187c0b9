/** The checks of the clinician's set-up: each field's value, or the sentence that says what is
 * wrong with it (from the study catalog, in the page's language). */
import { t } from '../i18n';
import { PX_PER_CM_RANGE } from './calibrationReference';

export const PARTICIPANT_CODE_MAX = 32;
export const GUARD_CODE_MIN = 4;
/** The calibration's range of CSS px per cm (calibrationReference.ts), typed or measured. */
export { PX_PER_CM_RANGE };

export type Checked<T> = { ok: true; value: T } | { ok: false; message: string };

/** A pseudonymous code: short and plain, so a name with spaces does not fit. */
export function checkParticipantCode(raw: string): Checked<string> {
  const code = raw.trim();
  if (code === '') return { ok: false, message: t('study.codeEmpty') };
  if (code.length > PARTICIPANT_CODE_MAX) return { ok: false, message: t('study.codeTooLong', { max: PARTICIPANT_CODE_MAX }) };
  if (!/^[\p{L}\p{N}._-]+$/u.test(code)) return { ok: false, message: t('study.codeChars') };
  return { ok: true, value: code };
}

export function checkGuardCode(raw: string): Checked<string> {
  if (raw.length < GUARD_CODE_MIN) return { ok: false, message: t('study.guardShort', { min: GUARD_CODE_MIN }) };
  return { ok: true, value: raw };
}

/** Empty: not calibrated. */
export function checkPxPerCm(raw: string): Checked<number | null> {
  const text = raw.trim().replace(',', '.');
  if (text === '') return { ok: true, value: null };
  const value = Number(text);
  if (!Number.isFinite(value) || value < PX_PER_CM_RANGE.min || value > PX_PER_CM_RANGE.max) {
    return { ok: false, message: t('study.pxPerCmBad', PX_PER_CM_RANGE) };
  }
  return { ok: true, value };
}

/** A number the clinician typed, with a dot or a decimal comma, inside `range`. */
function checkNumber(raw: string, range: { min: number; max: number }, message: string): Checked<number> {
  const value = Number(raw.trim().replace(',', '.'));
  if (raw.trim() === '' || !Number.isFinite(value) || value < range.min || value > range.max) return { ok: false, message: t(message, range) };
  return { ok: true, value };
}

export const checkStatureCm = (raw: string, range: { min: number; max: number }): Checked<number> =>
  checkNumber(raw, range, 'study.statureBad');
export const checkWeightKg = (raw: string, range: { min: number; max: number }): Checked<number> =>
  checkNumber(raw, range, 'study.weightBad');
