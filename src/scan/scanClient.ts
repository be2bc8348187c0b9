/** The UI thread's handle on the scan worker: one promise per file, or per correction of a raw
 * scan's placement, with the stage's progress. */
import { ScanError, type ScanErrorReason } from './scanError';
import type { ImportedScan } from './importScan';
import type { PlacementCorrections } from './raw/placement';
import type { PlacementSummary } from './rawImport';
import type { RawScanStage, ScanRequest, ScanResponse } from './scanProtocol';

export interface ScanImportResult {
  scan: ImportedScan;
  parseMs: number;
}

/** A raw scan placed in the model's frame, its arrays transferred from the worker. */
export interface PlacedScanResult {
  name: string;
  summary: PlacementSummary;
  points: Float32Array;
  faces: Uint32Array | null;
  readMs: number;
  placeMs: number;
}

export type ScanImportOutcome = ({ kind: 'registered' } & ScanImportResult) | ({ kind: 'raw' } & PlacedScanResult);

export type ScanProgress = (stage: RawScanStage, fraction: number) => void;

/** A refusal of the scan worker, with the stage it came at. */
export class StagedScanError extends ScanError {
  constructor(reason: ScanErrorReason, message: string, readonly stage: RawScanStage) {
    super(reason, message);
  }
}

interface Waiter {
  onProgress: ScanProgress;
  resolve: (outcome: ScanImportOutcome) => void;
  reject: (error: Error) => void;
}

export class ScanClient {
  private readonly worker = new Worker(new URL('./scan.worker.ts', import.meta.url), { type: 'module', name: 'tailorme-scan' });
  private nextId = 1;
  private pending = new Map<number, Waiter>();
  /** Whether the worker holds a raw scan to place again (a file refused while reading leaves
   * the one before it held). */
  private holdsRaw = false;

  constructor() {
    this.worker.onmessage = (event: MessageEvent<ScanResponse>) => {
      const message = event.data;
      const waiter = this.pending.get(message.requestId);
      if (!waiter) return;
      if (message.type === 'progress') {
        waiter.onProgress(message.stage, message.fraction);
        return;
      }
      this.pending.delete(message.requestId);
      if (message.type === 'imported') {
        this.holdsRaw = false;
        waiter.resolve({ kind: 'registered', scan: message.scan, parseMs: message.parseMs });
      } else if (message.type === 'placed') {
        this.holdsRaw = true;
        const { name, summary, points, faces, readMs, placeMs } = message;
        waiter.resolve({ kind: 'raw', name, summary, points, faces, readMs, placeMs });
      } else {
        waiter.reject(new StagedScanError(message.reason === 'internal' ? 'malformed' : message.reason, message.message, message.stage));
      }
    };
  }

  /** Whether a raw scan is held for `place` (the last file was raw and read). */
  get hasRawScan(): boolean {
    return this.holdsRaw;
  }

  /** Reads `bytes` off the UI thread: a registered scan is validated, converted and aligned
   * (`meanSkin` and the template's `faces` are the scan session's `ready.meanSkin`,
   * `ready.faces`); any other scan is read raw and placed. */
  import(name: string, bytes: ArrayBuffer, meanSkin: Float32Array, faces: Uint32Array, onProgress: ScanProgress = () => {}):
    Promise<ScanImportOutcome> {
    const requestId = this.nextId++;
    const request: ScanRequest = { type: 'import', requestId, name, bytes, meanSkin: meanSkin.slice(), faces: faces.slice() };
    return new Promise((resolve, reject) => {
      this.pending.set(requestId, { onProgress, resolve, reject });
      this.worker.postMessage(request, [bytes, request.meanSkin.buffer, request.faces.buffer]);
    });
  }

  /** Places the raw scan held again with `corrections`, without reading its file again. */
  place(corrections: PlacementCorrections, onProgress: ScanProgress = () => {}): Promise<PlacedScanResult> {
    const requestId = this.nextId++;
    return new Promise<ScanImportOutcome>((resolve, reject) => {
      this.pending.set(requestId, { onProgress, resolve, reject });
      this.worker.postMessage({ type: 'place', requestId, corrections } satisfies ScanRequest);
    }).then((outcome) => {
      if (outcome.kind !== 'raw') throw new Error('the scan worker answered a placement with a registered scan');
      return outcome;
    });
  }

  dispose(): void {
    this.worker.terminate();
    for (const waiter of this.pending.values()) waiter.reject(new Error('scan import cancelled'));
    this.pending.clear();
    this.holdsRaw = false;
  }
}
