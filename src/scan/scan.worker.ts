/** The scan worker: parsing a megabyte of text and aligning it never blocks the UI thread. */
import { importScan } from './importScan';
import { ScanError } from './scanError';
import type { ScanRequest, ScanResponse } from './scanProtocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;

scope.onmessage = (event: MessageEvent<ScanRequest>) => {
  const { requestId, name, bytes, meanSkin, faces } = event.data;
  const started = performance.now();
  let response: ScanResponse;
  try {
    const scan = importScan(name, new Uint8Array(bytes), meanSkin, faces);
    response = { type: 'imported', requestId, scan, parseMs: performance.now() - started };
    scope.postMessage(response, [scan.skin.buffer]);
    return;
  } catch (error) {
    response = error instanceof ScanError
      ? { type: 'refused', requestId, reason: error.reason, message: error.message }
      : { type: 'refused', requestId, reason: 'internal', message: `the scan could not be read: ${String(error)}` };
  }
  scope.postMessage(response);
};
