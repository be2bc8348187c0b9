/** Undo, redo and reset: buttons for the actions of the same names, enabled as the store's
 * history allows. */
import { redoAction, resetAction, undoAction, type Action } from '../actions';
import type { AppHub } from '../hub';
import { onLanguageChange } from '../i18n';
import { part } from './dom';

export function mountHistory(hub: AppHub, root: HTMLElement): void {
  const button = (selector: string, action: Action): HTMLButtonElement => {
    const element = part<HTMLButtonElement>(root, selector);
    element.title = action.label;
    onLanguageChange(() => (element.title = action.label));
    element.addEventListener('click', () => action.perform(hub));
    return element;
  };
  const undo = button('#undo', undoAction);
  const redo = button('#redo', redoAction);
  button('#reset', resetAction);
  hub.store.subscribe(() => {
    undo.disabled = !hub.store.canUndo;
    redo.disabled = !hub.store.canRedo;
  });
}
