/** A participant's body from her height and weight, when no scan is at hand: the stature is
 * found by moving the skeleton's torso and leg length inputs (along the bundle's edit
 * directions) until the measured height matches, then the BMI is set by the weight dial. */
import { centimeters } from '../../geometry/units';
import { centimetersToCode, codeToCentimeters, editAlong } from '../../model/latentSpace';
import type { AppHub } from '../hub';
import { t } from '../i18n';
import type { WeightControl } from './weightControl';

/** Centimetres of stature the search stops within. */
export const STATURE_TOLERANCE_CM = 0.5;
export const STATURE_MAX_STEPS = 6;
export const STATURE_RANGE_CM = { min: 130, max: 210 } as const;
export const WEIGHT_RANGE_KG = { min: 25, max: 250 } as const;

export interface MeasuredBody {
  statureCm: number;
  bmi: number;
  /** What the dial could not reach, in % of the target BMI (0 when reached). */
  bmiShortfallPct: number;
}

/** The torso and leg lengths for the next try: the stature still missing is shared between them
 * in proportion to their lengths, scaled by how much stature one centimetre of them gave so far. */
export function nextLengths(lengths: { torsoCm: number; legCm: number }, statureCm: number, targetCm: number, gain: number):
  { torsoCm: number; legCm: number } {
  const total = lengths.torsoCm + lengths.legCm;
  const change = (targetCm - statureCm) / gain;
  return { torsoCm: lengths.torsoCm + (change * lengths.torsoCm) / total, legCm: lengths.legCm + (change * lengths.legCm) / total };
}

function idle(hub: AppHub): Promise<void> {
  if (hub.shown.idle) return Promise.resolve();
  return new Promise((resolve, reject) => {
    hub.shown.onIdle(resolve);
    hub.onFailure(reject);
  });
}

export async function setStatureAndWeight(hub: AppHub, weight: WeightControl, statureCm: number, weightKg: number): Promise<MeasuredBody> {
  const latents = hub.latents();
  const torso = latents.find((l) => l.name === 'torso_length');
  const leg = latents.find((l) => l.name === 'leg_length');
  if (!torso || !leg) throw new Error('this model has no torso and leg length inputs to set the stature with');
  const directions = hub.loadedModel?.editDirections ?? null;
  await idle(hub);
  let gain = 1;
  let previous: { stature: number; sum: number } | null = null;
  for (let step = 0; step < STATURE_MAX_STEPS; step++) {
    const shown = hub.shown.readouts;
    if (!shown) throw new Error('the body has no readouts');
    const code = hub.store.state.code;
    const lengths = { torsoCm: codeToCentimeters(torso, code[torso.index]), legCm: codeToCentimeters(leg, code[leg.index]) };
    const sum = lengths.torsoCm + lengths.legCm;
    if (previous && Math.abs(sum - previous.sum) > 1e-6) {
      const measured = (shown.heightCm - previous.stature) / (sum - previous.sum);
      // A gain far off one means the model answered something else too; keep the last good one.
      if (measured > 0.3 && measured < 3) gain = measured;
    }
    if (Math.abs(shown.heightCm - statureCm) <= STATURE_TOLERANCE_CM) break;
    previous = { stature: shown.heightCm, sum };
    const next = nextLengths(lengths, shown.heightCm, statureCm, gain);
    let edited = editAlong(code, torso.index, centimetersToCode(torso, centimeters(next.torsoCm)), directions?.get(torso.index) ?? null);
    edited = editAlong(edited, leg.index, centimetersToCode(leg, centimeters(next.legCm)), directions?.get(leg.index) ?? null);
    hub.setCheckedCode(edited, () => t('study.whatStature'));
    await idle(hub);
  }
  const afterStature = hub.shown.readouts;
  if (!afterStature) throw new Error('the body has no readouts');
  const targetBmi = weightKg / (statureCm / 100) ** 2;
  weight.rebase();
  const asked = (targetBmi / afterStature.bmi - 1) * 100;
  const percent = Math.min(weight.range.max, Math.max(weight.range.min, asked));
  await weight.set(percent);
  await idle(hub);
  const final = hub.shown.readouts ?? afterStature;
  return { statureCm: final.heightCm, bmi: final.bmi, bmiShortfallPct: ((targetBmi - final.bmi) / targetBmi) * 100 };
}
