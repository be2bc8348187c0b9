/** The messages of raw scans between the page and its workers: the scan worker's progress,
 * placements and refusals with their stage (ScanClient), and the scan session's registration
 * with its stages' progress, its answer, its refusal and its cancel (ScanSessionClient). */
import { describe, expect, it } from 'vitest';
import { ScanClient, StagedScanError } from '../../src/scan/scanClient';
import type { ScanRequest, ScanResponse } from '../../src/scan/scanProtocol';
import type { PlacementSummary } from '../../src/scan/rawImport';
import { ScanSessionClient } from '../../src/fit/scanSessionClient';
import type { ScanSessionRequest, ScanSessionResponse } from '../../src/fit/scanSessionProtocol';
import { RegistrationRefused, type RegistrationProgress } from '../../src/fit/registration/registrationTypes';
import { ALL_STEPS } from '../../src/postprocess/postprocessLayers';
import { useFakeWorker } from './fakeWorker';

const scanWorker = useFakeWorker<ScanRequest, ScanResponse>();

const summary = { unit: 'mm', corrections: {} } as unknown as PlacementSummary;

describe('ScanClient', () => {
  it('passes the reading and placing progress on, and resolves a placed raw scan', async () => {
    const client = new ScanClient();
    const stages: string[] = [];
    const pending = client.import('cloud.ply', new ArrayBuffer(8), new Float32Array(3), new Uint32Array(3), (stage, f) => stages.push(`${stage} ${f}`));
    const request = scanWorker().sent[0];
    expect(request).toMatchObject({ type: 'import', name: 'cloud.ply' });
    scanWorker().reply({ type: 'progress', requestId: request.requestId, stage: 'reading', fraction: 0.5 });
    scanWorker().reply({ type: 'progress', requestId: request.requestId, stage: 'placing', fraction: 0 });
    const points = new Float32Array(9);
    scanWorker().reply({ type: 'placed', requestId: request.requestId, name: 'cloud.ply', summary, points, faces: null, readMs: 5, placeMs: 7 });
    const outcome = await pending;
    expect(stages).toEqual(['reading 0.5', 'placing 0']);
    expect(outcome).toMatchObject({ kind: 'raw', name: 'cloud.ply', readMs: 5, placeMs: 7, faces: null });
    if (outcome.kind === 'raw') expect(outcome.points).toBe(points);
    expect(client.hasRawScan).toBe(true);
  });

  it('places the held scan again with corrections, and refuses with the stage', async () => {
    const client = new ScanClient();
    void client.import('a.stl', new ArrayBuffer(8), new Float32Array(3), new Uint32Array(3));
    scanWorker().reply({ type: 'placed', requestId: scanWorker().sent[0].requestId, name: 'a.stl', summary, points: new Float32Array(3), faces: null,
      readMs: 1, placeMs: 1 });
    const again = client.place({ flipUp: true });
    expect(scanWorker().sent[1]).toMatchObject({ type: 'place', corrections: { flipUp: true } });
    scanWorker().reply({ type: 'refused', requestId: scanWorker().sent[1].requestId, stage: 'placing', reason: 'implausible-size', message: 'too few' });
    const error = await again.catch((e: unknown) => e);
    expect(error).toBeInstanceOf(StagedScanError);
    expect(error).toMatchObject({ stage: 'placing', reason: 'implausible-size', message: 'too few' });
    // A refusal while placing again leaves the raw scan held: it can be corrected once more.
    expect(client.hasRawScan).toBe(true);
  });

  it('ends the pending read on dispose (a cancel while reading)', async () => {
    const client = new ScanClient();
    const pending = client.import('big.ply', new ArrayBuffer(8), new Float32Array(3), new Uint32Array(3));
    client.dispose();
    await expect(pending).rejects.toThrow('cancelled');
    expect(client.hasRawScan).toBe(false);
  });
});

/** A MessagePort stand-in: records what the client posts (with its transfer list) and answers. */
class FakePort {
  sent: { message: ScanSessionRequest; transfer: Transferable[] }[] = [];
  onmessage: ((event: MessageEvent<ScanSessionResponse>) => void) | null = null;
  postMessage(message: ScanSessionRequest, transfer: Transferable[] = []): void {
    this.sent.push({ message, transfer });
  }
  reply(message: ScanSessionResponse): void {
    this.onmessage?.({ data: message } as MessageEvent<ScanSessionResponse>);
  }
  close(): void {}
}

describe('ScanSessionClient registration', () => {
  it('sends the points and faces transferred, reports each stage and the fit, and resolves with the scan\'s points back', async () => {
    const port = new FakePort();
    const client = new ScanSessionClient(port as unknown as MessagePort);
    const stages: RegistrationProgress[] = [];
    const steps: number[] = [];
    const points = new Float32Array(30), faces = Uint32Array.of(0, 1, 2);
    const pending = client.register(points, faces, ALL_STEPS, (p) => stages.push(p), (step) => steps.push(step));
    const { message, transfer } = port.sent[0];
    expect(message).toMatchObject({ type: 'register', points, faces });
    expect(transfer).toEqual([points.buffer, faces.buffer]);
    const requestId = (message as { requestId: number }).requestId;
    port.reply({ type: 'registerProgress', requestId, stage: 'pose-and-shape', fraction: 0.25, scanToModelMm: 8 });
    port.reply({ type: 'registerProgress', requestId: requestId + 99, stage: 'detail', fraction: 1, scanToModelMm: 1 });
    port.reply({ type: 'progress', requestId, step: 3, maxSteps: 120, lossMm: 2 });
    client.cancelFit();
    expect(port.sent[1].message).toEqual({ type: 'cancel', requestId });
    const back = new Float32Array(30);
    const registration = { restSkin: new Float32Array(6), scanToModelMm: new Float32Array(10), scanToModelMedianMm: 1, scanToModelP90Mm: 3,
      coverage: 0.9, iterations: 12, stageMs: { indexing: 1, 'pose-and-shape': 2, detail: 3, distances: 4 }, ms: 10 };
    port.reply({ type: 'registered', requestId, registration, fit: {} as never, person: {} as never, points: back });
    const result = await pending;
    expect(stages).toEqual([{ stage: 'pose-and-shape', fraction: 0.25, scanToModelMm: 8 }]);
    expect(steps).toEqual([3]);
    expect(result.points).toBe(back);
    expect(result.registration.coverage).toBe(0.9);
  });

  it('rejects a refusal as RegistrationRefused with its reason and figure', async () => {
    const port = new FakePort();
    const client = new ScanSessionClient(port as unknown as MessagePort);
    const pending = client.register(new Float32Array(3), null, ALL_STEPS, () => {}, () => {});
    expect(port.sent[0].transfer).toHaveLength(1);
    const requestId = (port.sent[0].message as { requestId: number }).requestId;
    const figure = { measure: 'depth-to-height', value: 1, limit: 0.6, unit: 'ratio' } as const;
    port.reply({ type: 'refused', requestId, reason: 'not-a-body', message: 'The scan is as deep as it is tall.', figure });
    const error = await pending.catch((e: unknown) => e);
    expect(error).toBeInstanceOf(RegistrationRefused);
    expect(error).toMatchObject({ reason: 'not-a-body', figure });
  });
});
