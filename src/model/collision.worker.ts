/** The model view's collision step, in a worker of its own: the skin pushed out over the wrap
 * once an edit settles (postprocessLayers.resolveCollisions, the wrap kept). It runs in one
 * piece for 100–160 ms; here it no longer holds up the model worker, so a drag resumed
 * meanwhile decodes at once and the model worker drops the stale result. */
import { resolveCollisions, type CollisionTopology } from '../postprocess/postprocessLayers';
import { buildCollisionTopology } from '../postprocess/postprocessTopology';
import { loadCollisionEngine, type CollisionEngine } from '../wasm/collisionEngine';
import type { CollisionRequest, CollisionResponse } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
let topology: CollisionTopology | null = null;
let engine: Promise<CollisionEngine> | null = null;

const post = (message: CollisionResponse, transfer: Transferable[] = []): void => scope.postMessage(message, transfer);

scope.onmessage = async (event: MessageEvent<CollisionRequest>) => {
  const request = event.data;
  if (request.type === 'topology') {
    topology = buildCollisionTopology(request.faces, request.vertexCount, request.regionE);
    return;
  }
  const { jobId, skin, wrap } = request;
  try {
    if (!topology) throw new Error('no body topology yet');
    engine ??= loadCollisionEngine();
    const { steps, backend } = await engine;
    const resolved = resolveCollisions(skin, wrap, topology, 'wrap', steps);
    const resolvedSkin = Float32Array.from(resolved.skin);
    post({ type: 'resolved', jobId, skin: resolvedSkin, wrapOutside: resolved.clearance?.outside ?? 0, backend }, [resolvedSkin.buffer]);
  } catch (error) {
    post({ type: 'failed', jobId, message: error instanceof Error ? error.message : String(error) });
  }
};
