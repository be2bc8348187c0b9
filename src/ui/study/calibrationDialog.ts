/** The life-size calibration dialog: the clinician holds a bank card (or a ruler) against the
 * screen and resizes an outline until it matches, by dragging its handle or by arrow keys on
 * the outline (a slider to assistive technology). It resolves with CSS px per cm, or null when
 * cancelled; nothing changes until the size is accepted. */
import { formatNumber, t } from '../i18n';
import {
  clampPxPerCm, keyStepPx, lengthFromPxPerCm, NOMINAL_PX_PER_CM, pxPerCmFromLength, referenceHeightPx,
  type CalibrationReference,
} from './calibrationReference';

export interface CalibrationOptions {
  /** Where the last calibration stood; CSS's nominal 37.8 px/cm when absent. */
  initialPxPerCm?: number;
  /** The element the dialog is added to (default: document.body). */
  host?: HTMLElement;
}

/** Room the dialog keeps beside the outline, so the handle stays on screen. */
const SIDE_ROOM_PX = 96;
const RULER_BAR_PX = 28;
const HANDLE_PX = 44;

let dialogs = 0;

function node<K extends keyof HTMLElementTagNameMap>(tag: K, className: string, text?: string): HTMLElementTagNameMap[K] {
  const element = document.createElement(tag);
  element.className = className;
  if (text !== undefined) element.textContent = text;
  return element;
}

