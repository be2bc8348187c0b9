/** The UI thread's handle on the model worker. Decodes are coalesced: at most one request is
 * in flight, and while it runs only the newest code waits (a slider drag never queues up a
 * backlog, and the latest value always wins). When decoding goes idle, the bones are warped
 * (when the shown body wants them), after the collision step when it is switched on. The scan
 * session runs in the same worker (`scanSession`): while it edits decodes, a decode is answered
 * with the person instead of the layers. */
import { ScanSessionClient } from '../fit/scanSessionClient';
import type { Sex } from './bundleTypes';
import type { DecodedBody, DecodedLayers, LoadedModel, WarpedBones, WeightAnswer, WeightPersonAsk, WorkerRequest, WorkerResponse } from './protocol';

export interface ModelClientEvents {
  ready(model: LoadedModel): void;
  /** A decode's first answer: the layers to draw (the readings follow in `decoded`). */
  layers(layers: DecodedLayers): void;
  /** The whole body once its readings arrive. `latest`: no newer code is in flight or waiting,
   * so this body shows the current state. */
  decoded(body: DecodedBody, latest: boolean): void;
  /** Whether the wrap is drawn (its normals then come with the layers). */
  wrapShown(): boolean;
  /** Whether the shown body needs the model's own bone warp: not while a fitted scan is shown,
   * whose scan session warps the person's bones instead (two warps would compete for the cores). */
  wantsBones(): boolean;
  /** Whether the bone phase first runs the collision step (skin pushed over the skeleton). */
  resolvesCollisions(): boolean;
  /** The bones of the body shown, and that body after the collision step when it changed. */
  bones(bones: WarpedBones): void;
  error(message: string, file?: string): void;
}

/** `?threads=N` in the page's address asks the worker for N ORT threads (benchmarks, kiosks with
 * more cores); without it the worker's default holds. */
export function requestedOrtThreads(search: string = globalThis.location?.search ?? ''): number | null {
  const value = Number(new URLSearchParams(search).get('threads'));
  return Number.isInteger(value) && value >= 1 ? value : null;
}

export class BodyModelClient {
  private readonly worker: Worker;
  private nextRequestId = 1;
  private inFlight: number | null = null;
  private waiting: Float32Array | null = null;
  private bonesRequested = false;
  /** The layers of the last decode, until its readings arrive. */
  private drawn: DecodedLayers | null = null;
  /** The request of the last layers handed on: bones of any other body (an older decode, the
   * previous model) are dropped, so layers of two bodies never meet on screen. */
  private lastLayersId: number | null = null;
  private scan: ScanSessionClient | null = null;
  /** The index of the loaded model's first soft-tissue latent (-1 before a model is ready). */
  private firstSoftLatent = -1;
  /** The weight request in flight, and the newest one waiting (older waiting callers get its answer). */
  private weightInFlight: { requestId: number; waiters: ((answer: WeightAnswer) => void)[] } | null = null;
  private weightWaiting: { baseCode: Float32Array; percent: number; person: WeightPersonAsk | null; settle: boolean; waiters: ((answer: WeightAnswer) => void)[] } | null = null;

  constructor(private readonly events: ModelClientEvents, private readonly modelsUrl: string) {
    this.worker = new Worker(new URL('./model.worker.ts', import.meta.url), { type: 'module', name: 'tailorme-model' });
    this.worker.onmessage = (event: MessageEvent<WorkerResponse>) => this.receive(event.data);
    this.worker.onerror = (event) => this.events.error(`the model worker failed: ${event.message}`);
  }

  load(sex: Sex): void {
    this.failWeights('another model is loading');
    this.inFlight = null;
    this.waiting = null;
    this.drawn = null;
    this.lastLayersId = null;
    this.send({ type: 'load', sex, modelsUrl: this.modelsUrl, threads: requestedOrtThreads() });
  }

  /** Asks for a decode of `code`; replaces any request not yet sent. */
  decode(code: readonly number[]): void {
    const tensor = Float32Array.from(code);
    if (this.inFlight !== null) {
      this.waiting = tensor;
      return;
    }
    this.dispatch(tensor);
  }

  get idle(): boolean {
    return this.inFlight === null && this.waiting === null;
  }

  /** The code of `baseCode`'s body changed by `percent` % of its BMI with the soft tissue alone
   * (src/model/weightPath.ts), measured as the page shows it (the fitted person while a fit is
   * shown, the collision step when it is on). At most one is
   * in flight; while it runs only the newest waits, and every caller it replaced gets its answer. */
  weight(baseCode: readonly number[], percent: number): Promise<WeightAnswer> {
    return new Promise((resolve) => {
      const waiters = [...(this.weightWaiting?.waiters ?? []), resolve];
      const code = Float32Array.from(baseCode);
      this.weightWaiting = { baseCode: code, percent, person: this.weightPersonAsk(code), settle: this.events.resolvesCollisions(), waiters };
      if (!this.weightInFlight) this.sendWeight();
    });
  }

