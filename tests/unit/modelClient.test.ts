import { afterEach, beforeEach, describe, expect, it } from 'vitest';
import { BodyModelClient } from '../../src/model/bodyModelClient';
import type { DecodedBody, WorkerRequest, WorkerResponse } from '../../src/model/protocol';

/** A stand-in for the model worker that records what the client sends. */
class FakeWorker {
  static last: FakeWorker;
  sent: WorkerRequest[] = [];
  onmessage: ((event: MessageEvent<WorkerResponse>) => void) | null = null;
  onerror: ((event: ErrorEvent) => void) | null = null;
  constructor() {
    FakeWorker.last = this;
  }
  postMessage(message: WorkerRequest): void {
    this.sent.push(message);
  }
  reply(message: WorkerResponse): void {
    this.onmessage?.({ data: message } as MessageEvent<WorkerResponse>);
  }
  terminate(): void {}
}

const decoded = (requestId: number): WorkerResponse => ({ type: 'decoded', body: { requestId } as DecodedBody });

describe('model client coalescing', () => {
  const original = globalThis.Worker;
  beforeEach(() => {
    (globalThis as { Worker: unknown }).Worker = FakeWorker;
  });
  afterEach(() => {
    (globalThis as { Worker: unknown }).Worker = original;
  });

  it('keeps one decode in flight, sends only the latest waiting code, then asks for the bones', () => {
    const shown: [number, boolean][] = [];
    const client = new BodyModelClient({
      ready: () => {}, bones: () => {}, error: () => {}, wantsBones: () => true, resolvesCollisions: () => true,
      decoded: (body, latest) => shown.push([body.requestId, latest]),
    }, '/models/');
    const worker = FakeWorker.last;
    client.decode([1]);
    client.decode([2]);
    client.decode([3]);
    const decodes = () => worker.sent.filter((m) => m.type === 'decode') as Extract<WorkerRequest, { type: 'decode' }>[];
    expect(decodes().map((m) => Array.from(m.code))).toEqual([[1]]);
    worker.reply(decoded(1));
    expect(decodes().map((m) => Array.from(m.code))).toEqual([[1], [3]]);
    expect(shown).toEqual([[1, false]]);
    worker.reply(decoded(1)); // stale: ignored
    worker.reply(decoded(2));
    expect(shown).toEqual([[1, false], [2, true]]);
    expect(worker.sent[worker.sent.length - 1]).toEqual({ type: 'bones', requestId: 2, resolveCollisions: true });
    expect(client.idle).toBe(true);
  });

  it('does not ask for the bones while the shown body does not want them (a fitted scan)', () => {
    let wanted = false;
    const client = new BodyModelClient({
      ready: () => {}, bones: () => {}, error: () => {}, decoded: () => {}, wantsBones: () => wanted, resolvesCollisions: () => false,
    }, '/models/');
    const worker = FakeWorker.last;
    client.decode([1]);
    worker.reply(decoded(1));
    expect(worker.sent.map((m) => m.type)).toEqual(['decode']);
    wanted = true;
    client.decode([2]);
    worker.reply(decoded(2));
    expect(worker.sent.map((m) => m.type)).toEqual(['decode', 'decode', 'bones']);
  });
});
