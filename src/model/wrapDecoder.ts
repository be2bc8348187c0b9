/** The model worker's side of the wrap decoder: decoder.onnx's wrap part in a worker of its own
 * (wrapDecoder.worker.ts), so that it runs while the model worker decodes the skin, on the
 * other core. Its answer is kept: an edit that leaves the code entries the wrap reads as they
 * were (a soft-tissue edit) gets the same rows back without a run. */
import type { DecoderPartFeed } from './decoderParts';
import { sameAt } from './decoderParts';

export type WrapDecoderRequest =
  /** `warmup`: a code the worker decodes twice before it answers ready (ORT's first runs are slow). */
  | { type: 'load'; model: ArrayBuffer; input: string; output: string; inputShape: number[]; part: DecoderPartFeed; warmup: Float32Array }
  | { type: 'decode'; jobId: number; code: Float32Array };

export type WrapDecoderResponse =
  | { type: 'ready' }
  | { type: 'decoded'; jobId: number; rows: Float32Array }
  | { type: 'error'; jobId: number | null; message: string };

export class WrapDecoder {
  private readonly worker: Worker;
  private readonly ready: Promise<void>;
  private jobs = 0;
  private readonly waiting = new Map<number, { resolve: (rows: Float32Array) => void; reject: (error: Error) => void }>();
  private kept: { code: Float32Array; rows: Promise<Float32Array> } | null = null;

  /** Starts the worker and its session (decoder.onnx's bytes are copied, the caller keeps its own).
   * Nothing is decoded before `whenReady` resolves. */
  constructor(model: ArrayBuffer, input: string, output: string, inputShape: number[], part: DecoderPartFeed,
    private readonly wrapEntries: Uint32Array, warmup: Float32Array) {
    this.worker = new Worker(new URL('./wrapDecoder.worker.ts', import.meta.url), { type: 'module', name: 'tailorme-wrap-decoder' });
    let started: { resolve: () => void; reject: (error: Error) => void };
    this.ready = new Promise((resolve, reject) => (started = { resolve, reject }));
    this.worker.onmessage = (event: MessageEvent<WrapDecoderResponse>) => {
      const message = event.data;
      if (message.type === 'ready') started.resolve();
      else if (message.type === 'decoded') this.settle(message.jobId, (job) => job.resolve(message.rows));
      else if (message.jobId === null) started.reject(new Error(`the wrap decoder could not start: ${message.message}`));
      else this.settle(message.jobId, (job) => job.reject(new Error(`the wrap decoder failed: ${message.message}`)));
    };
    this.worker.onerror = (event) => {
      event.preventDefault();
      const error = new Error(`the wrap decoder stopped: ${event.message || 'worker error'}`);
      started.reject(error);
      for (const job of this.waiting.values()) job.reject(error);
      this.waiting.clear();
      this.kept = null;
    };
    const copy = model.slice(0);
    this.post({ type: 'load', model: copy, input, output, inputShape, part, warmup }, [copy]);
  }

  /** Resolves when the worker's session is ready (rejects if it could not start). */
  whenReady(): Promise<void> {
    return this.ready;
  }

  /** The wrap part's rows of `code` (region E holding offsets only): the kept rows when the
   * entries it reads are unchanged. The rows are shared with later calls: copy them before
   * changing or transferring them. */
  decode(code: Float32Array): Promise<Float32Array> {
    if (this.kept && sameAt(this.kept.code, code, this.wrapEntries)) return this.kept.rows;
    const jobId = ++this.jobs;
    const rows = new Promise<Float32Array>((resolve, reject) => this.waiting.set(jobId, { resolve, reject }));
    const kept = { code: code.slice(), rows };
    this.kept = kept;
    rows.catch(() => { if (this.kept === kept) this.kept = null; });
    this.post({ type: 'decode', jobId, code: code.slice() });
    return rows;
  }

  terminate(): void {
    this.worker.terminate();
    const error = new Error('the wrap decoder was closed');
    for (const job of this.waiting.values()) job.reject(error);
    this.waiting.clear();
    this.kept = null;
  }

  private settle(jobId: number, action: (job: { resolve: (rows: Float32Array) => void; reject: (error: Error) => void }) => void): void {
    const job = this.waiting.get(jobId);
    this.waiting.delete(jobId);
    if (job) action(job);
  }

  private post(message: WrapDecoderRequest, transfer: Transferable[] = []): void {
    this.worker.postMessage(message, transfer);
  }
}
