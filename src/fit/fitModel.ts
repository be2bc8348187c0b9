/** The three ONNX graphs a scan fit needs, behind one small interface so the fit itself can be
 * tested with a toy model: the skin encoder (start code), fit.onnx (skin L1 loss and its
 * gradient with respect to the code) and the decoder (skin and wrap of a code). */
import type { InferenceSession, Tensor } from 'onnxruntime-web';
import type { LatentUnits } from './latentUnits';

export interface FitModel {
  readonly vertexCount: number;
  readonly codeSize: number;
  /** The sigma units Adam fits the code in (model.json's latent mean and sigma). */
  readonly units: LatentUnits;
  /** skin_encoder.onnx: skin (3N) → code. */
  encode(skin: Float32Array): Promise<Float32Array>;
  /** fit.onnx: weighted mean L1 skin distance (m) and its gradient over the code. */
  lossAndGradient(code: Float32Array, target: Float32Array, weights: Float32Array): Promise<{ loss: number; gradient: Float32Array }>;
  /** decoder.onnx: skin rows then wrap rows (2 × 3N). */
  decode(code: Float32Array): Promise<Float32Array>;
}

type TensorClass = new (type: 'float32', data: Float32Array, dims: readonly number[]) => Tensor;

/** A FitModel over onnxruntime sessions (created by the caller, so node tests and the
 * browser worker each set up the runtime their way). Runs are never concurrent: the fit is
 * a sequence of awaited calls. */
export class OrtFitModel implements FitModel {
  constructor(private readonly TensorType: TensorClass, private readonly sessions: {
    encoder: InferenceSession; fit: InferenceSession; decoder: InferenceSession;
  }, readonly vertexCount: number, readonly codeSize: number, readonly units: LatentUnits) {}

  private async run(session: InferenceSession, feeds: Record<string, Tensor>): Promise<Record<string, Float32Array>> {
    const results = await session.run(feeds);
    const out: Record<string, Float32Array> = {};
    for (const [name, tensor] of Object.entries(results)) {
      out[name] = (tensor.data as Float32Array).slice();
      tensor.dispose();
    }
    for (const tensor of Object.values(feeds)) tensor.dispose();
    return out;
  }

  async encode(skin: Float32Array): Promise<Float32Array> {
    const s = this.sessions.encoder;
    const out = await this.run(s, { [s.inputNames[0]]: new this.TensorType('float32', skin, [1, this.vertexCount, 3]) });
    return out[s.outputNames[0]];
  }

  async lossAndGradient(code: Float32Array, target: Float32Array, weights: Float32Array): Promise<{ loss: number; gradient: Float32Array }> {
    const out = await this.run(this.sessions.fit, {
      z: new this.TensorType('float32', code, [1, this.codeSize]),
      target_skin: new this.TensorType('float32', target, [1, this.vertexCount, 3]),
      weights: new this.TensorType('float32', weights, [1, this.vertexCount]),
    });
    return { loss: out.loss[0], gradient: out.gradient };
  }

  async decode(code: Float32Array): Promise<Float32Array> {
    const s = this.sessions.decoder;
    const out = await this.run(s, { [s.inputNames[0]]: new this.TensorType('float32', code, [1, this.codeSize]) });
    return out[s.outputNames[0]];
  }
}
