/** The hub's event channel: one typed signal per thing that happened, so a panel reacts to the
 * others without holding them. Listeners run synchronously in the order they were added: a
 * panel's reaction lands in the same task as its cause (the test hook times decodes across it,
 * and the readouts are on the page before a waiting test reads them). */
import type { LoadedModel, SettledBody } from '../model/protocol';
import type { Sex } from '../model/bundleTypes';
import type { BodyState } from './bodyState';
import type { BodyReadouts } from './readouts';

export class Signal<Args extends unknown[] = []> {
  private readonly listeners: ((...args: Args) => void)[] = [];
  private readonly onceListeners: ((...args: Args) => void)[] = [];

  add(listener: (...args: Args) => void): void {
    this.listeners.push(listener);
  }

  /** Listens to the next dispatch only (after the lasting listeners); one added during a
   * dispatch waits for the next. */
  once(listener: (...args: Args) => void): void {
    this.onceListeners.push(listener);
  }

  dispatch(...args: Args): void {
    const once = this.onceListeners.splice(0);
    for (const listener of this.listeners) listener(...args);
    for (const listener of once) listener(...args);
  }
}

/** What the collision step did to the body shown (`modelView` false: a scan's person, whose
 * flow post-processes by its own steps). */
export interface CollisionStatus {
  settled: SettledBody | null;
  modelView: boolean;
  failure: string | null;
}

export interface HubSignals {
  /** A model (sex) is being loaded: its bodies follow once it is ready. */
  modelLoading: Signal<[Sex]>;
  /** A model is loaded and its topology is in the view (sliders are built on it). */
  modelLoaded: Signal<[LoadedModel]>;
  /** A state of the loaded model is being shown (its decode is asked for, or it needs none). */
  stateApplied: Signal<[BodyState]>;
  /** The model is about to be switched: anything tied to the old model's codes ends. */
  modelChanging: Signal;
  /** A decode's layers are in the view's buffers (its readouts may follow). */
  layersDrawn: Signal;
  /** A whole body is shown with its readouts. */
  bodyShown: Signal;
  readoutsShown: Signal<[BodyReadouts]>;
  /** The circumference whose tape is drawn (null: none). */
  tapeShown: Signal<[string | null]>;
  collisionStep: Signal<[CollisionStatus]>;
  /** Sentences saying what was refused or clamped; none: nothing to say any more. */
  notice: Signal<[readonly string[]]>;
  /** An error to show (the model, an asset, a worker); `errorCleared`: it no longer holds. */
  error: Signal<[string]>;
  errorCleared: Signal;
}

export function createSignals(): HubSignals {
  return {
    modelLoading: new Signal(), modelLoaded: new Signal(), stateApplied: new Signal(), modelChanging: new Signal(),
    layersDrawn: new Signal(), bodyShown: new Signal(), readoutsShown: new Signal(), tapeShown: new Signal(),
    collisionStep: new Signal(), notice: new Signal(), error: new Signal(), errorCleared: new Signal(),
  };
}
