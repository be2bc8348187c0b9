/** A FitModel that lets the worker's queued messages in before each graph run. A worker's
 * awaited onnxruntime calls resolve as microtasks, so a long chain of them (a registration's
 * pose and shape iterations, a fit's Adam steps) would otherwise hold off every message until
 * it ends — a cancel among them. One message-channel turn per run (each run takes milliseconds)
 * lets the cancel in, and the next isCancelled check sees it. */
import type { FitModel, FitStart } from './fitModel';

/** One turn of the event loop through a MessageChannel (not clamped as nested timeouts are). */
export function messageTurn(): Promise<void> {
  return new Promise((resolve) => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => {
      channel.port1.close();
      resolve();
    };
    channel.port2.postMessage(null);
  });
}

export class YieldingFitModel implements FitModel {
  constructor(private readonly model: FitModel, private readonly turn: () => Promise<void> = messageTurn) {}

  get vertexCount(): number {
    return this.model.vertexCount;
  }

  get codeSize(): number {
    return this.model.codeSize;
  }

  get units(): FitModel['units'] {
    return this.model.units;
  }

  async start(skin: Float32Array): Promise<FitStart> {
    await this.turn();
    return this.model.start(skin);
  }

  async lossAndGradient(code: Float32Array, target: Float32Array, weights: Float32Array): Promise<{ loss: number; gradient: Float32Array }> {
    await this.turn();
    return this.model.lossAndGradient(code, target, weights);
  }

  async decode(code: Float32Array): Promise<Float32Array> {
    await this.turn();
    return this.model.decode(code);
  }
}