  /** How the person is shown at the base code and at the dial's codes, which differ from it in
   * the soft tissue alone (a code nudged in its first soft latent stands for them). */
  private weightPersonAsk(code: Float32Array): WeightPersonAsk | null {
    const base = this.scan?.askFor(code) ?? null;
    if (!base || this.firstSoftLatent < 0) return null;
    const probe = code.slice();
    probe[this.firstSoftLatent] += 1e-3;
    const edited = this.scan?.askFor(probe) ?? null;
    return edited ? { base, edited } : null;
  }

  private sendWeight(): void {
    const next = this.weightWaiting;
    if (!next) return;
    this.weightWaiting = null;
    const requestId = this.nextRequestId++;
    this.weightInFlight = { requestId, waiters: next.waiters };
    this.send({ type: 'weight', requestId, baseCode: next.baseCode, percent: next.percent, person: next.person, settle: next.settle }, [next.baseCode.buffer]);
  }

  /** The scan session of this worker (opened at the first call). */
  scanSession(): ScanSessionClient {
    if (!this.scan) {
      const channel = new MessageChannel();
      this.send({ type: 'scanSession', port: channel.port2 }, [channel.port2]);
      this.scan = new ScanSessionClient(channel.port1);
    }
    return this.scan;
  }

  private failWeights(failure: string): void {
    const waiters = [...(this.weightInFlight?.waiters ?? []), ...(this.weightWaiting?.waiters ?? [])];
    this.weightInFlight = null;
    this.weightWaiting = null;
    for (const resolve of waiters) resolve({ requestId: -1, ok: false, failure });
  }

  dispose(): void {
    this.scan?.dispose();
    this.worker.terminate();
  }

  private dispatch(code: Float32Array): void {
    const requestId = this.nextRequestId++;
    this.inFlight = requestId;
    this.bonesRequested = false;
    const person = this.scan?.askFor(code) ?? null;
    this.send({ type: 'decode', requestId, code, wrapShown: this.events.wrapShown(), person }, [code.buffer]);
  }

  /** The decode in flight is answered: the newest waiting code goes next. Returns whether one did. */
  private sendWaiting(): boolean {
    if (!this.waiting) return false;
    const next = this.waiting;
    this.waiting = null;
    this.dispatch(next);
    return true;
  }

  private send(request: WorkerRequest, transfer: Transferable[] = []): void {
    this.worker.postMessage(request, transfer);
  }

  private receive(message: WorkerResponse): void {
    switch (message.type) {
      case 'ready':
        this.firstSoftLatent = message.model.info.latents.findIndex((latent) => latent.group === 'soft');
        this.events.ready(message.model);
        break;
      case 'decoded': {
        const { layers } = message;
        if (layers.requestId !== this.inFlight) return;
        this.inFlight = null;
        this.drawn = layers;
        this.lastLayersId = layers.requestId;
        this.events.layers(layers);
        if (this.sendWaiting()) break;
        if (!this.bonesRequested && this.events.wantsBones()) {
          this.bonesRequested = true;
          this.send({ type: 'bones', requestId: layers.requestId, resolveCollisions: this.events.resolvesCollisions() });
        }
        break;
      }
      case 'measured': {
        const { body } = message;
        const layers = this.drawn;
        if (!layers || layers.requestId !== body.requestId) return;
        this.drawn = null;
        const wrapNormals = layers.wrapNormals ?? body.wrapNormals;
        if (!wrapNormals) return; // the worker sends them in one of the two answers
        this.events.decoded({ ...layers, ...body.readings, wrapNormals }, this.idle);
        break;
      }
      case 'bones':
        if (this.inFlight === null && this.waiting === null && message.bones.requestId === this.lastLayersId) this.events.bones(message.bones);
        break;
      case 'bonesSkipped':
        break;
      case 'person': {
        if (message.requestId !== this.inFlight) return;
        this.inFlight = null;
        this.lastLayersId = message.requestId;
        this.sendWaiting();
        if (message.person) this.scan?.deliver(message.person, this.idle);
        else if (message.failure) console.warn(`the person could not be derived: ${message.failure}`);
        break;
      }
      case 'weight': {
        const held = this.weightInFlight;
        if (!held || held.requestId !== message.answer.requestId) return;
        this.weightInFlight = null;
        if (this.weightWaiting) {
          // A newer value was asked meanwhile: its answer goes to these callers too.
          this.weightWaiting.waiters.unshift(...held.waiters);
          this.sendWeight();
        } else for (const resolve of held.waiters) resolve(message.answer);
        break;
      }
      case 'error':
        this.inFlight = null;
        this.failWeights(message.message);
        this.events.error(message.message, message.file);
        break;
    }
  }
}
