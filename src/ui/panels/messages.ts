/** What the page says about itself: the notice line (what was refused or clamped), the error
 * banner, and the loading line over the view. */
import type { AppHub } from '../hub';
import { onLanguageChange, t } from '../i18n';
import { part } from './dom';

/** Notes as sentences (each ends with a full stop); none hides the line. */
export function mountNotice(hub: AppHub, root: HTMLElement): void {
  const text = part(root, '#notice-text');
  hub.signals.notice.add((notes) => {
    root.hidden = notes.length === 0;
    text.textContent = notes.map((note) => (/[.!?]$/.test(note) ? note : `${note}.`)).join(' ');
  });
  part(root, '#notice-close').addEventListener('click', () => hub.notice([]));
}

export function mountErrorBanner(hub: AppHub, root: HTMLElement): void {
  hub.signals.error.add((text) => {
    root.hidden = false;
    root.textContent = text;
  });
  hub.signals.errorCleared.add(() => {
    root.hidden = true;
  });
}

export function mountLoading(hub: AppHub, root: HTMLElement): void {
  // The line names the model loading (or the failure), so the page's generic text gives way.
  delete root.dataset.i18n;
  let words = 'page.loadingModel';
  const say = (key: string): void => {
    words = key;
    root.textContent = t(key);
  };
  onLanguageChange(() => say(words));
  hub.signals.modelLoading.add((sex) => {
    root.hidden = false;
    say(sex === 'female' ? 'page.loadingFemale' : 'page.loadingMale');
  });
  const hide = (): void => {
    if (!root.hidden) root.hidden = true; // set once: setting it again costs a style pass per decode
  };
  hub.signals.layersDrawn.add(hide);
  hub.signals.bodyShown.add(hide);
  hub.signals.error.add(() => {
    if (hub.modelPending) say('page.loadFailed');
  });
}
