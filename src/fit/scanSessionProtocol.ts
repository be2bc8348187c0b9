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
  | { type: 'person'; requestId: number; decoded: Float32Array; steps: PostprocessSteps; fixedLayer: FixedLayer; show: PersonShown };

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
  postprocessMs: number;
}

export interface FitSummary {
  code: Float32Array;
  startMaeMm: number;
  maeMm: number;
  steps: number;
  stopReason: StopReason;
  fitMs: number;
}

export type ScanSessionResponse =
  | { type: 'ready'; sex: Sex; meanSkin: Float32Array; faces: Uint32Array; vertexCount: number; pushOutBackend: 'wasm' | 'typescript' }
  | { type: 'progress'; requestId: number; step: number; maxSteps: number; lossMm: number }
  | { type: 'fitted'; requestId: number; fit: FitSummary; person: PersonBody }
  | { type: 'person'; requestId: number; person: PersonBody }
  | { type: 'error'; requestId?: number; message: string };
