/** Messages of the bench's audit worker (scanAudit.worker.ts), which the test hook starts for
 * `npm run bench` and nothing in the app's own flow does: protrusions left after post-processing,
 * the push-out timed in its two builds, and a fitted code decoded again for the fit benchmark.
 * Not part of the model worker's protocol. */
import type { Sex } from '../model/bundleTypes';
import type { FixedLayer, PostprocessSteps } from '../postprocess/postprocessLayers';
import type { PushOutStats } from '../postprocess/pushOut';

/** One body audited: wrap vertices outside the skin after post-processing. */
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

/** A person's edit as the scan session made it, to be made again here: the scan as fitted,
 * the fitted code, the code edited to, and how it was post-processed. */
export interface PersonEdit {
  scanSkin: Float32Array;
  fittedCode: Float32Array;
  code: Float32Array;
  steps: PostprocessSteps;
  fixedLayer: FixedLayer;
}

export type ScanAuditRequest =
  | { type: 'load'; sex: Sex; modelsUrl: string }
  /** Post-processes model bodies of `codes` (flat K × code size; symmetrize, smooth, push-out
   * with `fixedLayer` kept, no head stitching: no scan) and counts the protrusions left. */
  | { type: 'codes'; requestId: number; codes: Float32Array; fixedLayer: FixedLayer }
  /** Counts the protrusions of a person's post-processed layers. */
  | { type: 'person'; requestId: number; skin: Float32Array; wrap: Float32Array }
  /** Makes `edit` again and times its push-out in TypeScript and WebAssembly, `repeats` runs each. */
  | { type: 'race'; requestId: number; edit: PersonEdit; repeats: number }
  /** Decodes `code` with both decoder parts: skin rows then wrap rows, as the scan session's g(z). */
  | { type: 'decode'; requestId: number; code: Float32Array };

export type ScanAuditResponse =
  | { type: 'bodies'; requestId: number; bodies: AuditedBody[] }
  | { type: 'race'; requestId: number; race: PushOutRace }
  | { type: 'decoded'; requestId: number; rows: Float32Array }
  | { type: 'error'; requestId: number | null; message: string };
