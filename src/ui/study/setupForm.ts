/** The clinician's set-up: the participant code, whose body, the protocol (a shipped example
 * or a file, its errors listed by field), the guard code and the screen calibration. `collect`
 * gives the checked set-up, or marks each field that is wrong and gives null. */
import { parseProtocol, plannedTrials, protocolSha256, type Protocol, type ProtocolError } from '../../study/protocol';
import { formatNumber, t } from '../i18n';
import { openCalibrationDialog } from './calibrationDialog';
import type { LiveWords } from './liveWords';
import { element } from '../panels/dom';
import { STATURE_RANGE_CM, WEIGHT_RANGE_KG } from './bodyFromMeasures';
import {
  checkGuardCode, checkParticipantCode, checkPxPerCm, checkStatureCm, checkWeightKg, GUARD_CODE_MIN, type Checked,
} from './setupChecks';
import type { ScreenCalibration } from './sessionFiles';

/** Whose body: the one shown, or the model body set to a height and weight. */
export type ParticipantBody = { kind: 'shown' } | { kind: 'measures'; statureCm: number; weightKg: number };

export interface SessionSetup {
  participantCode: string;
  body: ParticipantBody;
  guardCode: string;
  protocol: Protocol;
  protocolSha256: string;
  calibration: ScreenCalibration;
}

/** The examples in public/protocols/, by file name. */
export const EXAMPLE_PROTOCOLS = [
  { file: 'adjustment.json', label: 'study.protocolAdjustment' },
  { file: 'constant-stimuli.json', label: 'study.protocolConstant' },
  { file: 'staircase.json', label: 'study.protocolStaircase' },
] as const;

interface LoadedProtocol {
  protocol: Protocol;
  sha256: string;
}

let fieldCount = 0;

/** A labelled field with its hint and its error line. */
function field(label: Node, input: HTMLInputElement | HTMLSelectElement, hint?: Node): { row: HTMLElement; error: HTMLElement } {
  const id = `study-field-${++fieldCount}`;
  input.id ||= id;
  const error = element('p', { className: 'study-field-error', id: `${input.id}-error` });
  const children: (Node | string)[] = [element('label', { htmlFor: input.id }, label), input];
  if (hint) {
    const hintLine = element('p', { className: 'study-hint', id: `${input.id}-hint` }, hint);
    input.setAttribute('aria-describedby', `${hintLine.id} ${error.id}`);
    children.push(hintLine);
  } else {
    input.setAttribute('aria-describedby', error.id);
  }
  children.push(error);
  return { row: element('div', { className: 'study-field' }, ...children), error };
}

export class SetupForm {
  readonly root: HTMLElement;
  private readonly code = element('input', { type: 'text', id: 'study-participant-code', autocomplete: 'off', spellcheck: false, maxLength: 64 });
  private readonly guard = element('input', { type: 'password', id: 'study-guard-code', autocomplete: 'new-password' });
  private readonly pxPerCm = element('input', { type: 'text', id: 'study-px-per-cm', inputMode: 'decimal', autocomplete: 'off' });
  private readonly protocolSelect = element('select', { id: 'study-protocol' });
  private readonly protocolFile = element('input', { type: 'file', id: 'study-protocol-file', accept: 'application/json,.json' });
  private readonly protocolStatus = element('div', { className: 'study-protocol-status', id: 'study-protocol-status' });
  private readonly bodyNote = element('p', { className: 'study-hint' });
  private readonly bodyShown = element('input', { type: 'radio', name: 'study-body', checked: true, value: 'shown', id: 'study-body-shown' });
  private readonly bodyMeasures = element('input', { type: 'radio', name: 'study-body', value: 'measures', id: 'study-body-measures' });
  private readonly stature = element('input', { type: 'text', id: 'study-stature', inputMode: 'decimal', autocomplete: 'off' });
  private readonly weightKg = element('input', { type: 'text', id: 'study-weight', inputMode: 'decimal', autocomplete: 'off' });
  private readonly measures: HTMLElement;
  private readonly errors = new Map<string, HTMLElement>();
  private loaded: LoadedProtocol | null = null;
  /** The load in progress: a later choice wins over an earlier one still reading. */
  private loadTicket = 0;

