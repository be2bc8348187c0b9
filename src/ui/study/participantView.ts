/** The participant view: the 3D view large and nothing else of the app, the task's words and
 * controls in big targets, a progress bar without numbers, and a way back to the clinician that
 * asks for the guard code. It is the runner's stage: it shows each trial's body and asks. */
import type { ForcedChoiceAnswer } from '../../study/trialLog';
import { t } from '../i18n';
import { element } from '../panels/dom';
import type { TrialEvents, TrialStage } from './sessionRunner';
import type { StudyBodies } from './studyBodies';
import type { PlannedAdjustment, PlannedForcedChoice } from './trialPlan';

/** The dial's step in % BMI for an arrow key, and for PageUp / PageDown. */
export const DIAL_STEP_PCT = 0.5;
export const DIAL_PAGE_PCT = 5;

/** Words for a dial position (the participant sees no number, and neither does her screen reader). */
function dialWords(valuePct: number): string {
  if (valuePct < 0) return t('study.dialValueThinner');
  if (valuePct > 0) return t('study.dialValueHeavier');
  return t('study.dialValueMiddle');
}

export class ParticipantView implements TrialStage {
  readonly root: HTMLElement;
  private readonly prompt: HTMLElement;
  private readonly controls: HTMLElement;
  private readonly pair: HTMLElement;
  private readonly turnRow: HTMLElement;
  private readonly progressBar: HTMLProgressElement;
  private readonly guard: HTMLFormElement;
  private readonly guardInput: HTMLInputElement;
  private readonly guardMessage: HTMLElement;
  private readonly leaveButton: HTMLButtonElement;
  /** The turntable condition's listeners on the view, removed with the trial. */
  private turnEvents: TrialEvents | null = null;
  private retake: (() => Promise<void>) | null = null;
  private dragStart: { x: number; y: number } | null = null;
  private readonly blockShortcuts = (event: KeyboardEvent): void => {
    // The app's shortcuts (undo, redo) would change the body under the participant.
    if (event.ctrlKey || event.metaKey) {
      event.stopImmediatePropagation();
      event.preventDefault();
    }
  };

  constructor(host: HTMLElement, private readonly bodies: StudyBodies, private readonly canvas: HTMLCanvasElement,
    private readonly checkGuard: (code: string) => boolean, private readonly onLeave: () => void) {
    this.prompt = element('p', { className: 'study-prompt', id: 'study-prompt' });
    this.prompt.setAttribute('aria-live', 'polite');
    this.controls = element('div', { className: 'study-controls' });
    this.pair = element('div', { className: 'study-pair', hidden: true });
    this.turnRow = element('div', { className: 'study-turn', hidden: true },
      this.button(t('study.turnLeft'), () => this.turn(-1), 'study-turn-left'),
      this.button(t('study.turnRight'), () => this.turn(1), 'study-turn-right'));

    this.progressBar = element('progress', { className: 'study-progress', max: 1, value: 0 });
    this.progressBar.setAttribute('aria-label', t('study.progress'));
    this.leaveButton = this.button(t('study.leave'), () => this.openGuard(), 'study-leave');
    this.guardInput = element('input', { type: 'password', id: 'study-guard-input', autocomplete: 'off' });
    this.guardMessage = element('p', { className: 'study-guard-message', role: 'alert' });
    const guardLabel = element('label', { htmlFor: 'study-guard-input' }, t('study.guardPrompt'));
    const cancel = this.button(t('study.guardCancel'), () => this.closeGuard(), 'study-guard-cancel');
    const submit = element('button', { type: 'submit', className: 'study-guard-submit' }, t('study.guardSubmit'));
    this.guard = element('form', { className: 'study-guard', hidden: true }, guardLabel, this.guardInput, submit, cancel, this.guardMessage);
    this.guard.addEventListener('submit', (event) => {
      event.preventDefault();
      if (this.checkGuard(this.guardInput.value)) {
        this.closeGuard();
        this.onLeave();
      } else {
        this.guardMessage.textContent = t('study.guardWrong');
        this.guardInput.select();
      }
    });
    const panel = element('div', { className: 'study-task' }, this.prompt, this.controls, this.turnRow, this.progressBar);
    // The body stands above the task's panel, however tall its controls make it.
    new ResizeObserver(() => document.body.style.setProperty('--study-task-height', `${panel.offsetHeight}px`)).observe(panel);
    this.root = element('section', { className: 'study-participant-view', hidden: true }, this.pair, panel, this.leaveButton, this.guard);
    this.root.setAttribute('aria-label', t('study.participantRegion'));
    // In a turning view the arrow keys turn the body wherever the focus is, but on the dial (whose
    // arrows move it) and in the guard code's field.
    this.root.addEventListener('keydown', (event) => {
      if (event.key !== 'ArrowLeft' && event.key !== 'ArrowRight') return;
      if (!this.turnEvents || event.target instanceof HTMLInputElement) return;
      event.preventDefault();
      this.turn(event.key === 'ArrowLeft' ? -1 : 1);
    });
    host.appendChild(this.root);
    canvas.addEventListener('pointerdown', (event) => {
      this.dragStart = { x: event.clientX, y: event.clientY };
    });
    canvas.addEventListener('pointerup', (event) => {
      const start = this.dragStart;
      this.dragStart = null;
      if (start && this.turnEvents && Math.hypot(event.clientX - start.x, event.clientY - start.y) > 4) this.turnEvents.viewChanged();
    });
  }

