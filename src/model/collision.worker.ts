/** The model view's collision step, in a worker of its own: the skin pushed out over the wrap
 * once an edit settles (postprocessLayers.resolveCollisions, the wrap kept). It runs in one
 * piece for 100–160 ms; here it no longer holds up the model worker, so a drag resumed
 * meanwhile decodes at once and the model worker drops the stale result. */
import { resolveCollisions, type CollisionTopology } from '../postprocess/postprocessLayers';
import { buildCollisionTopology } from '../postprocess/postprocessTopology';
import { kernelBackend } from '../wasm/kernelBackend';
import type { CollisionRequest, CollisionResponse } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
let topology: CollisionTopology | null = null;
/** Why the last topology could not be built: each job then fails with it. */
let topologyError: string | null = null;

const post = (message: CollisionResponse, transfer: Transferable[] = []): void => scope.postMessage(message, transfer);

// Every failure is answered as `failed` for its job (a bad input: the checks' words; a trap in
// the WebAssembly module: its JS side has already replaced the instance), so this worker stays
// usable for the next body and the model worker's wait always ends.
scope.onmessage = async (event: MessageEvent<CollisionRequest>) => {
  const request = event.data;
  if (request.type === 'topology') {
    topology = null;
    try {
      topology = buildCollisionTopology(request.faces, request.vertexCount, request.regionE);
      topologyError = null;
    } catch (error) {
      topologyError = `the body's triangulation could not be read: ${error instanceof Error ? error.message : String(error)}`;
    }
    return;
  }
  const { jobId, skin, wrap } = request;
  try {
    if (!topology) throw new Error(topologyError ?? 'no body topology yet');
    const { collisions, name: backend } = await kernelBackend();
    const resolved = resolveCollisions(skin, wrap, topology, 'wrap', collisions);
    const resolvedSkin = Float32Array.from(resolved.skin);
    post({ type: 'resolved', jobId, skin: resolvedSkin, wrapOutside: resolved.clearance?.outside ?? 0, backend }, [resolvedSkin.buffer]);
  } catch (error) {
    post({ type: 'failed', jobId, message: error instanceof Error ? error.message : String(error) });
  }
};