  constructor(private readonly words: LiveWords, private readonly protocolsUrl: string, private readonly scanShown: () => boolean) {
    const w = (key: string, params: Record<string, string | number> = {}): Text => words.text(() => t(key, params));
    this.protocolSelect.append(element('option', { value: '' }, w('study.protocolChoose')),
      ...EXAMPLE_PROTOCOLS.map(({ file, label }) => element('option', { value: file }, w(label))));
    this.protocolSelect.addEventListener('change', () => {
      if (this.protocolSelect.value) void this.loadExample(this.protocolSelect.value);
    });
    this.protocolFile.addEventListener('change', () => {
      const file = this.protocolFile.files?.[0];
      if (file) void this.loadFile(file);
    });
    const code = field(w('study.participantCode'), this.code, w('study.participantCodeHint'));
    const protocol = field(w('study.protocol'), this.protocolSelect);
    const file = field(w('study.protocolFile'), this.protocolFile);
    const guard = field(w('study.guardCode'), this.guard, w('study.guardHint', { min: GUARD_CODE_MIN }));
    const px = field(w('study.pxPerCm'), this.pxPerCm, w('study.calibrationNone'));
    const stature = field(w('study.statureCm'), this.stature);
    const weightKg = field(w('study.weightKg'), this.weightKg);
    this.errors.set('code', code.error).set('protocol', protocol.error).set('guard', guard.error).set('px', px.error)
      .set('stature', stature.error).set('weight', weightKg.error);
    this.measures = element('div', { className: 'study-measures', hidden: true }, stature.row, weightKg.row);
    for (const radio of [this.bodyShown, this.bodyMeasures]) {
      radio.addEventListener('change', () => {
        this.measures.hidden = !this.bodyMeasures.checked;
      });
    }
    const body = element('fieldset', { className: 'study-body' }, element('legend', {}, w('study.bodyLegend')),
      element('label', {}, this.bodyShown, ' ', w('study.bodyShown')), this.bodyNote,
      element('label', {}, this.bodyMeasures, ' ', w('study.bodyMeasures')), this.measures);
    const calibrate = element('button', { type: 'button', id: 'study-calibrate' }, w('study.calibrate'));
    calibrate.addEventListener('click', () => void this.calibrate());
    const calibration = element('fieldset', { className: 'study-calibration' }, element('legend', {}, w('study.calibration')), px.row, calibrate);
    this.root = element('div', { className: 'study-setup' },
      element('p', {}, w('study.setupIntro')), code.row, body, protocol.row, file.row, this.protocolStatus, guard.row, calibration);
    this.refresh();
  }

  /** Updates what depends on the page (which body is shown). */
  refresh(): void {
    this.words.set(this.bodyNote, () => (this.scanShown() ? t('study.bodyShownScan') : t('study.bodyShownModel')));
  }

  /** The checked set-up, or null with every wrong field marked (the first one focused). */
  collect(): SessionSetup | null {
    const code = this.mark('code', this.code, () => checkParticipantCode(this.code.value));
    const guard = this.mark('guard', this.guard, () => checkGuardCode(this.guard.value));
    const px = this.mark('px', this.pxPerCm, () => checkPxPerCm(this.pxPerCm.value));
    const fromMeasures = this.bodyMeasures.checked;
    const stature = fromMeasures ? this.mark('stature', this.stature, () => checkStatureCm(this.stature.value, STATURE_RANGE_CM)) : 0;
    const weightKg = fromMeasures ? this.mark('weight', this.weightKg, () => checkWeightKg(this.weightKg.value, WEIGHT_RANGE_KG)) : 0;
    const protocolError = this.errors.get('protocol') as HTMLElement;
    this.words.set(protocolError, this.loaded ? null : () => t('study.protocolMissing'));
    this.protocolSelect.setAttribute('aria-invalid', String(!this.loaded));
    const firstWrong = [code === undefined && this.code, !this.loaded && this.protocolSelect, guard === undefined && this.guard,
      px === undefined && this.pxPerCm, stature === undefined && this.stature, weightKg === undefined && this.weightKg].find((x): x is HTMLInputElement | HTMLSelectElement => x instanceof HTMLElement);
    if (firstWrong || code === undefined || guard === undefined || px === undefined || stature === undefined
      || weightKg === undefined || !this.loaded) {
      firstWrong?.focus();
      return null;
    }
    const body: ParticipantBody = fromMeasures ? { kind: 'measures', statureCm: stature, weightKg } : { kind: 'shown' };
    return { participantCode: code, body, guardCode: guard, protocol: this.loaded.protocol, protocolSha256: this.loaded.sha256,
      calibration: { pxPerCm: px } };
  }

