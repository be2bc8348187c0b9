/** Why registration refused a scan, in the page's language: from the figure the refusal rests
 * on (what was measured, its value, the limit it missed) when it names one, else the
 * registration's own sentence (English) without its full stop, for the page's words go on. */
import type { RefusalFigure } from '../../fit/registration/registrationTypes';
import { formatCount, formatFixed, t } from '../i18n';

export function refusalReason(message: string, figure?: RefusalFigure): string {
  if (!figure) return message.replace(/\.\s*$/, '');
  const { measure, value, limit } = figure;
  switch (measure) {
    case 'points':
      return t('scan.refusal.points', { value: formatCount(value), limit: formatCount(limit) });
    case 'height':
      return t(value > limit ? 'scan.refusal.tooTall' : 'scan.refusal.tooShort', { value: formatFixed(value, 2), limit: formatFixed(limit, 2) });
    case 'depth-to-height':
    case 'width-to-height':
      return t(`scan.refusal.${measure}`, { value: formatFixed(value, 2), limit: formatFixed(limit, 2) });
    case 'median-distance':
      return t('scan.refusal.median-distance', { value: formatFixed(value, 1), limit: formatFixed(limit, 0) });
    case 'coverage':
      return t('scan.refusal.coverage', { value: formatFixed(100 * value, 0), limit: formatFixed(100 * limit, 0) });
  }
}
