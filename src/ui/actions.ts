/** The user's commands that more than a button can ask for: each action owns its label, its
 * key test (the shortcut, if any) and what it does; ui/shortcuts.ts dispatches keys to them. */
import type { AppHub } from './hub';
import { t } from './i18n';

export interface Action {
  readonly name: string;
  /** What a button or a tooltip says, the shortcut included, in the page's language. */
  readonly label: string;
  /** Whether a keydown asks for this action (absent: no shortcut). */
  keyTest?(event: KeyboardEvent): boolean;
  perform(hub: AppHub): void;
}

/** Ctrl on most keyboards, ⌘ on Apple's. */
const withCommandKey = (event: KeyboardEvent, key: string): boolean =>
  (event.ctrlKey || event.metaKey) && event.key.toLowerCase() === key;

export const undoAction: Action = {
  name: 'undo',
  get label() {
    return t('page.undoTitle');
  },
  keyTest: (event) => withCommandKey(event, 'z') && !event.shiftKey,
  perform: (hub) => hub.store.undo(),
};

export const redoAction: Action = {
  name: 'redo',
  get label() {
    return t('page.redoTitle');
  },
  keyTest: (event) => (withCommandKey(event, 'z') && event.shiftKey) || withCommandKey(event, 'y'),
  perform: (hub) => hub.store.redo(),
};

export const resetAction: Action = {
  name: 'reset',
  get label() {
    return t('page.resetTitle');
  },
  perform: (hub) => {
    const model = hub.loadedModel;
    if (model) hub.store.setCode(model.info.mean_code);
  },
};

export const ACTIONS: readonly Action[] = [undoAction, redoAction, resetAction];