  /** After a session: the next participant starts from an empty code (the protocol stays). */
  clearParticipant(): void {
    this.code.value = '';
    this.guard.value = '';
    this.stature.value = '';
    this.weightKg.value = '';
  }

  /** The life-size calibration dialog; its result goes in the field (which a clinician may also type). */
  private async calibrate(): Promise<void> {
    const now = checkPxPerCm(this.pxPerCm.value);
    const initial = now.ok && now.value !== null ? now.value : undefined;
    const pxPerCm = await openCalibrationDialog(initial === undefined ? {} : { initialPxPerCm: initial });
    if (pxPerCm !== null) this.pxPerCm.value = formatNumber(pxPerCm, 2);
    this.pxPerCm.focus();
  }

  /** Marks a field by its check, worded again with the page's language. */
  private mark<T>(key: string, input: HTMLInputElement, check: () => Checked<T>): T | undefined {
    const error = this.errors.get(key) as HTMLElement;
    const checked = check();
    this.words.set(error, checked.ok ? null : () => {
      const again = check();
      return again.ok ? '' : again.message;
    });
    input.setAttribute('aria-invalid', String(!checked.ok));
    return checked.ok ? checked.value : undefined;
  }

  /** A kiosk's locked protocol (kiosk.json's `protocol`, a path under /protocols/): loaded, and
   * the choice of another one taken away. */
  lockProtocol(path: string): void {
    this.protocolSelect.disabled = true;
    this.protocolFile.disabled = true;
    this.protocolSelect.value = '';
    void this.loadExample(new URL(path.replace(/^\//, ''), document.baseURI).href);
  }

  private async loadExample(file: string): Promise<void> {
    const ticket = ++this.loadTicket;
    this.protocolFile.value = '';
    try {
      const response = await fetch(new URL(file, this.protocolsUrl));
      if (!response.ok) throw new Error(`HTTP ${response.status}`);
      const text = await response.text();
      if (ticket === this.loadTicket) await this.read(text, ticket);
    } catch (error) {
      if (ticket !== this.loadTicket) return;
      this.loaded = null;
      const reason = error instanceof Error ? error.message : String(error);
      this.showMessage(() => t('study.protocolFetchFailed', { reason }));
    }
  }

  private async loadFile(file: File): Promise<void> {
    const ticket = ++this.loadTicket;
    this.protocolSelect.value = '';
    try {
      const text = await file.text();
      if (ticket === this.loadTicket) await this.read(text, ticket);
    } catch (error) {
      if (ticket !== this.loadTicket) return;
      this.loaded = null;
      const reason = error instanceof Error ? error.message : String(error);
      this.showMessage(() => t('study.protocolFileFailed', { name: file.name, reason }));
    }
  }

  private async read(text: string, ticket: number): Promise<void> {
    const result = parseProtocol(text);
    if (!result.ok) {
      this.loaded = null;
      this.showErrors(result.errors);
      return;
    }
    const sha256 = await protocolSha256(text);
    if (ticket !== this.loadTicket) return;
    this.loaded = { protocol: result.protocol, sha256 };
    this.words.set(this.errors.get('protocol') as HTMLElement, null);
    this.protocolSelect.setAttribute('aria-invalid', 'false');
    const { title, blocks } = result.protocol;
    const counts = blocks.map(plannedTrials);
    const trials = counts.reduce<number>((a, n) => a + (n ?? 0), 0);
    const summary = (): string => (counts.some((n) => n === null)
      ? t('study.protocolSummaryOpen', { title, blocks: blocks.length })
      : t('study.protocolSummary', { title, blocks: blocks.length, trials }));
    this.protocolStatus.className = 'study-protocol-status ok';
    this.protocolStatus.replaceChildren(element('p', {}, this.words.text(summary)));
  }

  private showMessage(message: () => string): void {
    this.protocolStatus.className = 'study-protocol-status bad';
    this.protocolStatus.replaceChildren(element('p', { role: 'alert' }, this.words.text(message)));
  }

  private showErrors(errors: readonly ProtocolError[]): void {
    this.protocolStatus.className = 'study-protocol-status bad';
    const list = element('ul', {}, ...errors.map(({ path, message }) =>
      element('li', {}, element('code', {}, path || this.words.text(() => t('study.protocolWhole'))), ' ', message)));
    this.protocolStatus.replaceChildren(element('p', { role: 'alert' }, this.words.text(() => t('study.protocolErrors'))), list);
  }
}
