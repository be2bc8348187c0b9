/** The kiosk's two dialogs: "Next person" asks before it forgets, and "Still there?" counts
 * down before the idle reset. Both are modal <dialog>s with their own buttons (never
 * window.confirm, which stops the page and cannot be styled for touch). */
import { element } from '../panels/dom';
import { onLanguageChange, t } from '../i18n';

export interface ConfirmDialog {
  /** Opens the question; `confirmed` runs on "Start over". */
  ask(confirmed: () => void): void;
}

export function mountNextPersonDialog(parent: HTMLElement): ConfirmDialog {
  const title = element('h2', { id: 'kiosk-next-title' });
  const text = element('p');
  const yes = element('button', { type: 'button', className: 'kiosk-primary' });
  const no = element('button', { type: 'button' });
  const words = (): void => {
    title.textContent = t('kiosk.nextPersonTitle');
    text.textContent = t('kiosk.nextPersonText');
    yes.textContent = t('kiosk.startOver');
    no.textContent = t('kiosk.cancel');
  };
  words();
  onLanguageChange(words);
  const dialog = element('dialog', { className: 'kiosk-dialog kiosk-next-dialog' }, title, text,
    element('div', { className: 'kiosk-dialog-buttons' }, no, yes));
  dialog.setAttribute('aria-labelledby', title.id);
  parent.append(dialog);
  let onYes: (() => void) | null = null;
  no.addEventListener('click', () => dialog.close());
  yes.addEventListener('click', () => {
    dialog.close();
    onYes?.();
  });
  return {
    ask(confirmed) {
      onYes = confirmed;
      if (!dialog.open) dialog.showModal();
      no.focus();
    },
  };
}

export interface IdlePrompt {
  show(secondsLeft: number): void;
  hide(): void;
  /** The page is being forgotten: the prompt says so and offers nothing more. */
  forgetting(): void;
}

export function mountIdlePrompt(parent: HTMLElement, stillHere: () => void): IdlePrompt {
  const title = element('h2', { id: 'kiosk-idle-title' });
  const countdown = element('p', { className: 'kiosk-countdown' });
  countdown.setAttribute('aria-live', 'polite');
  const button = element('button', { type: 'button', className: 'kiosk-primary' });
  let forgotten = false;
  const words = (): void => {
    title.textContent = t(forgotten ? 'kiosk.startingOver' : 'kiosk.stillThereTitle');
    button.textContent = t('kiosk.stillHere');
    const seconds = countdown.dataset.seconds;
    countdown.textContent = forgotten || seconds === undefined ? '' : t('kiosk.stillThereText', { seconds: Number(seconds) });
  };
  words();
  onLanguageChange(words);
  const dialog = element('dialog', { className: 'kiosk-dialog kiosk-idle-dialog' }, title, countdown,
    element('div', { className: 'kiosk-dialog-buttons' }, button));
  dialog.setAttribute('aria-labelledby', title.id);
  // Escape would close the dialog without telling the clock: it counts as "still here".
  dialog.addEventListener('cancel', (event) => {
    event.preventDefault();
    stillHere();
  });
  button.addEventListener('click', stillHere);
  parent.append(dialog);
  return {
    show(secondsLeft) {
      countdown.dataset.seconds = String(secondsLeft);
      words();
      if (!dialog.open) {
        dialog.showModal();
        button.focus();
      }
    },
    hide() {
      if (dialog.open) dialog.close();
    },
    forgetting() {
      forgotten = true;
      words();
      button.hidden = true;
      if (!dialog.open) dialog.showModal();
    },
  };
}
