/** The wrap decoder's worker: decoder.onnx's wrap part (the skeleton layer) in an ORT session of
 * its own, one thread, beside the model worker's skin session (wrapDecoder.ts). */
import { DecoderSession } from './decoderSession';
import type { DecoderPartFeed } from './decoderParts';
import type { WrapDecoderRequest, WrapDecoderResponse } from './wrapDecoder';

const scope = self as unknown as DedicatedWorkerGlobalScope;
let session: Promise<{ session: DecoderSession; part: DecoderPartFeed }> | null = null;
/** The last decode queued: runs wait for it (one ORT session runs one call at a time). */
let queue: Promise<void> = Promise.resolve();

const post = (message: WrapDecoderResponse, transfer: Transferable[] = []): void => scope.postMessage(message, transfer);
const messageOf = (error: unknown): string => (error instanceof Error ? error.message : String(error));

scope.onmessage = (event: MessageEvent<WrapDecoderRequest>) => {
  const request = event.data;
  if (request.type === 'load') {
    session = DecoderSession.create(request.model, request.input, request.output, request.inputShape, 1)
      .then(async (created) => {
        for (let i = 0; i < 2; i++) await created.decode(request.warmup, request.part);
        return { session: created, part: request.part };
      });
    session.then(() => post({ type: 'ready' }), (error) => post({ type: 'error', jobId: null, message: messageOf(error) }));
    return;
  }
  const { jobId, code } = request;
  if (!session) {
    post({ type: 'error', jobId, message: 'no model loaded' });
    return;
  }
  const ready = session;
  queue = queue.then(async () => {
    const { session: loaded, part } = await ready;
    const rows = await loaded.decode(code, part);
    post({ type: 'decoded', jobId, rows }, [rows.buffer]);
  }).catch((error) => post({ type: 'error', jobId, message: messageOf(error) }));
};