  /** Takes the screen: the rest of the app is hidden until `hide`. */
  show(): void {
    document.body.classList.add('study-participant');
    // The view is no stop of the Tab order here: its arrow keys would pan the camera.
    this.canvas.tabIndex = -1;
    window.addEventListener('keydown', this.blockShortcuts, { capture: true });
    this.root.hidden = false;
    this.wait();
  }

  hide(): void {
    document.body.classList.remove('study-participant', 'study-turntable');
    this.canvas.tabIndex = 0;
    window.removeEventListener('keydown', this.blockShortcuts, { capture: true });
    this.root.hidden = true;
    this.closeGuard();
    this.clearTrial();
  }

  setProgress(share: number): void {
    this.progressBar.value = Math.max(0, Math.min(1, share));
  }

  /** The end screen, until the clinician comes back with the guard code. */
  finished(): void {
    this.clearTrial();
    this.prompt.classList.add('finished');
    this.prompt.replaceChildren(element('strong', {}, t('study.finishedTitle')), ' ', t('study.finishedText'));
    this.setProgress(1);
    this.leaveButton.focus();
  }

  rest(signal: AbortSignal): Promise<void> {
    this.clearTrial();
    this.prompt.replaceChildren(element('strong', {}, t('study.breakTitle')), ' ', t('study.breakText'));
    return new Promise((resolve) => {
      const go = this.button(t('study.continue'), () => resolve(), 'study-continue');
      this.controls.replaceChildren(go);
      go.focus();
      signal.addEventListener('abort', () => this.controls.replaceChildren(), { once: true });
    });
  }

  async adjust(trial: PlannedAdjustment, events: TrialEvents, signal: AbortSignal): Promise<void> {
    const { block } = trial;
    await this.prepare(trial, events, async () => {
      await this.bodies.show(trial.startOffsetPct);
    });
    if (signal.aborted) return;
    const dial = element('input', { type: 'range', className: 'study-dial', id: 'study-dial' });
    const range = this.bodies.dialRange(block.dialRangePct);
    dial.min = String(range.min);
    dial.max = String(range.max);
    dial.step = String(DIAL_STEP_PCT);
    dial.value = String(trial.startOffsetPct);
    dial.setAttribute('aria-label', t('study.dialLabel'));
    const describe = (): void => dial.setAttribute('aria-valuetext', dialWords(Number(dial.value)));
    describe();
    const moved = (value: number): void => {
      const clamped = Math.min(range.max, Math.max(range.min, value));
      dial.value = String(clamped);
      describe();
      events.dialMoved(Number(dial.value));
      // A body the dial cannot reach leaves the last one shown; the next move asks again.
      this.bodies.dial(Number(dial.value)).catch(() => undefined);
    };
    dial.addEventListener('input', () => moved(Number(dial.value)));
    dial.addEventListener('keydown', (event) => {
      const steps: Record<string, number> = {
        ArrowLeft: -DIAL_STEP_PCT, ArrowDown: -DIAL_STEP_PCT, ArrowRight: DIAL_STEP_PCT, ArrowUp: DIAL_STEP_PCT,
        PageDown: -DIAL_PAGE_PCT, PageUp: DIAL_PAGE_PCT,
      };
      if (event.key in steps) {
        event.preventDefault();
        moved(Number(dial.value) + steps[event.key]);
      } else if (event.key === 'Home' || event.key === 'End') {
        event.preventDefault();
        moved(event.key === 'Home' ? range.min : range.max);
      }
    });
    const row = element('div', { className: 'study-dial-row' },
      element('span', { ariaHidden: 'true' }, t('study.dialThinner')), dial, element('span', { ariaHidden: 'true' }, t('study.dialHeavier')));
    const label = element('label', { htmlFor: 'study-dial', className: 'visually-hidden' }, t('study.dialLabel'));
    return new Promise<void>((resolve) => {
      const confirm = this.button(t('study.confirm'), () => resolve(), 'study-confirm');
      this.controls.replaceChildren(label, row, confirm);
      this.prompt.textContent = block.instruction;
      dial.focus();
      signal.addEventListener('abort', () => this.clearTrial(), { once: true });
    });
  }

