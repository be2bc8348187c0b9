/** The UI thread's handle on the scan-session worker. A fit is one promise with progress
 * callbacks and a cancel; person requests (one per edit) are coalesced like decodes: one in
 * flight, only the newest waits, and superseded requests resolve with null. */
import type { Sex } from '../model/bundleTypes';
import type { FixedLayer, PostprocessSteps } from '../postprocess/postprocessLayers';
import type { AuditedBody, FitSummary, PersonBody, PersonShown, PushOutRace, ScanSessionRequest, ScanSessionResponse } from './scanSessionProtocol';

export interface SessionReady {
  sex: Sex;
  meanSkin: Float32Array;
  /** The shared triangulation (for the panel's comparison view). */
  faces: Uint32Array;
  pushOutBackend: 'wasm' | 'typescript';
}

interface PersonAsk {
  decoded: Float32Array;
  steps: PostprocessSteps;
  fixedLayer: FixedLayer;
  show: PersonShown;
  resolve: (person: PersonBody | null) => void;
}

export class ScanSessionClient {
  private readonly worker = new Worker(new URL('./scanSession.worker.ts', import.meta.url), { type: 'module', name: 'tailorme-scan-session' });
  private nextId = 1;
  private ready: Promise<SessionReady> | null = null;
  private readySex: Sex | null = null;
  private readyWaiter: { resolve: (r: SessionReady) => void; reject: (e: Error) => void } | null = null;
  private fitWaiter: { requestId: number; onProgress: (step: number, maxSteps: number, lossMm: number) => void;
    resolve: (r: { fit: FitSummary; person: PersonBody }) => void; reject: (e: Error) => void } | null = null;
  private personInFlight: { requestId: number; resolve: (p: PersonBody | null) => void } | null = null;
  private personWaiting: PersonAsk | null = null;
  private auditWaiters = new Map<number, { resolve: (r: { bodies: AuditedBody[]; race: PushOutRace | null }) => void; reject: (e: Error) => void }>();

  constructor(private readonly modelsUrl: string) {
    this.worker.onmessage = (event: MessageEvent<ScanSessionResponse>) => this.receive(event.data);
    this.worker.onerror = (event) => this.failAll(new Error(`the scan worker failed: ${event.message}`));
  }

  /** Loads the fit graphs of `sex` (once per sex); resolves with the mean skin for alignment. */
  load(sex: Sex): Promise<SessionReady> {
    if (this.ready && this.readySex === sex) return this.ready;
    this.readySex = sex;
    this.ready = new Promise((resolve, reject) => (this.readyWaiter = { resolve, reject }));
    this.send({ type: 'load', sex, modelsUrl: this.modelsUrl });
    return this.ready;
  }

  fit(scanSkin: Float32Array, steps: PostprocessSteps, onProgress: (step: number, maxSteps: number, lossMm: number) => void):
    Promise<{ fit: FitSummary; person: PersonBody }> {
    const requestId = this.nextId++;
    return new Promise((resolve, reject) => {
      this.fitWaiter = { requestId, onProgress, resolve, reject };
      const copy = scanSkin.slice();
      this.send({ type: 'fit', requestId, scanSkin: copy, steps }, [copy.buffer]);
    });
  }

  cancelFit(): void {
    if (this.fitWaiter) this.send({ type: 'cancel', requestId: this.fitWaiter.requestId });
  }

  person(decoded: Float32Array, steps: PostprocessSteps, fixedLayer: FixedLayer, show: PersonShown): Promise<PersonBody | null> {
    return new Promise((resolve) => {
      const ask: PersonAsk = { decoded, steps, fixedLayer, show, resolve };
      if (this.personInFlight) {
        this.personWaiting?.resolve(null);
        this.personWaiting = ask;
      } else this.dispatchPerson(ask);
    });
  }

  /** Test hook (bench): protrusions after post-processing of model bodies (or of the last
   * person when `codes` is null), and the push-out timed in both builds. */
  audit(codes: Float32Array | null, fixedLayer: FixedLayer, racePushOut = 0): Promise<{ bodies: AuditedBody[]; race: PushOutRace | null }> {
    const requestId = this.nextId++;
    return new Promise((resolve, reject) => {
      this.auditWaiters.set(requestId, { resolve, reject });
      this.send({ type: 'audit', requestId, codes, fixedLayer, racePushOut });
    });
  }

  dispose(): void {
    this.worker.terminate();
  }

  private dispatchPerson(ask: PersonAsk): void {
    const requestId = this.nextId++;
    this.personInFlight = { requestId, resolve: ask.resolve };
    this.send({ type: 'person', requestId, decoded: ask.decoded, steps: ask.steps, fixedLayer: ask.fixedLayer, show: ask.show },
      [ask.decoded.buffer]);
  }

  private send(request: ScanSessionRequest, transfer: Transferable[] = []): void {
    this.worker.postMessage(request, transfer);
  }

  private personDone(person: PersonBody | null): void {
    this.personInFlight?.resolve(person);
    this.personInFlight = null;
    const next = this.personWaiting;
    this.personWaiting = null;
    if (next) this.dispatchPerson(next);
  }

  private failAll(error: Error): void {
    this.readyWaiter?.reject(error);
    this.readyWaiter = null;
    this.ready = null;
    this.fitWaiter?.reject(error);
    this.fitWaiter = null;
    this.personDone(null);
  }

  private receive(message: ScanSessionResponse): void {
    switch (message.type) {
      case 'ready':
        this.readyWaiter?.resolve({ sex: message.sex, meanSkin: message.meanSkin, faces: message.faces, pushOutBackend: message.pushOutBackend });
        this.readyWaiter = null;
        break;
      case 'progress':
        if (this.fitWaiter?.requestId === message.requestId) this.fitWaiter.onProgress(message.step, message.maxSteps, message.lossMm);
        break;
      case 'fitted':
        if (this.fitWaiter?.requestId === message.requestId) this.fitWaiter.resolve({ fit: message.fit, person: message.person });
        this.fitWaiter = null;
        break;
      case 'person':
        if (this.personInFlight?.requestId === message.requestId) this.personDone(message.person);
        break;
      case 'audit':
        this.auditWaiters.get(message.requestId)?.resolve({ bodies: message.bodies, race: message.race });
        this.auditWaiters.delete(message.requestId);
        break;
      case 'error': {
        const error = new Error(message.message);
        if (message.requestId === undefined) this.failAll(error);
        else if (this.fitWaiter?.requestId === message.requestId) {
          this.fitWaiter.reject(error);
          this.fitWaiter = null;
        } else if (this.personInFlight?.requestId === message.requestId) this.personDone(null);
        else if (this.readyWaiter) this.failAll(error);
        break;
      }
    }
  }
}
