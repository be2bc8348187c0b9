/** The one owner of the body state. Every edit goes through a command here, is recorded for
 * undo, and is announced to subscribers (view, readouts, URL, worker client), so later modes
 * (study, kiosk) are new views over the same store. */
import type { Sex } from '../model/bundleTypes';
import { editAlong } from '../model/latentSpace';
import { UndoHistory } from './history';
import { sameState, type BodyState } from './bodyState';

export type ChangeReason = 'edit' | 'undo' | 'redo' | 'replace';
export type StoreListener = (state: BodyState, previous: BodyState, reason: ChangeReason) => void;

export class BodyStore {
  private current: BodyState;
  private readonly history = new UndoHistory<BodyState>();
  private readonly listeners = new Set<StoreListener>();

  constructor(initial: BodyState) {
    this.current = initial;
  }

  get state(): BodyState {
    return this.current;
  }

  get canUndo(): boolean {
    return this.history.canUndo;
  }

  get canRedo(): boolean {
    return this.history.canRedo;
  }

  subscribe(listener: StoreListener): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /** One latent value (code units). Edits sharing `mergeKey` form one undo step. */
  setLatent(index: number, value: number, mergeKey?: string): void {
    const code = this.current.code.slice();
    code[index] = value;
    this.apply({ ...this.current, code }, mergeKey);
  }

  /** A measurement input (code units), the rest of the code moved along its edit direction
   * (latentSpace.editAlong; null: the input alone). Edits sharing `mergeKey` form one undo step. */
  setMeasurement(index: number, value: number, direction: Float64Array | null, mergeKey?: string): void {
    this.apply({ ...this.current, code: editAlong(this.current.code, index, value, direction) }, mergeKey);
  }

  /** A whole code at once (reset, random sample, loaded file): one undo step; codes sharing
   * `mergeKey` (the weight dial's drag) form one. */
  setCode(code: readonly number[], mergeKey?: string): void {
    this.apply({ ...this.current, code: code.slice() }, mergeKey);
  }

  /** Another model: its code space differs, so the code comes with it. */
  setSex(sex: Sex, code: readonly number[]): void {
    this.apply({ ...this.current, sex, code: code.slice() });
  }

  /** A whole state at once (a link followed, a state file loaded): one undo step. */
  setState(state: BodyState): void {
    this.apply({ sex: state.sex, code: state.code.slice(), densityKgPerM3: state.densityKgPerM3 });
  }

  setDensity(densityKgPerM3: number, mergeKey?: string): void {
    this.apply({ ...this.current, densityKgPerM3 }, mergeKey);
  }

  /** Replaces the state without an undo step (initial load from the URL). */
  replace(state: BodyState): void {
    const previous = this.current;
    this.current = state;
    this.history.clear();
    this.emit(previous, 'replace');
  }

  /** Ends the current drag: later edits start a new undo step. */
  endGesture(): void {
    this.history.seal();
  }

  undo(): void {
    const state = this.history.undo();
    if (state) this.move(state, 'undo');
  }

  redo(): void {
    const state = this.history.redo();
    if (state) this.move(state, 'redo');
  }

  private apply(next: BodyState, mergeKey?: string): void {
    if (sameState(next, this.current)) return;
    this.history.record(this.current, next, mergeKey);
    this.move(next, 'edit');
  }

  private move(next: BodyState, reason: ChangeReason): void {
    const previous = this.current;
    this.current = next;
    this.emit(previous, reason);
  }

  private emit(previous: BodyState, reason: ChangeReason): void {
    for (const listener of this.listeners) listener(this.current, previous, reason);
  }
}
