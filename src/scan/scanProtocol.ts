/** Messages between the UI thread and the scan worker. The file's bytes and the mean skin are
 * transferred in; the aligned scan is transferred back. */
import type { ScanErrorReason } from './scanError';
import type { ImportedScan } from './importScan';

export interface ScanRequest {
  requestId: number;
  name: string;
  bytes: ArrayBuffer;
  meanSkin: Float32Array;
}

export type ScanResponse =
  | { type: 'imported'; requestId: number; scan: ImportedScan; parseMs: number }
  | { type: 'refused'; requestId: number; reason: ScanErrorReason | 'internal'; message: string };
