import { describe, expect, it } from 'vitest';
import { ACTIONS, redoAction, resetAction, undoAction, type Action } from '../../src/ui/actions';
import type { AppHub } from '../../src/ui/hub';
import { BodyStore } from '../../src/ui/bodyStore';

const key = (k: string, mods: Partial<Record<'ctrlKey' | 'metaKey' | 'shiftKey', boolean>> = {}): KeyboardEvent =>
  ({ key: k, ctrlKey: false, metaKey: false, shiftKey: false, ...mods }) as KeyboardEvent;

/** The action the one keydown handler would pick (the first whose key test takes the key). */
const picked = (event: KeyboardEvent): Action | undefined => ACTIONS.find((action) => action.keyTest?.(event));

describe('keyboard actions', () => {
  it('take Ctrl/⌘+Z as undo, Ctrl/⌘+Shift+Z and Ctrl/⌘+Y as redo, whatever the letter case', () => {
    expect(picked(key('z', { ctrlKey: true }))).toBe(undoAction);
    expect(picked(key('z', { metaKey: true }))).toBe(undoAction);
    expect(picked(key('Z', { ctrlKey: true, shiftKey: true }))).toBe(redoAction);
    expect(picked(key('z', { metaKey: true, shiftKey: true }))).toBe(redoAction);
    expect(picked(key('y', { ctrlKey: true }))).toBe(redoAction);
    expect(picked(key('Y', { metaKey: true }))).toBe(redoAction);
  });

  it('leave other keys alone (no modifier, other letters), and reset has no shortcut', () => {
    expect(picked(key('z'))).toBeUndefined();
    expect(picked(key('y', { shiftKey: true }))).toBeUndefined();
    expect(picked(key('x', { ctrlKey: true }))).toBeUndefined();
    expect(resetAction.keyTest).toBeUndefined();
  });

  it('perform on the hub\'s store: undo and redo step through its history, reset sets the mean code', () => {
    const store = new BodyStore({ sex: 'female', code: [0, 0], densityKgPerM3: 1010 });
    const hub = { store, loadedModel: { info: { mean_code: [0.5, 0.5] } } } as unknown as AppHub;
    store.setLatent(0, 1);
    undoAction.perform(hub);
    expect(store.state.code).toEqual([0, 0]);
    redoAction.perform(hub);
    expect(store.state.code).toEqual([1, 0]);
    resetAction.perform(hub);
    expect(store.state.code).toEqual([0.5, 0.5]);
    undoAction.perform(hub);
    expect(store.state.code).toEqual([1, 0]);
  });

  it('have distinct names and a label each', () => {
    expect(new Set(ACTIONS.map((a) => a.name)).size).toBe(ACTIONS.length);
    for (const action of ACTIONS) expect(action.label.length).toBeGreaterThan(0);
  });
});
