/** The body on screen and how current it is: the decoded (or settled, or fitted) layers in the
 * view, its bones, its readouts and tape, and the waits on it (idle, bones warped). The model
 * client's answers and the scan flow's persons come in here; panels hear of them by signals. */
import type { DecodedBody, DecodedLayers, SettledBody, WarpedBones } from '../model/protocol';
import type { PersonBody } from '../fit/scanSessionProtocol';
import type { BodyView } from '../view/bodyView';
import type { BodyStore } from './bodyStore';
import { computeReadouts, type BodyReadouts } from './readouts';
import type { HubSignals } from './signals';

/** What the body on screen depends on, from the hub. */
export interface ShownBodyHost {
  readonly view: BodyView;
  readonly store: BodyStore;
  readonly signals: HubSignals;
  /** No decode in flight or waiting. */
  modelIdle(): boolean;
  /** A model is being loaded (its first body is not decoded yet). */
  modelLoading(): boolean;
  /** A later body shown: an error of an earlier step no longer holds. */
  clearPassingFailure(): void;
}

export interface DecodeTimings {
  inferenceMs: number;
  workerMs: number;
  wrapInWorker: boolean;
}

export class ShownBody {
  body: DecodedBody | null = null;
  bones: Float32Array | null = null;
  /** Of the model worker's last bones, those tied to region E (they follow its skin). */
  boneRegionE: Uint8Array | null = null;
  /** The body shown after the model worker's collision step (null: the decoded body). */
  settled: SettledBody | null = null;
  readouts: BodyReadouts | null = null;
  /** The circumference whose tape line is drawn. */
  activeTape: string | null = null;
  /** The timings of the last layers drawn. */
  drawnTimings: DecodeTimings | null = null;
  firstBodyMs: number | null = null;
  decodes = 0;
  private drawnSkin: Float32Array | null = null;
  private isCurrent = false;
  private bonesCurrent = false;
  private idleWaiters: (() => void)[] = [];
  private boneWaiters: (() => void)[] = [];

  constructor(private readonly host: ShownBodyHost) {}

  /** Idle: the body of the current state is shown, with its bones (and so after its
   * collision step), and nothing is waiting to decode. */
  get idle(): boolean {
    return this.isCurrent && this.bonesCurrent && this.host.modelIdle();
  }

  get bonesAreCurrent(): boolean {
    return this.bonesCurrent;
  }

  onIdle(resolve: () => void): void {
    this.idleWaiters.push(resolve);
  }

  onBones(resolve: () => void): void {
    this.boneWaiters.push(resolve);
  }

  /** Resolves once the bones are warped into the body shown (see bonesAreCurrent). */
  bonesReady(): Promise<void> {
    return new Promise<void>((resolve) => this.boneWaiters.push(resolve));
  }

  /** The state changed or another body was asked for: what is shown is not current. */
  stale(): void {
    this.isCurrent = false;
    this.bonesCurrent = false;
  }

  /** Another model is loading: the body shown is not of the current state (its bones are
   * still those of that body). */
  awaitingModel(): void {
    this.isCurrent = false;
  }

  /** The state changed without a new code (density): the body shown is current, re-measured. */
  remeasured(): void {
    this.isCurrent = true;
    this.bonesCurrent = true;
    this.updateReadouts();
    this.flushIdle();
  }

  /** A model loaded: its template bones are shown until its first warp. */
  modelLoaded(templateBones: Float32Array): void {
    this.bones = templateBones;
  }

  /** A decode's first answer: the layers go to the view at once (the readings follow). */
  showLayers(layers: DecodedLayers): void {
    this.drawnSkin = layers.skin;
    this.host.view.setSkinAndWrap(layers.skin, layers.skinNormals, layers.wrap, layers.wrapNormals);
    this.drawnTimings = { inferenceMs: layers.inferenceMs, workerMs: layers.totalMs, wrapInWorker: layers.wrapInWorker };
    // The first body is on screen with the frame after its layers (its readouts follow).
    this.noteFirstBody();
    this.host.signals.layersDrawn.dispatch();
  }

  /** A whole body: a decode once its readings arrived, or a fitted person of the scan flow. */
  showDecoded(body: DecodedBody, latest: boolean): void {
    this.body = body;
    this.settled = null;
    this.decodes++;
    // A decode's layers are drawn already (showLayers): only the wrap's late normals are new.
    const drawn = body.skin === this.drawnSkin;
    if (drawn) this.host.view.setWrapNormals(body.wrapNormals);
    else this.host.view.setSkinAndWrap(body.skin, body.skinNormals, body.wrap, body.wrapNormals);
    this.updateReadouts();
    this.showTape();
    this.noteFirstBody();
    if (!drawn) this.host.signals.layersDrawn.dispatch();
    this.host.signals.bodyShown.dispatch();
    if (latest && !this.host.modelLoading()) {
      this.host.clearPassingFailure();
      this.isCurrent = true;
      this.flushIdle();
    }
  }

  /** The model worker's bones for the body shown, with that body after its collision step. */
  showBones(bones: WarpedBones): void {
    if (bones.settled) this.showSettled(bones.settled);
    this.host.signals.collisionStep.dispatch({ settled: bones.settled, modelView: true, failure: bones.collisionFailure });
    this.bones = bones.vertices;
    this.boneRegionE = bones.inRegionE;
    this.host.view.setBones(bones.vertices, bones.normals);
    this.bonesWarped();
  }

  /** A person of the scan flow, with its own bones. */
  showPerson(person: PersonBody, latest: boolean): void {
    this.showDecoded(person, latest);
    this.bones = person.bones;
    this.boneRegionE = null;
    this.host.signals.collisionStep.dispatch({ settled: null, modelView: false, failure: null });
    this.host.view.setBones(person.bones, person.boneNormals);
    this.bonesWarped();
  }

  /** A circumference row gained (name) or lost (null) the user's attention: show its tape. */
  setActiveTape(name: string | null): void {
    this.activeTape = name;
    this.showTape();
  }

  /** The decoded body after the model worker's collision step: the skin now shown, measured. */
  private showSettled(body: SettledBody): void {
    this.body = body;
    this.settled = body;
    this.host.view.setSkinAndWrap(body.skin, body.skinNormals, body.wrap, body.wrapNormals);
    this.updateReadouts();
    this.showTape();
  }

  private bonesWarped(): void {
    this.bonesCurrent = true;
    for (const resolve of this.boneWaiters.splice(0)) resolve();
    this.flushIdle();
  }

  private noteFirstBody(): void {
    if (this.firstBodyMs === null) this.host.view.afterNextRender(() => (this.firstBodyMs ??= performance.now()));
  }

  private flushIdle(): void {
    if (this.idle) for (const resolve of this.idleWaiters.splice(0)) resolve();
  }

  private updateReadouts(): void {
    if (!this.body) return;
    this.readouts = computeReadouts(this.body, this.host.store.state.densityKgPerM3);
    this.host.signals.readoutsShown.dispatch(this.readouts);
  }

  private showTape(): void {
    const tape = this.activeTape && this.body ? this.body.tapes[this.activeTape] ?? null : null;
    this.host.view.setTape(tape);
    this.host.signals.tapeShown.dispatch(this.activeTape);
  }
}
