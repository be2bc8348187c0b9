/** The UI thread's handle on the scan session, which runs in the model worker (one runtime per
 * model): opened by `BodyModelClient.scanSession()` on a port of its own. A fit is one promise
 * with progress callbacks and a cancel. While a fitted scan is shown, every decode of the model
 * becomes the person in the worker (`editDecodes`), so no decoded body comes back to be sent
 * again; re-deriving the person without a new decode (display or steps changed) is a request
 * coalesced like decodes: one in flight, only the newest waits, superseded ones resolve null. */
import type { Sex } from '../model/bundleTypes';
import type { PostprocessSteps } from '../postprocess/postprocessLayers';
import type { FitSummary, PersonAsk, PersonBody, RegistrationSummary, ScanSessionRequest, ScanSessionResponse } from './scanSessionProtocol';
import { RegistrationRefused, type RegistrationProgress } from './registration/registrationTypes';

/** A raw scan registered and its skin fitted; `points` are the scan's, back from the worker. */
export interface RegisteredScan {
  registration: RegistrationSummary;
  fit: FitSummary;
  person: PersonBody;
  points: Float32Array;
}

export interface SessionReady {
  sex: Sex;
  meanSkin: Float32Array;
  /** The shared triangulation (for the panel's comparison view). */
  faces: Uint32Array;
  pushOutBackend: 'wasm' | 'typescript';
}

/** Turns the model's decodes into the person shown (set while a fitted scan is shown). */
export interface DecodeEditor {
  /** How the decoding of `code` becomes the person; null: it stays a body of the model. */
  ask(code: Float32Array): PersonAsk | null;
  /** The person of a decode; `latest`: no newer code is in flight or waiting. */
  shown(person: PersonBody, latest: boolean): void;
}

interface PersonWaiter {
  ask: PersonAsk;
  resolve: (person: PersonBody | null) => void;
}

export class ScanSessionClient {
  private nextId = 1;
  private ready: Promise<SessionReady> | null = null;
  private readySex: Sex | null = null;
  private readyWaiter: { resolve: (r: SessionReady) => void; reject: (e: Error) => void } | null = null;
  private fitWaiter: { requestId: number; onProgress: (step: number, maxSteps: number, lossMm: number) => void;
    resolve: (r: { fit: FitSummary; person: PersonBody }) => void; reject: (e: Error) => void } | null = null;
  private registerWaiter: { requestId: number; onStage: (progress: RegistrationProgress) => void;
    onProgress: (step: number, maxSteps: number, lossMm: number) => void;
    resolve: (r: RegisteredScan) => void; reject: (e: Error) => void } | null = null;
  private personInFlight: { requestId: number; resolve: (p: PersonBody | null) => void } | null = null;
  private personWaiting: PersonWaiter | null = null;
  private editor: DecodeEditor | null = null;

  constructor(private readonly port: MessagePort) {
    port.onmessage = (event: MessageEvent<ScanSessionResponse>) => this.receive(event.data);
  }

  /** Sets up the fit for the model of `sex` (once per sex); resolves with the mean skin for alignment. */
  load(sex: Sex): Promise<SessionReady> {
    if (this.ready && this.readySex === sex) return this.ready;
    this.readySex = sex;
    this.ready = new Promise((resolve, reject) => (this.readyWaiter = { resolve, reject }));
    this.send({ type: 'load', sex });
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

  /** Registers a raw scan placed in the model's frame (`points` and `faces` are transferred,
   * and `points` come back with the answer), then fits its skin; rejects with a
   * RegistrationRefused when the scan is not a standing person, too little of one, or cancelled. */
  register(points: Float32Array, faces: Uint32Array | null, steps: PostprocessSteps, onStage: (progress: RegistrationProgress) => void,
    onProgress: (step: number, maxSteps: number, lossMm: number) => void): Promise<RegisteredScan> {
    const requestId = this.nextId++;
    return new Promise((resolve, reject) => {
      this.registerWaiter = { requestId, onStage, onProgress, resolve, reject };
      this.send({ type: 'register', requestId, points, faces, steps }, faces ? [points.buffer, faces.buffer] : [points.buffer]);
    });
  }

  /** Stops the fit or registration in flight at its next check. */
  cancelFit(): void {
    if (this.fitWaiter) this.send({ type: 'cancel', requestId: this.fitWaiter.requestId });
    if (this.registerWaiter) this.send({ type: 'cancel', requestId: this.registerWaiter.requestId });
  }

  /** The person of the model worker's last decoding, derived again with `ask`. */
  person(ask: PersonAsk): Promise<PersonBody | null> {
    return new Promise((resolve) => {
      const waiter: PersonWaiter = { ask, resolve };
      if (this.personInFlight) {
        this.personWaiting?.resolve(null);
        this.personWaiting = waiter;
      } else this.dispatchPerson(waiter);
    });
  }

  /** Decodes from now on become the person of `editor` (null: bodies of the model again). */
  editDecodes(editor: DecodeEditor | null): void {
    this.editor = editor;
  }

  /** For the model client: how the decoding of `code` is to be answered. */
  askFor(code: Float32Array): PersonAsk | null {
    return this.editor?.ask(code) ?? null;
  }

  /** For the model client: the person a decode became. */
  deliver(person: PersonBody, latest: boolean): void {
    this.editor?.shown(person, latest);
  }

  dispose(): void {
    this.port.close();
  }

  private dispatchPerson(waiter: PersonWaiter): void {
    const requestId = this.nextId++;
    this.personInFlight = { requestId, resolve: waiter.resolve };
    this.send({ type: 'person', requestId, ...waiter.ask });
  }

  private send(request: ScanSessionRequest, transfer: Transferable[] = []): void {
    this.port.postMessage(request, transfer);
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
    this.registerWaiter?.reject(error);
    this.registerWaiter = null;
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
        if (this.registerWaiter?.requestId === message.requestId) this.registerWaiter.onProgress(message.step, message.maxSteps, message.lossMm);
        break;
      case 'registerProgress':
        if (this.registerWaiter?.requestId === message.requestId) {
          this.registerWaiter.onStage({ stage: message.stage, fraction: message.fraction, scanToModelMm: message.scanToModelMm });
        }
        break;
      case 'registered':
        if (this.registerWaiter?.requestId === message.requestId) {
          const { registration, fit, person, points } = message;
          this.registerWaiter.resolve({ registration, fit, person, points });
          this.registerWaiter = null;
        }
        break;
      case 'refused':
        if (this.registerWaiter?.requestId === message.requestId) {
          this.registerWaiter.reject(new RegistrationRefused(message.reason, message.message, message.figure));
          this.registerWaiter = null;
        }
        break;
      case 'fitted':
        if (this.fitWaiter?.requestId === message.requestId) this.fitWaiter.resolve({ fit: message.fit, person: message.person });
        this.fitWaiter = null;
        break;
      case 'person':
        if (this.personInFlight?.requestId === message.requestId) this.personDone(message.person);
        break;
      case 'error': {
        const error = new Error(message.message);
        if (message.requestId === undefined) this.failAll(error);
        else if (this.fitWaiter?.requestId === message.requestId) {
          this.fitWaiter.reject(error);
          this.fitWaiter = null;
        } else if (this.registerWaiter?.requestId === message.requestId) {
          this.registerWaiter.reject(error);
          this.registerWaiter = null;
        } else if (this.personInFlight?.requestId === message.requestId) this.personDone(null);
        else if (this.readyWaiter) this.failAll(error);
        break;
      }
    }
  }
}
