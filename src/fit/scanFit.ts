/** Fitting the model to a registered, aligned scan (Sections 6.1 and 6.5): the skin encoder
 * and the start steps give the start code (FitModel.start), Adam over fit.onnx's gradient
 * refines it with the paper's settings and a shorter step where the loss rose (fitLoop,
 * BROWSER_FIT), and the fitted
 * code's decoding g(z̃) is kept as the reference of every later delta edit (Eq. 11).
 *
 * The scan arrives aligned to the mean skin (importScan), which puts a person only near the
 * frame the model decodes in: the mean body's posture and proportions are not the person's,
 * and the model's error rises steeply off its frame (on the example scans, about 0.15 mm of
 * skin error per millimeter of horizontal offset). So the fit re-places the scan: after each
 * fit the scan is moved rigidly onto the fitted skin (alignToSkin: Kabsch rotation, centroid
 * across, soles at the fitted soles' height) and fitted again, as long as that lowers the skin
 * error. Since the fitted skin had followed the scan where it lay, each move goes only part of
 * the way, and a person far from the mean body needs more rounds than a typical one. Every step depends on the scan's shape only, never on where it was given; but where the
 * fit stops (the first step that lowers the loss by less than 0.15 %, often at a shortened step)
 * follows the float rounding of the input: on female-a, a copy moved by 0.1 µm per coordinate
 * ends 0.06 mm of skin error and 0.8 mm of g(z̃) away, so the same scan moved or turned fits to
 * nearly, not exactly, the same body. The example scans come in the model's own frame:
 * re-placed, they fit at 3.08, 2.68 and 2.09 mm, against 2.98, 2.62 and 2.17 mm fitted where
 * they come (female-a and male-b are 1.87 and 1.92 m tall, 178 and 123 mm RMS from the mean
 * skin as aligned; three rounds left them at 3.40 and 3.01 mm). */
import { BROWSER_FIT, fitCode, type FitControl, type FitSettings, type StopReason } from './fitLoop';
import type { FitModel } from './fitModel';
import { LATENT_LIMIT_SIGMAS } from '../model/latentSpace';
import { alignToSkin, composeRigid, IDENTITY_RIGID, type RigidTransform } from '../scan/rigidAlignment';

/** The range every state is held to (a link, a file, a slider), in sigma units, a hair inside
 * so that the float32 code lands inside it after its conversion back. */
const UNIT_BOUND = LATENT_LIMIT_SIGMAS * (1 - 1e-6);

export interface PlacementSettings {
  /** Re-alignments onto the fitted skin after the first fit, each followed by a fit; a round
   * that does not lower the skin error ends them and is dropped. */
  rounds: number;
}

/** Each round costs about one more fit. On 40 bodies of the shifted fit benchmark per sex
 * (Python's mirror of this fit, bundle_fit.py), three rounds ended at a median skin error of
 * 4.19 / 4.39 mm (female / male; p90 5.31 / 7.51 mm) and up to eight at 4.05 / 4.05 mm (p90
 * 5.00 / 7.21 mm), in 8.5 fits on average instead of 4; trying each move twice over first
 * gained no more there and made the fit depend ten times more on the float rounding of where
 * the scan was given. */
export const DEFAULT_PLACEMENT: PlacementSettings = { rounds: 8 };

export interface ScanFit {
  startCode: Float32Array;
  code: Float32Array;
  /** g(z̃): skin rows then wrap rows (2 × 3N), meters. */
  decoded: Float32Array;
  /** The scan as fitted (3N, meters): the given scan moved by `placement`, in the frame the
   * model decodes in. Delta edits and distances to the scan use this one. */
  scanSkin: Float32Array;
  /** The rigid move from the given scan to `scanSkin`. */
  placement: RigidTransform;
  /** Re-alignments kept (0: the scan was fitted where it was given). */
  placementRounds: number;
  /** Skin MAE, Eq. (10), in millimeters: of the encoder's code (NaN when the bundle has no start
   * steps) and of the start code, on the scan as given, and of the fit on `scanSkin`. */
  encoderMaeMm: number;
  startMaeMm: number;
  maeMm: number;
  /** Adam steps of all fits together. */
  steps: number;
  /** Halvings of the step where the loss rose, of all fits together. */
  stepHalvings: number;
  /** Why the kept fit ended. */
  stopReason: StopReason;
  ms: number;
}

export async function fitScan(model: FitModel, scanSkin: Float32Array, control: FitControl = {},
  settings: FitSettings = BROWSER_FIT, weights = new Float32Array(model.vertexCount).fill(1),
  placement: PlacementSettings = DEFAULT_PLACEMENT): Promise<ScanFit> {
  const started = performance.now();
  const units = model.units;
  const n = 3 * model.vertexCount;
  const fits = placement.rounds + 1;
  let stepsBefore = 0;
  // One progress bar over all fits: each may take up to settings.maxSteps steps.
  const roundControl: FitControl = {
    isCancelled: control.isCancelled,
    onProgress: control.onProgress && ((p) => control.onProgress!({ ...p, step: stepsBefore + p.step, maxSteps: fits * settings.maxSteps })),
  };
  const fitAt = async (target: Float32Array, initial: Float32Array) => {
    const objective = units.objectiveInUnits((code) => model.lossAndGradient(code, target, weights));
    // The search stays inside the range: the start and every step are clamped to it, so the
    // code the fit keeps is its best one there (clamped only afterwards, a fit that wandered out
    // came back worse than its start).
    const start = units.toUnits(initial).map((u) => Math.min(UNIT_BOUND, Math.max(-UNIT_BOUND, u)));
    const result = await fitCode(start, objective, { ...settings, bound: UNIT_BOUND }, roundControl);
    const code = units.toCode(result.code);
    return { result, code, decoded: await model.decode(code) };
  };

  const start = await model.start(scanSkin);
  const first = await fitAt(scanSkin, start.code);
  let best = { ...first, target: scanSkin, transform: IDENTITY_RIGID as RigidTransform };
  let steps = first.result.steps;
  let stepHalvings = first.result.stepHalvings;
  let kept = 0;
  for (let round = 1; round <= placement.rounds; round++) {
    if (best.result.stopReason === 'cancelled' || control.isCancelled?.()) break;
    stepsBefore = steps;
    const { aligned, transform } = alignToSkin(best.target, best.decoded.subarray(0, n));
    // Fit again from the previous code or from the encoder's code for the moved scan,
    // whichever is closer to it (the encoder's follows the scan as it moves).
    const restart = await model.start(aligned);
    const [previousLoss, restartLoss] = [
      (await model.lossAndGradient(best.code, aligned, weights)).loss,
      (await model.lossAndGradient(restart.code, aligned, weights)).loss,
    ];
    const next = await fitAt(aligned, restartLoss < previousLoss ? restart.code : best.code);
    steps += next.result.steps;
    stepHalvings += next.result.stepHalvings;
    if (!(next.result.loss < best.result.loss)) break;
    best = { ...next, target: aligned, transform: composeRigid(transform, best.transform) };
    kept = round;
  }
  return {
    startCode: start.code, code: best.code, decoded: best.decoded, scanSkin: best.target,
    placement: best.transform, placementRounds: kept, encoderMaeMm: 1000 * start.encoderLoss,
    startMaeMm: 1000 * (first.result.losses[0] ?? NaN), maeMm: 1000 * best.result.loss,
    steps, stepHalvings, stopReason: best.result.stopReason, ms: performance.now() - started,
  };
}
