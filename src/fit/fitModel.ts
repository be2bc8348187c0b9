/** The ONNX graphs a scan fit needs, behind one small interface so the fit itself can be
 * tested with a toy model: the skin encoder and the start step (the start code), fit.onnx (skin
 * L1 loss and its gradient with respect to the code) and the decoder (skin and wrap of a code). */
import type { InferenceSession, Tensor } from 'onnxruntime-web';
import { AssetError } from '../model/assets';
import type { ModelInfo } from '../model/bundleTypes';
import type { DecoderPartFeed } from '../model/decoderParts';
import type { LatentUnits } from './latentUnits';

/** More start steps than this in model.json means a corrupt bundle (the export writes 3). */
export const MAX_START_STEPS = 10;

/** model.json's start_step.steps (0 when the bundle has no start step), checked: a corrupt
 * value is an AssetError naming `file`. */
export function startStepCount(info: Pick<ModelInfo, 'start_step'>, file: string): number {
  const steps: unknown = info.start_step?.steps ?? 0;
  if (typeof steps !== 'number' || !Number.isInteger(steps) || steps < 0 || steps > MAX_START_STEPS) {
    throw new AssetError(file, `${file}: start_step.steps must be a whole number from 0 to ${MAX_START_STEPS}, not ${JSON.stringify(steps)}`);
  }
  return steps;
}

export interface FitModel {
  readonly vertexCount: number;
  readonly codeSize: number;
  /** The sigma units Adam fits the code in (model.json's latent mean and sigma). */
  readonly units: LatentUnits;
  /** The fit's start: skin_encoder.onnx's code, then the bundle's start steps. */
  start(skin: Float32Array): Promise<FitStart>;
  /** fit.onnx: weighted mean L1 skin distance (m) and its gradient over the code. */
  lossAndGradient(code: Float32Array, target: Float32Array, weights: Float32Array): Promise<{ loss: number; gradient: Float32Array }>;
  /** decoder.onnx: skin rows then wrap rows (2 × 3N). */
  decode(code: Float32Array): Promise<Float32Array>;
}

export interface FitStart {
  code: Float32Array;
  /** Skin L1 (Eq. 10, m) of the encoder's code before the start steps; NaN without steps. */
  encoderLoss: number;
}

/** Mean |dx|, |dy|, |dz| (m) of the first skin.length values of decoded against skin. */
function skinL1(decoded: Float32Array, skin: Float32Array): number {
  let sum = 0;
  for (let i = 0; i < skin.length; i++) sum += Math.abs(decoded[i] - skin[i]);
  return sum / skin.length;
}

interface TensorClass {
  new (type: 'float32', data: Float32Array, dims: readonly number[]): Tensor;
  new (type: 'int64', data: BigInt64Array, dims: readonly number[]): Tensor;
}

/** A FitModel over onnxruntime sessions (created by the caller, so node tests and the
 * browser worker each set up the runtime their way). Runs are never concurrent: the fit is
 * a sequence of awaited calls. */
export class OrtFitModel implements FitModel {
  constructor(private readonly TensorType: TensorClass, private readonly sessions: {
    encoder: InferenceSession; fit: InferenceSession;
    /** decoder.onnx, and the feed of its part input that selects both layers (decoderParts.ts). */
    decoder: InferenceSession; decoderPart: DecoderPartFeed;
    /** start_step.onnx with the number of times to run it (model.json's start_step.steps). */
    startStep?: { session: InferenceSession; steps: number };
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

  async start(skin: Float32Array): Promise<FitStart> {
    const encoder = this.sessions.encoder;
    const shape = [1, this.vertexCount, 3];
    let code = (await this.run(encoder, { [encoder.inputNames[0]]: new this.TensorType('float32', skin, shape) }))[encoder.outputNames[0]];
    const step = this.sessions.startStep;
    if (!step || step.steps === 0) return { code, encoderLoss: NaN };
    // The start steps are learned and may overshoot on a scan unlike the training skins: the
    // start is the code of least skin L1 among the encoder's and each step's, never worse
    // than the encoder alone.
    let encoderLoss = NaN;
    let best = { code, loss: Infinity };
    for (let i = 0; ; i++) {
      const decoded = await this.decode(code);
      const loss = skinL1(decoded, skin);
      if (i === 0) encoderLoss = loss;
      if (loss < best.loss) best = { code, loss };
      if (i === step.steps) return { code: best.code, encoderLoss };
      code = (await this.run(step.session, {
        skin: new this.TensorType('float32', skin, shape),
        vertices: new this.TensorType('float32', decoded, [1, 2 * this.vertexCount, 3]),
        z: new this.TensorType('float32', code, [1, this.codeSize]),
      })).z_next;
    }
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
    const { input, value } = this.sessions.decoderPart;
    const codeInput = s.inputNames.find((name) => name !== input) ?? 'z';
    const out = await this.run(s, { [codeInput]: new this.TensorType('float32', code, [1, this.codeSize]),
      [input]: new this.TensorType('int64', value, []) });
    return out[s.outputNames[0]];
  }
}
