/** One onnxruntime-web session of the decoder (wasm backend). Only the worker imports this:
 * ORT's wasm and its threads stay off the UI thread. */
import * as ort from 'onnxruntime-web/wasm';
import wasmUrl from 'onnxruntime-web/ort-wasm-simd-threaded.wasm?url';

let configured = false;

/** Threads only help when the page is cross-origin isolated (SharedArrayBuffer); measured on
 * 2 cores, 1 thread was as fast, so 1 is the default. */
function configureRuntime(threads: number): number {
  const usable = globalThis.crossOriginIsolated ? Math.max(1, threads) : 1;
  if (!configured) {
    ort.env.wasm.wasmPaths = { wasm: wasmUrl };
    ort.env.wasm.numThreads = usable;
    ort.env.wasm.simd = true;
    ort.env.logLevel = 'error';
    configured = true;
  }
  return ort.env.wasm.numThreads ?? usable;
}

export class DecoderSession {
  private constructor(private readonly session: ort.InferenceSession, private readonly input: string,
    private readonly output: string, private readonly inputShape: number[], readonly threads: number) {}

  static async create(model: ArrayBuffer, input: string, output: string, inputShape: number[],
    threads: number): Promise<DecoderSession> {
    const used = configureRuntime(threads);
    const session = await ort.InferenceSession.create(new Uint8Array(model), {
      executionProviders: ['wasm'],
      graphOptimizationLevel: 'all',
      logSeverityLevel: 3,
    });
    return new DecoderSession(session, input, output, inputShape, used);
  }

  /** Decodes one code; the output is ORT's own copy (never pre-allocated outputs). */
  async decode(code: Float32Array): Promise<Float32Array> {
    const tensor = new ort.Tensor('float32', code, this.inputShape);
    const results = await this.session.run({ [this.input]: tensor });
    const output = results[this.output];
    const data = output.data as Float32Array;
    output.dispose();
    tensor.dispose();
    return data;
  }

  async release(): Promise<void> {
    await this.session.release();
  }
}
