/** Messages between the UI thread and the scan worker. The file's bytes, the mean skin and the
 * template's faces are transferred in; the aligned scan, or the placed raw scan's points and
 * triangles, are transferred back. The worker keeps the last raw scan it read, so that a
 * correction of its placement ('place') places it again without reading the file again. */
import type { ScanErrorReason } from './scanError';
import type { ImportedScan } from './importScan';
import type { PlacementCorrections } from './raw/placement';
import type { PlacementSummary } from './rawImport';

export type RawScanStage = 'reading' | 'placing';

export type ScanRequest =
  | {
    type: 'import';
    requestId: number;
    name: string;
    bytes: ArrayBuffer;
    meanSkin: Float32Array;
    /** The template's triangles (the scan session's `ready.faces`). */
    faces: Uint32Array;
  }
  /** The last raw scan placed again with `corrections` (each replaces what placement decided). */
  | { type: 'place'; requestId: number; corrections: PlacementCorrections };

export type ScanResponse =
  | { type: 'imported'; requestId: number; scan: ImportedScan; parseMs: number }
  | { type: 'progress'; requestId: number; stage: RawScanStage; fraction: number }
  | {
    type: 'placed'; requestId: number; name: string; summary: PlacementSummary;
    /** Kept points in the model's frame (metres) and the triangles among them (null: a point cloud). */
    points: Float32Array; faces: Uint32Array | null;
    /** 0 when the scan was placed again without reading. */
    readMs: number; placeMs: number;
  }
  | { type: 'refused'; requestId: number; stage: RawScanStage; reason: ScanErrorReason | 'internal'; message: string };
