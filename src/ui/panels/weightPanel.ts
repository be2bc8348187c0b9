/** The weight dial's panel: one range control, −30 … +30 % of the body's BMI, soft tissue only
 * (src/ui/weightDial.ts). Turns of the dial in a row, dragged or keyed (arrows 1 %, Page Up / Down
 * 10 %), are one undo step: undo goes back to the body before the dial. */
import type { AppHub } from '../hub';
import { formatNumber, onLanguageChange, t } from '../i18n';
import type { WeightDialOutcome } from '../weightDial';
import { element } from './dom';

const signed = (value: number): string => `${value > 0 ? '+' : value < 0 ? '−' : ''}${formatNumber(Math.abs(value), 1)}`;

export function mountWeightDial(hub: AppHub, before: HTMLElement): void {
  const dial = hub.weight;
  const heading = element('h2');
  const label = element('label');
  label.htmlFor = 'weight-dial';
  const range = element('input', { id: 'weight-dial', type: 'range', min: String(dial.range.min), max: String(dial.range.max), step: '1', value: '0' });
  const value = element('output', { id: 'weight-dial-value' });
  value.htmlFor.add('weight-dial');
  const bmi = element('p', { id: 'weight-dial-bmi', className: 'note' });
  const note = element('p', { className: 'note' });
  const status = element('p', { id: 'weight-dial-status', className: 'note' });
  status.setAttribute('aria-live', 'polite');
  const section = element('section', { className: 'weight' }, heading, element('div', { className: 'slider-row' }, label, range, value), bmi, note, status);
  before.before(section);

  let shownPercent = 0;
  let last: WeightDialOutcome | null = null;
  const write = (): void => {
    heading.textContent = t('weight.title');
    label.textContent = t('weight.label');
    note.textContent = t('weight.note');
    section.setAttribute('aria-label', t('weight.title'));
    range.value = String(shownPercent);
    value.textContent = t('weight.value', { value: signed(shownPercent) });
    range.setAttribute('aria-valuetext', t('weight.valueText', { value: signed(shownPercent) }));
    const readouts = hub.shown.readouts;
    bmi.textContent = last && readouts ? t('weight.bmi', { from: formatNumber(readouts.bmi / (1 + last.reachedPercent / 100), 1), to: formatNumber(readouts.bmi, 1) }) : '';
    const reachedShort = last && Math.abs(last.reachedPercent - last.askedPercent) > 0.5;
    status.textContent = reachedShort && last ? t('weight.reach', { min: signed(last.reach.min), max: signed(last.reach.max) }) : '';
  };

  range.addEventListener('input', () => {
    shownPercent = Number(range.value);
    write();
    if (!dial.baseCode) status.textContent = t('weight.preparing');
    dial.set(shownPercent).then((outcome) => {
      last = outcome;
      write();
    }, (error: unknown) => {
      status.textContent = t('weight.failed', { reason: error instanceof Error ? error.message : String(error) });
    });
  });
  // Another edit (a slider, undo, a new model) makes the body shown the dial's next 0 %.
  hub.store.subscribe(() => {
    if (dial.baseCode === null && shownPercent !== 0) {
      shownPercent = 0;
      last = null;
      write();
    }
  });
  hub.signals.readoutsShown.add(() => write());
  onLanguageChange(() => write());
  write();
}
