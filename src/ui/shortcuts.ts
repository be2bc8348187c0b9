/** The one keydown handler: a key goes to the first action whose key test takes it. Keys typed
 * into a number or text field are the field's (Ctrl+Z there undoes the typing, not the body). */
import type { Action } from './actions';
import type { AppHub } from './hub';

export function installShortcuts(hub: AppHub, actions: readonly Action[], target: Window = window): void {
  target.addEventListener('keydown', (event) => {
    const field = event.target;
    if (field instanceof HTMLInputElement && (field.type === 'number' || field.type === 'text')) return;
    const action = actions.find((candidate) => candidate.keyTest?.(event));
    if (!action) return;
    event.preventDefault();
    action.perform(hub);
  });
}
