/** The scan worker: parsing a megabyte of text, reading a raw scan of millions of points and
 * placing it never block the UI thread. It keeps the last raw scan read, for corrections. */
import type { RawScan } from './raw/rawScan';
import { placeRaw, readScanForRoute } from './rawImport';
import { ScanError } from './scanError';
import type { RawScanStage, ScanRequest, ScanResponse } from './scanProtocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
/** The last raw scan read and its file's name. */
let lastRaw: { name: string; raw: RawScan } | null = null;

const post = (response: ScanResponse, transfer: Transferable[] = []): void => scope.postMessage(response, transfer);

function refuse(requestId: number, stage: RawScanStage, error: unknown): void {
  post(error instanceof ScanError
    ? { type: 'refused', requestId, stage, reason: error.reason, message: error.message }
    : { type: 'refused', requestId, stage, reason: 'internal', message: `the scan could not be read: ${String(error)}` });
}

function place(requestId: number, readMs: number, corrections: Parameters<typeof placeRaw>[1]): void {
  if (!lastRaw) {
    post({ type: 'refused', requestId, stage: 'placing', reason: 'internal', message: 'no raw scan is held to place again: choose the file again' });
    return;
  }
  post({ type: 'progress', requestId, stage: 'placing', fraction: 0 });
  const started = performance.now();
  let placed;
  try {
    placed = placeRaw(lastRaw.raw, corrections);
  } catch (error) {
    refuse(requestId, 'placing', error);
    return;
  }
  const { summary, points, faces } = placed;
  post({ type: 'placed', requestId, name: lastRaw.name, summary, points, faces, readMs, placeMs: performance.now() - started },
    faces ? [points.buffer, faces.buffer] : [points.buffer]);
}

scope.onmessage = (event: MessageEvent<ScanRequest>) => {
  const request = event.data;
  if (request.type === 'place') {
    place(request.requestId, 0, request.corrections);
    return;
  }
  const { requestId, name, bytes, meanSkin, faces } = request;
  const started = performance.now();
  let route;
  try {
    route = readScanForRoute(name, new Uint8Array(bytes), meanSkin, faces,
      (fraction) => post({ type: 'progress', requestId, stage: 'reading', fraction }));
  } catch (error) {
    refuse(requestId, 'reading', error);
    return;
  }
  if (route.kind === 'registered') {
    lastRaw = null;
    const { scan } = route;
    post({ type: 'imported', requestId, scan, parseMs: performance.now() - started }, [scan.skin.buffer]);
    return;
  }
  lastRaw = { name, raw: route.raw };
  place(requestId, performance.now() - started, {});
};
