/** One onnxruntime-web session of the decoder (wasm backend). Only the model worker imports this
 * module, and only dynamically (see `DecoderSession.create`): ORT's wasm and its threads stay
 * off the UI thread, and ORT lives in a chunk of its own.
 *
 * Threads: ORT's pthreads are module workers that load the script holding ORT's code again
 * (`new Worker(import.meta.url, { name: 'em-pthread' })`). When ORT was bundled into the model
 * worker's chunk, each pthread also ran the model worker's top-level code, whose
 * `self.onmessage = ...` replaced the pthread's own handler: the pthreads never answered and
 * session creation hung. In a chunk of its own ORT loads nothing of ours into its pthreads (and
 * `model.worker.ts` also installs no handler in a thread named em-pthread). */
import type * as Ort from 'onnxruntime-web/wasm';
import type { DecoderPartFeed } from './decoderParts';

/** How ORT runs on this page: threads, and why this many. */
export interface OrtRuntime {
  threads: number;
  note: string;
}

/** Threads need SharedArrayBuffer, i.e. a cross-origin isolated page (COOP + COEP headers);
 * otherwise one thread, whatever was asked (with a note saying so). Asked for with
 * `?threads=N` in the page's address; by default ORT's own rule, half the cores (at most 4),
 * which gives one thread on the 2-core bench machine, where two were measured slower for this
 * graph: its ~100 small kernels each pay a pthread wake-up (docs/notes/record.md, "Decode speed"). */
export function ortRuntime(requested: number | null, isolated: boolean, cores: number): OrtRuntime {
  const available = Math.max(1, cores);
  const wanted = Math.max(1, Math.min(requested ?? Math.ceil(available / 2), available, 4));
  const asked = requested === null ? `default for ${available} cores` : `${requested} asked`;
  if (wanted > 1 && !isolated) {
    return { threads: 1, note: `1 thread (${asked}: ${wanted}, but the page is not cross-origin isolated)` };
  }
  return { threads: wanted, note: `${wanted} thread${wanted > 1 ? 's' : ''} (${asked}; cross-origin isolated: ${isolated})` };
}

let runtime: Promise<typeof Ort> | null = null;

/** Loads ORT once and sets its process-wide options (the thread count is fixed at its first
 * session). */
function loadRuntime(threads: number): Promise<typeof Ort> {
  runtime ??= (async () => {
    const [ort, wasm] = await Promise.all([import('onnxruntime-web/wasm'),
      import('onnxruntime-web/ort-wasm-simd-threaded.wasm?url')]);
    ort.env.wasm.wasmPaths = { wasm: wasm.default };
    ort.env.wasm.numThreads = threads;
    ort.env.wasm.simd = true;
    ort.env.logLevel = 'error';
    return ort;
  })();
  return runtime;
}

/** Starts loading ORT early; a failure is reported by the session's creation, not here. */
export function preloadRuntime(threads: number): void {
  loadRuntime(threads).catch(() => undefined);
}

export class DecoderSession {
  /** `ort` and `inference` are lent to the scan session, whose fit runs in the same worker. */
  private constructor(readonly ort: typeof Ort, readonly inference: Ort.InferenceSession,
    private readonly input: string, private readonly output: string, private readonly inputShape: number[]) {}

  static async create(model: ArrayBuffer, input: string, output: string, inputShape: number[],
    threads: number): Promise<DecoderSession> {
    const ort = await loadRuntime(threads);
    const session = await ort.InferenceSession.create(new Uint8Array(model), {
      executionProviders: ['wasm'],
      graphOptimizationLevel: 'all',
      logSeverityLevel: 3,
    });
    return new DecoderSession(ort, session, input, output, inputShape);
  }

  /** Decodes one code, the part that `part` selects (decoderParts.ts); the output is ORT's own
   * copy (never pre-allocated outputs). */
  async decode(code: Float32Array, part: DecoderPartFeed): Promise<Float32Array> {
    const feeds = {
      [this.input]: new this.ort.Tensor('float32', code, this.inputShape),
      [part.input]: new this.ort.Tensor('int64', part.value, []),
    };
    const results = await this.inference.run(feeds);
    const output = results[this.output];
    const data = output.data as Float32Array;
    output.dispose();
    return data;
  }

  async release(): Promise<void> {
    await this.inference.release();
  }
}
