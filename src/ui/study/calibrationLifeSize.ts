/** Showing the body at true size once the screen is calibrated, and saying in words what
 * scale it got: life size, or the share of it that fits the screen. */
import type { BodyView } from '../../view/bodyView';
import type { LifeSizePlan } from '../../view/lifeSize';
import { formatNumber, t } from '../i18n';

export interface LifeSizeShown {
  plan: LifeSizePlan;
  message: string;
}

/** The sentence for a plan. A scale just short of 1 is not called life size. */
export function lifeSizeMessage(plan: LifeSizePlan, pxPerCm: number): string {
  if (plan.scale >= 1) return t('results.lifeSize.true', { pxPerCm: formatNumber(pxPerCm, 2) });
  return t('results.lifeSize.scaled', { percent: formatNumber(Math.floor(plan.scale * 100), 0) });
}

/** Moves the view's camera for life size on a screen of `pxPerCm`, for a body `statureM` tall. */
export function showLifeSize(view: BodyView, pxPerCm: number, statureM: number): LifeSizeShown {
  const plan = view.showLifeSize(pxPerCm, statureM);
  return { plan, message: lifeSizeMessage(plan, pxPerCm) };
}
