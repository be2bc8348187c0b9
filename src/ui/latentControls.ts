/** The Skeleton and Soft tissue tabs: a centimeter slider (with a typed field) per measurement
 * latent, and the learned latents in sigma units behind "show all". Edits go to the store;
 * a drag is one undo step (its input events share a merge key until `change`). A measurement
 * slider moves the code along the model's edit direction for it (latentSpace.EditDirections),
 * so that the body changes by what the slider says, where it says. */
import type { LatentInfo } from '../model/bundleTypes';
import { centimetersToCode, codeToCentimeters, fromSigma, latentRange, SLIDER_SIGMAS, toSigma, type EditDirections } from '../model/latentSpace';
import { centimeters, sigmas } from '../geometry/units';
import type { BodyStore } from './bodyStore';
import type { BodyState } from './bodyState';
import { formatCm, latentLabel, measurementLabel } from './labels';
import { formatFixed, t } from './i18n';

/** A value as an input's value (always dot-decimal, whatever the page's language). */
const inputCm = (value: number): string => value.toFixed(1);

interface LatentRow {
  latent: LatentInfo;
  row: HTMLElement;
  label: HTMLLabelElement;
  range: HTMLInputElement;
  typed: HTMLInputElement;
  /** The code value the row shows (NaN: not shown yet), so an update skips unchanged rows
   * without touching the DOM. */
  shownCode: number;
}

export interface LatentControlsEvents {
  /** A circumference row gained (name) or lost (null) the user's attention: show its tape. */
  activeMeasurement(name: string | null): void;
}

export class LatentControls {
  private rows: LatentRow[] = [];
  /** The words of each group's heading and "show all" button, rewritten on a language switch. */
  private groupTexts: (() => void)[] = [];
  private gesture = 0;
  private directions: EditDirections | null = null;

  constructor(private readonly panels: Record<'skeleton' | 'soft', HTMLElement>, private readonly store: BodyStore,
    private readonly events: LatentControlsEvents) {}

  /** Builds the rows for a model's latents (called on load and on sex switch). */
  build(latents: readonly LatentInfo[], directions: EditDirections | null): void {
    this.rows = [];
    this.groupTexts = [];
    this.directions = directions;
    for (const group of ['skeleton', 'soft'] as const) {
      const panel = this.panels[group];
      panel.replaceChildren();
      const mine = latents.filter((l) => l.group === group);
      const named = mine.filter((l) => l.kind === 'measurement');
      const unnamed = mine.filter((l) => l.kind !== 'measurement');
      const heading = document.createElement('h2');
      panel.append(heading, ...named.map((l) => this.row(l)));
      const more = document.createElement('div');
      more.hidden = true;
      more.id = `latents-${group}`;
      more.append(...unnamed.map((l) => this.row(l)));
      const toggle = document.createElement('button');
      toggle.type = 'button';
      toggle.className = 'show-all';
      toggle.setAttribute('aria-expanded', 'false');
      toggle.setAttribute('aria-controls', more.id);
      const texts = (): void => {
        heading.textContent = t(group === 'skeleton' ? 'body.skeletonLengths' : 'body.circumferences');
        toggle.textContent = t(more.hidden ? 'body.showAll' : 'body.hideAll', { count: unnamed.length });
      };
      toggle.addEventListener('click', () => {
        more.hidden = !more.hidden;
        toggle.setAttribute('aria-expanded', String(!more.hidden));
        texts();
      });
      this.groupTexts.push(texts);
      texts();
      panel.append(toggle, more);
    }
    this.relabel();
  }

  /** Writes every label, field name and spoken value in the page's language (after a build
   * and on a language switch). */
  relabel(): void {
    for (const text of this.groupTexts) text();
    for (const row of this.rows) {
      const { latent, label, typed } = row;
      const isMeasurement = latent.kind === 'measurement' && latent.measurement !== null;
      label.textContent = isMeasurement ? measurementLabel(latent.name) : latentLabel(latent.name);
      typed.setAttribute('aria-label', t(isMeasurement ? 'body.typedCm' : 'body.typedSigma', { label: label.textContent }));
      this.speakValue(row);
    }
  }

