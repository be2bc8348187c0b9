/** Messages between the UI thread and the scan worker. The file's bytes, the mean skin and the
 * template's faces are transferred in; the aligned scan is transferred back. */
import type { ScanErrorReason } from './scanError';
import type { ImportedScan } from './importScan';

export interface ScanRequest {
  requestId: number;
  name: string;
  bytes: ArrayBuffer;
  meanSkin: Float32Array;
  /** The template's triangles (the scan session's `ready.faces`). */
  faces: Uint32Array;
}

export type ScanResponse =
  | { type: 'imported'; requestId: number; scan: ImportedScan; parseMs: number }
  | { type: 'refused'; requestId: number; reason: ScanErrorReason | 'internal'; message: string };