export function openCalibrationDialog(options: CalibrationOptions = {}): Promise<number | null> {
  const id = `calibration-${++dialogs}`;
  const returnFocus = document.activeElement instanceof HTMLElement ? document.activeElement : null;
  const dialog = node('dialog', 'calibration-dialog');
  dialog.setAttribute('aria-labelledby', `${id}-title`);
  Object.assign(dialog.style, { maxWidth: '96vw', width: 'max-content', minWidth: 'min(36rem, 96vw)' });
  const title = node('h2', 'calibration-title', t('results.calibration.title'));
  title.id = `${id}-title`;

  let reference: CalibrationReference = 'card';
  const maxLength = (): number => Math.max(100, window.innerWidth - SIDE_ROOM_PX);
  let pxPerCm = clampPxPerCm(options.initialPxPerCm ?? NOMINAL_PX_PER_CM, reference, maxLength());

  const choice = node('fieldset', 'calibration-reference');
  choice.append(node('legend', '', t('results.calibration.reference')));
  const radios = (['card', 'ruler'] as const).map((value) => {
    const label = node('label', 'calibration-choice');
    const input = document.createElement('input');
    Object.assign(input, { type: 'radio', name: `${id}-reference`, value, checked: value === reference });
    label.append(input, ` ${t(`results.calibration.${value}`)}`);
    choice.append(label);
    return input;
  });
  const intro = node('p', 'calibration-intro');
  const keys = node('p', 'note', t('results.calibration.keys'));

  const stage = node('div', 'calibration-stage');
  Object.assign(stage.style, { padding: `8px ${HANDLE_PX / 2}px ${HANDLE_PX / 2 + 8}px 8px`, overflow: 'hidden' });
  const outline = node('div', 'calibration-outline');
  outline.id = `${id}-outline`;
  outline.tabIndex = 0;
  outline.setAttribute('role', 'slider');
  outline.setAttribute('aria-label', t('results.calibration.outline'));
  outline.setAttribute('aria-orientation', 'horizontal');
  Object.assign(outline.style, {
    position: 'relative', boxSizing: 'border-box', border: '2px solid #1d6fd6', borderRadius: '3.18mm',
    background: 'rgba(29, 111, 214, 0.08)', touchAction: 'none',
  });
  const handle = node('span', 'calibration-handle');
  handle.setAttribute('aria-hidden', 'true');
  Object.assign(handle.style, {
    position: 'absolute', right: `-${HANDLE_PX / 2}px`, bottom: `-${HANDLE_PX / 2}px`, width: `${HANDLE_PX}px`, height: `${HANDLE_PX}px`,
    borderRadius: '50%', background: '#1d6fd6', opacity: '0.75', cursor: 'nwse-resize', touchAction: 'none',
  });
  outline.append(handle);
  stage.append(outline);

  const result = node('p', 'calibration-result');
  result.setAttribute('aria-live', 'polite');
  const zoom = node('p', 'note', t('results.calibration.zoom'));
  const buttons = node('div', 'calibration-buttons');
  Object.assign(buttons.style, { display: 'flex', gap: '0.6rem', justifyContent: 'flex-end' });
  const cancel = node('button', 'calibration-cancel', t('results.calibration.cancel'));
  cancel.type = 'button';
  const accept = node('button', 'calibration-accept', t('results.calibration.accept'));
  accept.type = 'button';
  buttons.append(cancel, accept);
  dialog.append(title, choice, intro, keys, stage, result, zoom, buttons);

  const render = (): void => {
    const length = lengthFromPxPerCm(pxPerCm, reference);
    const height = referenceHeightPx(length, reference);
    outline.style.width = `${length}px`;
    outline.style.height = `${height ?? RULER_BAR_PX}px`;
    outline.style.borderRadius = reference === 'card' ? `${0.318 * pxPerCm}px` : '0';
    // A ruler's bar carries a tick per centimetre, so the match can be read along it.
    outline.style.backgroundImage = reference === 'ruler'
      ? `repeating-linear-gradient(to right, #1d6fd6 0 1px, transparent 1px ${pxPerCm}px)` : 'none';
    outline.style.backgroundSize = reference === 'ruler' ? '100% 40%' : '';
    outline.style.backgroundRepeat = 'no-repeat';
    intro.textContent = t(reference === 'card' ? 'results.calibration.cardIntro' : 'results.calibration.rulerIntro');
    const max = lengthFromPxPerCm(clampPxPerCm(Infinity, reference, maxLength()), reference);
    const min = lengthFromPxPerCm(clampPxPerCm(0, reference), reference);
    outline.setAttribute('aria-valuemin', min.toFixed(2));
    outline.setAttribute('aria-valuemax', max.toFixed(2));
    outline.setAttribute('aria-valuenow', length.toFixed(2));
    const shown = { width: formatNumber(length, 1), pxPerCm: formatNumber(pxPerCm, 2) };
    outline.setAttribute('aria-valuetext', t('results.calibration.valueText', shown));
    result.textContent = t('results.calibration.result', shown);
    result.dataset.pxPerCm = String(pxPerCm);
  };
  const setLength = (lengthPx: number): void => {
    pxPerCm = clampPxPerCm(pxPerCmFromLength(lengthPx, reference), reference, maxLength());
    render();
  };

  for (const radio of radios) {
    radio.addEventListener('change', () => {
      if (!radio.checked) return;
      reference = radio.value as CalibrationReference;
      pxPerCm = clampPxPerCm(pxPerCm, reference, maxLength());
      render();
    });
  }

  // The page's shortcuts (undo, redo) must not edit the body behind a modal dialog.
  dialog.addEventListener('keydown', (event) => event.stopPropagation());
  outline.addEventListener('keydown', (event) => {
    const step = keyStepPx(event.key, event.shiftKey);
    if (step === null) return;
    event.preventDefault();
    setLength(lengthFromPxPerCm(pxPerCm, reference) + step);
  });

  let drag: { pointerId: number; startX: number; startLength: number } | null = null;
  handle.addEventListener('pointerdown', (event) => {
    event.preventDefault();
    handle.setPointerCapture(event.pointerId);
    drag = { pointerId: event.pointerId, startX: event.clientX, startLength: lengthFromPxPerCm(pxPerCm, reference) };
    outline.focus();
  });
  handle.addEventListener('pointermove', (event) => {
    if (drag?.pointerId === event.pointerId) setLength(drag.startLength + event.clientX - drag.startX);
  });
  const endDrag = (event: PointerEvent): void => {
    if (drag?.pointerId === event.pointerId) drag = null;
  };
  handle.addEventListener('pointerup', endDrag);
  handle.addEventListener('pointercancel', endDrag);

  return new Promise((resolve) => {
    let answer: number | null = null;
    const close = (value: number | null): void => {
      answer = value;
      dialog.close();
    };
    accept.addEventListener('click', () => close(pxPerCm));
    cancel.addEventListener('click', () => close(null));
    outline.addEventListener('keydown', (event) => {
      if (event.key === 'Enter') {
        event.preventDefault();
        close(pxPerCm);
      }
    });
    // Escape closes a modal dialog by itself; the answer then stays null.
    dialog.addEventListener('close', () => {
      dialog.remove();
      returnFocus?.focus();
      resolve(answer);
    }, { once: true });
    render();
    (options.host ?? document.body).append(dialog);
    dialog.showModal();
    outline.focus();
  });
}
