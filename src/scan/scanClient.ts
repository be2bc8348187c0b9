/** The UI thread's handle on the scan worker: one promise per file. */
import { ScanError } from './scanError';
import type { ImportedScan } from './importScan';
import type { ScanRequest, ScanResponse } from './scanProtocol';

export interface ScanImportResult {
  scan: ImportedScan;
  parseMs: number;
}

export class ScanClient {
  private readonly worker = new Worker(new URL('./scan.worker.ts', import.meta.url), { type: 'module', name: 'tailorme-scan' });
  private nextId = 1;
  private pending = new Map<number, { resolve: (r: ScanImportResult) => void; reject: (e: Error) => void }>();

  constructor() {
    this.worker.onmessage = (event: MessageEvent<ScanResponse>) => {
      const message = event.data;
      const waiter = this.pending.get(message.requestId);
      if (!waiter) return;
      this.pending.delete(message.requestId);
      if (message.type === 'imported') waiter.resolve({ scan: message.scan, parseMs: message.parseMs });
      else waiter.reject(new ScanError(message.reason === 'internal' ? 'malformed' : message.reason, message.message));
    };
  }

  /** Parses, validates, converts and aligns `bytes` off the UI thread; `meanSkin` and the
   * template's `faces` are the scan session's (`ready.meanSkin`, `ready.faces`). */
  import(name: string, bytes: ArrayBuffer, meanSkin: Float32Array, faces: Uint32Array): Promise<ScanImportResult> {
    const requestId = this.nextId++;
    const request: ScanRequest = { requestId, name, bytes, meanSkin: meanSkin.slice(), faces: faces.slice() };
    return new Promise((resolve, reject) => {
      this.pending.set(requestId, { resolve, reject });
      this.worker.postMessage(request, [bytes, request.meanSkin.buffer, request.faces.buffer]);
    });
  }

  dispose(): void {
    this.worker.terminate();
    for (const waiter of this.pending.values()) waiter.reject(new Error('scan import cancelled'));
    this.pending.clear();
  }
}
