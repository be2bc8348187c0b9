/** Messages between the UI and the scan session, which runs in the model worker beside the
 * model's decodes (src/fit/scanSession.ts) and owns the fit's ONNX sessions, the fitted scan
 * and the post-processing (so neither fitting nor post-processing ever runs on the UI thread).
 * They travel on a port of their own (the model worker's `scanSession` request); the scan
 * stays in the worker. The persons of later decodes come with those decodes
 * (src/model/protocol.ts, `person`). */
import type { PersonAsk, PersonBody, PersonShown } from '../model/protocol';
import type { Sex } from '../model/bundleTypes';
import type { StopReason } from './fitLoop';
import type { PostprocessSteps } from '../postprocess/postprocessLayers';
import type { RefusalFigure, Registration, RegistrationRefusalReason, RegistrationStage } from './registration/registrationTypes';

export type { PersonAsk, PersonBody, PersonShown };

export type ScanSessionRequest =
  /** Sets up the fit for the model of `sex` (the one the model worker has loaded). */
  | { type: 'load'; sex: Sex }
  | { type: 'fit'; requestId: number; scanSkin: Float32Array; steps: PostprocessSteps }
  /** Registers a raw scan placed in the model's frame (points, and its triangles or null for a
   * point cloud, both transferred), then fits the registered skin as a registered scan is fitted. */
  | { type: 'register'; requestId: number; points: Float32Array; faces: Uint32Array | null; steps: PostprocessSteps }
  /** Stops the fit or registration `requestId` at its next check. */
  | { type: 'cancel'; requestId: number }
  /** The person of the model worker's last decoding, derived again (display or steps changed). */
  | ({ type: 'person'; requestId: number } & PersonAsk);

export interface FitSummary {
  code: Float32Array;
  /** Skin MAE (Eq. 10, mm) of the skin encoder's code (NaN without start steps), of the start
   * code after the start steps, and of the fit. */
  encoderMaeMm: number;
  startMaeMm: number;
  maeMm: number;
  /** Mean per-vertex Euclidean distance of the fitted model skin g(z̃) to the scan as fitted, mm. */
  fittedSkinToScanMm: number;
  /** Adam steps of all the fit's rounds together. */
  steps: number;
  /** Halvings of the step where the loss rose, summed over the placement rounds' fits. */
  stepHalvings: number;
  /** Why the kept round's fit ended. */
  stopReason: StopReason;
  fitMs: number;
  /** How the fit moved the scan it was given (aligned to the mean skin) onto the fitted skin. */
  placement: FitPlacement;
}

/** The rigid move the fit applied to the scan (src/fit/scanFit.ts): p ↦ R p + t. */
export interface FitPlacement {
  /** Re-alignments onto the fitted skin that were kept (0: fitted where it was given). */
  rounds: number;
  /** Rotation angle of R, degrees. */
  turnedDegrees: number;
  /** t, millimeters. */
  translationMm: [number, number, number];
  /** R, row-major 3×3. */
  rotation: number[];
}

/** What the page shows of a registration: the parts of it that cross to the page. */
export type RegistrationSummary = Pick<Registration, 'restSkin' | 'scanToModelMm' | 'scanToModelMedianMm' | 'scanToModelP90Mm'
  | 'coverage' | 'iterations' | 'stageMs' | 'ms'>;

export type ScanSessionResponse =
  | { type: 'ready'; sex: Sex; meanSkin: Float32Array; faces: Uint32Array; vertexCount: number; pushOutBackend: 'wasm' | 'typescript' }
  | { type: 'progress'; requestId: number; step: number; maxSteps: number; lossMm: number }
  | { type: 'fitted'; requestId: number; fit: FitSummary; person: PersonBody }
  | { type: 'registerProgress'; requestId: number; stage: RegistrationStage; fraction: number; scanToModelMm: number }
  /** The registration and the fit of its skin; the scan's points come back (transferred) for the heatmap. */
  | { type: 'registered'; requestId: number; registration: RegistrationSummary; fit: FitSummary; person: PersonBody; points: Float32Array }
  /** Not a standing person, too little of one, or cancelled: nothing was kept. */
  | { type: 'refused'; requestId: number; reason: RegistrationRefusalReason; message: string; figure?: RefusalFigure }
  | { type: 'person'; requestId: number; person: PersonBody }
  | { type: 'error'; requestId?: number; message: string };
