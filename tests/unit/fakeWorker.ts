/** A stand-in for a Worker in node tests: records what is posted and lets the test answer.
 * `useFakeWorker()` installs it as globalThis.Worker for each test of the calling file. */
import { afterEach, beforeEach } from 'vitest';

export class FakeWorker<Request, Response> {
  /** The worker constructed last (the code under test creates its own). */
  static last: FakeWorker<unknown, unknown>;
  sent: Request[] = [];
  onmessage: ((event: MessageEvent<Response>) => void) | null = null;
  onerror: ((event: ErrorEvent) => void) | null = null;
  constructor() {
    FakeWorker.last = this as FakeWorker<unknown, unknown>;
  }
  postMessage(message: Request): void {
    this.sent.push(message);
  }
  reply(message: Response): void {
    this.onmessage?.({ data: message } as MessageEvent<Response>);
  }
  terminate(): void {}
}

/** Installs FakeWorker as globalThis.Worker around each test; returns the last one made. */
export function useFakeWorker<Request, Response>(): () => FakeWorker<Request, Response> {
  const original = globalThis.Worker;
  beforeEach(() => {
    (globalThis as { Worker: unknown }).Worker = FakeWorker;
  });
  afterEach(() => {
    (globalThis as { Worker: unknown }).Worker = original;
  });
  return () => FakeWorker.last as FakeWorker<Request, Response>;
}
