/** The model worker's handle on the wrap decoder's worker: one post per wrap decode, the kept
 * rows for an edit that leaves the entries the wrap reads alone, and a failure that rejects
 * and is not kept. */
import { describe, expect, it } from 'vitest';
import { WrapDecoder, type WrapDecoderRequest, type WrapDecoderResponse } from '../../src/model/wrapDecoder';
import { useFakeWorker } from './fakeWorker';

describe('wrap decoder client', () => {
  const lastWorker = useFakeWorker<WrapDecoderRequest, WrapDecoderResponse>();

  const start = () => {
    const part = { input: 'part', value: BigInt64Array.of(2n) };
    const decoder = new WrapDecoder(new ArrayBuffer(8), 'z', 'vertices', [1, 3], part, Uint32Array.from([0]), new Float32Array(3));
    const worker = lastWorker();
    worker.reply({ type: 'ready' });
    const decodes = () => worker.sent.filter((m): m is Extract<WrapDecoderRequest, { type: 'decode' }> => m.type === 'decode');
    return { decoder, worker, decodes };
  };

  it('keeps the rows of a code whose wrap entries did not change', async () => {
    const { decoder, worker, decodes } = start();
    await decoder.whenReady();
    const first = decoder.decode(Float32Array.from([1, 2, 3]));
    expect(decodes()).toHaveLength(1);
    worker.reply({ type: 'decoded', jobId: decodes()[0].jobId, rows: Float32Array.from([7, 7, 7]) });
    expect(await first).toEqual(Float32Array.from([7, 7, 7]));
    const kept = await decoder.decode(Float32Array.from([1, 9, 9])); // entry 0, the one the wrap reads, unchanged
    expect(kept).toBe(await first); // the same rows, no new run
    expect(decodes()).toHaveLength(1);
    void decoder.decode(Float32Array.from([5, 2, 3]));
    expect(decodes()).toHaveLength(2);
  });

  it('rejects a failed decode and does not keep it', async () => {
    const { decoder, worker, decodes } = start();
    const failed = decoder.decode(Float32Array.from([1, 2, 3]));
    worker.reply({ type: 'error', jobId: decodes()[0].jobId, message: 'out of memory' });
    await expect(failed).rejects.toThrow(/wrap decoder failed: out of memory/);
    void decoder.decode(Float32Array.from([1, 2, 3]));
    expect(decodes()).toHaveLength(2);
  });

  it('rejects whenReady when the session cannot start', async () => {
    const part = { input: 'part', value: BigInt64Array.of(2n) };
    const decoder = new WrapDecoder(new ArrayBuffer(8), 'z', 'vertices', [1, 3], part, Uint32Array.from([0]), new Float32Array(3));
    lastWorker().reply({ type: 'error', jobId: null, message: 'no wasm' });
    await expect(decoder.whenReady()).rejects.toThrow(/could not start: no wasm/);
  });
});
