/** Fitting the model to a registered, aligned scan (Sections 6.1 and 6.5): the skin encoder
 * and the start steps give the start code (FitModel.start), Adam over fit.onnx's gradient
 * refines it with the paper's settings (fitLoop), and the fitted
 * code's decoding g(z̃) is kept as the reference of every later delta edit (Eq. 11). */
import { fitCode, PAPER_FIT, type FitControl, type FitSettings, type StopReason } from './fitLoop';
import type { FitModel } from './fitModel';

export interface ScanFit {
  startCode: Float32Array;
  code: Float32Array;
  /** g(z̃): skin rows then wrap rows (2 × 3N), meters. */
  decoded: Float32Array;
  /** Skin MAE, Eq. (10), in millimeters: of the encoder's code (NaN when the bundle has no start
   * steps), of the start code, and of the fit. */
  encoderMaeMm: number;
  startMaeMm: number;
  maeMm: number;
  steps: number;
  stopReason: StopReason;
  ms: number;
}

export async function fitScan(model: FitModel, scanSkin: Float32Array, control: FitControl = {},
  settings: FitSettings = PAPER_FIT, weights = new Float32Array(model.vertexCount).fill(1)): Promise<ScanFit> {
  const started = performance.now();
  const start = await model.start(scanSkin);
  const startCode = start.code;
  const units = model.units;
  const objective = units.objectiveInUnits((code) => model.lossAndGradient(code, scanSkin, weights));
  const result = await fitCode(units.toUnits(startCode), objective, settings, control);
  const code = units.toCode(result.code);
  const decoded = await model.decode(code);
  return {
    startCode, code, decoded, encoderMaeMm: 1000 * start.encoderLoss,
    startMaeMm: 1000 * (result.losses[0] ?? NaN), maeMm: 1000 * result.loss,
    steps: result.steps, stopReason: result.stopReason, ms: performance.now() - started,
  };
}
