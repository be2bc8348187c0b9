/** Messages between the UI and the scan-session worker, which owns the fit's ONNX sessions,
 * the fitted scan, and the post-processing (so neither fitting nor post-processing ever runs
 * on the UI thread). The UI sends only codes' decodings; the scan stays in the worker. */
import type { DecodedBody } from '../model/protocol';
import type { Sex } from '../model/bundleTypes';
import type { StopReason } from './fitLoop';
import type { FixedLayer, PostprocessSteps } from '../postprocess/postprocessLayers';
import type { PushOutStats } from '../postprocess/pushOut';

export type ScanSessionRequest =
  | { type: 'load'; sex: Sex; modelsUrl: string }
  | { type: 'fit'; requestId: number; scanSkin: Float32Array; steps: PostprocessSteps }
  | { type: 'cancel'; requestId: number }
  /** The person edited to the code whose decoding is `decoded` (Eq. 11), post-processed. */
  | { type: 'person'; requestId: number; decoded: Float32Array; steps: PostprocessSteps; fixedLayer: FixedLayer; show: PersonShown }
  /** Test hook (bench): post-process model bodies of `codes` (flat K × code size) and count
   * protrusions, or without codes audit the last person; optionally time the push-out in
   * TypeScript and WebAssembly on the last person's input (`racePushOut` runs each). */
  | { type: 'audit'; requestId: number; codes: Float32Array | null; fixedLayer: FixedLayer; racePushOut: number };

/** 'edited': the delta-edited person; 'scan': the original scan with the inferred wrap. */
export type PersonShown = 'edited' | 'scan';

export interface PersonBody extends DecodedBody {
  bones: Float32Array;
  boneNormals: Float32Array;
  /** Per-vertex distance of the shown skin from the original scan, mm (Fig. 11's heatmap). */
  displacementMm: Float32Array;
  /** The original scan's skin, for the overlay. */
  scanSkin: Float32Array;
  pushOut: PushOutStats | null;
  /** Wrap vertices (outside E) within the 2.5 mm margin of the skin before the collision
   * steps, and those left outside the skin after them: from the push-out when the skin was
   * kept, from the wrap-side test of a soft-tissue edit (after the skin's push-out) when the wrap
   * was kept. */
  wrapCollisions: { tooClose: number; outside: number } | null;
  /** All of Section 5 for this edit in the worker: delta edit, symmetrization, smoothing, head
   * stitching, push-out and the bones' RBF re-embedding (ms). */
  postprocessMs: number;
  /** The same by step (delta, symmetrize, smooth, stitchHead, pushOut, boneWarp). */
  postprocessStepsMs: Record<string, number>;
}

/** One body audited by the test hook: wrap vertices outside the skin after post-processing. */
export interface AuditedBody {
  /** Outside region E (the skeleton part of the wrap, which the push-out resolves). */
  outsideSkeleton: number;
  /** All wrap vertices, E rows included. */
  outsideAll: number;
  /** The farthest of the `outsideSkeleton` vertices from the skin, mm (0 when none). */
  deepestOutsideMm: number;
  postprocessMs: number;
  pushOut: PushOutStats | null;
}

/** The push-out timed in both builds on the same input (median ms). */
export interface PushOutRace {
  typescriptMs: number;
  wasmMs: number;
  maxDifferenceM: number;
  vertices: number;
  initialViolations: number;
}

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

export type ScanSessionResponse =
  | { type: 'ready'; sex: Sex; meanSkin: Float32Array; faces: Uint32Array; vertexCount: number; pushOutBackend: 'wasm' | 'typescript' }
  | { type: 'progress'; requestId: number; step: number; maxSteps: number; lossMm: number }
  | { type: 'fitted'; requestId: number; fit: FitSummary; person: PersonBody }
  | { type: 'person'; requestId: number; person: PersonBody }
  | { type: 'audit'; requestId: number; bodies: AuditedBody[]; race: PushOutRace | null }
  | { type: 'error'; requestId?: number; message: string };