  async choose(trial: PlannedForcedChoice, events: TrialEvents, signal: AbortSignal): Promise<ForcedChoiceAnswer> {
    const { block } = trial;
    const single = block.display === 'single';
    await this.prepare(trial, events, single
      ? () => this.bodies.show(trial.stimulusPct)
      : () => this.showPair(trial));
    return new Promise<ForcedChoiceAnswer>((resolve) => {
      if (signal.aborted) return;
      this.prompt.textContent = block.question;
      if (single) {
        const thinner = this.button(t('study.answerThinner'), () => resolve('thinner'), 'study-answer-thinner');
        const heavier = this.button(t('study.answerHeavier'), () => resolve('heavier'), 'study-answer-heavier');
        this.controls.replaceChildren(thinner, heavier);
        thinner.focus();
      } else {
        this.controls.replaceChildren();
        const left = this.pair.querySelector<HTMLButtonElement>('[data-side=left]');
        const right = this.pair.querySelector<HTMLButtonElement>('[data-side=right]');
        left?.addEventListener('click', () => resolve('left'));
        right?.addEventListener('click', () => resolve('right'));
        left?.focus();
      }
      signal.addEventListener('abort', () => this.clearTrial(), { once: true });
    });
  }

  /** The condition's body and view, then the stimulus; `shown` once it is on screen. */
  private async prepare(trial: PlannedAdjustment | PlannedForcedChoice, events: TrialEvents, stimulus: () => Promise<void>): Promise<void> {
    this.clearTrial();
    this.wait();
    const { block } = trial;
    await this.bodies.useIdentity(block.identity);
    this.bodies.setView(block.view);
    await stimulus();
    // Which trial is up, for the page's own tests and tools (an attribute, never shown).
    this.root.dataset.trial = `${trial.blockIndex}:${trial.trialIndex}`;
    const turntable = block.view === 'turntable';
    // A drag turns the live view; a pair's pictures turn by the buttons and keys.
    document.body.classList.toggle('study-turntable', turntable && !(block.kind === 'forced-choice' && block.display === 'pair'));
    this.turnRow.hidden = !turntable;
    this.turnEvents = turntable ? events : null;
    this.retake = turntable && block.kind === 'forced-choice' && block.display === 'pair'
      ? () => this.showPair(trial as PlannedForcedChoice) : null;
    // The stimulus counts as shown with the frame that draws it.
    await new Promise<void>((resolve) => requestAnimationFrame(() => resolve()));
    events.shown();
  }

  /** The true and the altered body side by side, as pictures of the view. */
  private async showPair(trial: PlannedForcedChoice): Promise<void> {
    await this.bodies.show(0);
    const own = await this.bodies.snapshot();
    await this.bodies.show(trial.stimulusPct);
    const altered = await this.bodies.snapshot();
    const picture = (side: 'left' | 'right'): HTMLButtonElement => {
      const source = side === trial.alteredSide ? altered : own;
      const label = side === 'left' ? t('study.bodyLeft') : t('study.bodyRight');
      const button = element('button', { type: 'button', className: 'study-body-choice' }, element('img', { src: source, alt: label }));
      button.dataset.side = side;
      button.setAttribute('aria-label', label);
      return button;
    };
    const previous = this.pair.querySelectorAll<HTMLButtonElement>('[data-side]');
    if (previous.length === 2) {
      // A turn keeps the answer buttons (and their listeners): only the pictures change.
      previous.forEach((button) => {
        const img = button.querySelector('img');
        if (img) img.src = button.dataset.side === trial.alteredSide ? altered : own;
      });
    } else {
      this.pair.replaceChildren(picture('left'), picture('right'));
    }
    this.pair.hidden = false;
    document.body.classList.add('study-pair-shown');
  }

  private turn(direction: -1 | 1): void {
    if (!this.turnEvents) return;
    this.bodies.turn(direction);
    this.turnEvents.viewChanged();
    if (this.retake) void this.retake();
  }

  private wait(): void {
    this.prompt.textContent = t('study.wait');
    this.controls.replaceChildren();
  }

  private clearTrial(): void {
    this.controls.replaceChildren();
    this.pair.replaceChildren();
    this.pair.hidden = true;
    this.turnRow.hidden = true;
    this.turnEvents = null;
    this.retake = null;
    document.body.classList.remove('study-pair-shown', 'study-turntable');
  }

  private openGuard(): void {
    this.guard.hidden = false;
    this.guardMessage.textContent = '';
    this.guardInput.value = '';
    this.guardInput.focus();
  }

  private closeGuard(): void {
    this.guard.hidden = true;
    this.guardInput.value = '';
    this.guardMessage.textContent = '';
  }

  private button(text: string, onClick: () => void, className: string): HTMLButtonElement {
    const button = element('button', { type: 'button', className }, text);
    button.addEventListener('click', onClick);
    return button;
  }
}
