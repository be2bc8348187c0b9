/** One onnxruntime-web session of the decoder (wasm backend). Only the worker imports this:
 * ORT's wasm and its threads stay off the UI thread. */
import * as ort from 'onnxruntime-web/wasm';
import wasmUrl from 'onnxruntime-web/ort-wasm-simd-threaded.wasm?url';

/** One wasm thread. Threads would need ORT's pthread workers to re-load the chunk that holds
 * ORT, which here is this worker's own chunk (a `?threads=2` trial hung at load), and on 2 cores
 * WEB-STACK measured no gain (42 ms vs 44 ms): not worth a second ORT chunk. */
export const ORT_THREADS = 1;

let configured = false;

function configureRuntime(): void {
  if (configured) return;
  ort.env.wasm.wasmPaths = { wasm: wasmUrl };
  ort.env.wasm.numThreads = ORT_THREADS;
  ort.env.wasm.simd = true;
  ort.env.logLevel = 'error';
  configured = true;
}

export class DecoderSession {
  private constructor(private readonly session: ort.InferenceSession, private readonly input: string,
    private readonly output: string, private readonly inputShape: number[]) {}

  static async create(model: ArrayBuffer, input: string, output: string, inputShape: number[]): Promise<DecoderSession> {
    configureRuntime();
    const session = await ort.InferenceSession.create(new Uint8Array(model), {
      executionProviders: ['wasm'],
      graphOptimizationLevel: 'all',
      logSeverityLevel: 3,
    });
    return new DecoderSession(session, input, output, inputShape);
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