  /** The slider's value in words and units, for screen readers ("Waist circumference 82.4 centimetres"). */
  private speakValue({ latent, range, label }: LatentRow): void {
    const isMeasurement = latent.kind === 'measurement' && latent.measurement !== null;
    const value = Number(range.value);
    range.setAttribute('aria-valuetext', t(isMeasurement ? 'body.valueCm' : 'body.valueSigma',
      { label: label.textContent ?? '', value: isMeasurement ? formatCm(value) : formatFixed(value, 2) }));
  }

  private row(latent: LatentInfo): HTMLElement {
    const isMeasurement = latent.kind === 'measurement' && latent.measurement !== null;
    const id = `latent-${latent.index}`;
    const row = document.createElement('div');
    row.className = 'slider-row';
    row.dataset.latent = latent.name;
    const label = document.createElement('label');
    label.htmlFor = id;
    const range = document.createElement('input');
    range.type = 'range';
    range.id = id;
    const typed = document.createElement('input');
    typed.type = 'number';
    const low = latent.mean - SLIDER_SIGMAS * latent.sigma;
    const high = latent.mean + SLIDER_SIGMAS * latent.sigma;
    if (isMeasurement) {
      const a = codeToCentimeters(latent, low);
      const b = codeToCentimeters(latent, high);
      range.min = inputCm(Math.min(a, b));
      range.max = inputCm(Math.max(a, b));
      range.step = '0.1';
      typed.step = '0.1';
    } else {
      range.min = String(-SLIDER_SIGMAS);
      range.max = String(SLIDER_SIGMAS);
      range.step = '0.01';
      typed.step = '0.01';
    }
    const unit = document.createElement('span');
    unit.textContent = isMeasurement ? 'cm' : 'σ';
    const typedBox = document.createElement('span');
    typedBox.className = 'typed';
    typedBox.append(typed, unit);
    row.append(label, typedBox, range);

    const codeOf = (value: number): number => {
      const code = isMeasurement ? centimetersToCode(latent, centimeters(value)) : fromSigma(latent, sigmas(value));
      const { low, high } = latentRange(latent);
      return Math.min(high, Math.max(low, code));
    };
    const set = (code: number, mergeKey?: string): void => {
      if (isMeasurement) this.store.setMeasurement(latent.index, code, this.directions?.get(latent.index) ?? null, mergeKey);
      else this.store.setLatent(latent.index, code, mergeKey);
    };
    range.addEventListener('input', () => set(codeOf(Number(range.value)), `latent-${latent.index}-${this.gesture}`));
    range.addEventListener('change', () => {
      this.store.endGesture();
      this.gesture++;
    });
    typed.addEventListener('change', () => {
      const value = Number(typed.value);
      if (typed.value === '' || !Number.isFinite(value)) return;
      set(codeOf(value));
      this.store.endGesture();
    });
    if (latent.group === 'soft' && isMeasurement) {
      const show = (): void => this.events.activeMeasurement(latent.name);
      const hide = (): void => {
        if (!row.contains(document.activeElement)) this.events.activeMeasurement(null);
      };
      row.addEventListener('focusin', show);
      row.addEventListener('pointerenter', show);
      row.addEventListener('focusout', () => setTimeout(hide));
      row.addEventListener('pointerleave', hide);
    }
    this.rows.push({ latent, row, label, range, typed, shownCode: NaN });
    return row;
  }

  /** Shows the state's values (skips the field the user is typing in). Only the rows whose
   * code changed are written: a decode redraws a few sliders, not all 103 rows. */
  update(state: BodyState): void {
    const focused = document.activeElement;
    for (const row of this.rows) {
      const { latent, range, typed } = row;
      const code = state.code[latent.index];
      if (code === row.shownCode) continue;
      const value = latent.kind === 'measurement' && latent.measurement
        ? codeToCentimeters(latent, code)
        : toSigma(latent, code);
      const text = latent.kind === 'measurement' ? inputCm(value) : value.toFixed(2);
      if (focused !== range) range.value = text;
      if (focused !== typed) typed.value = text;
      this.speakValue(row);
      // A field being typed in is written once it is left (the next update sees it unshown).
      row.shownCode = focused === range || focused === typed ? NaN : code;
    }
  }
}
