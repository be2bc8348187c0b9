/** The model worker: owns the ORT session of the current sex, decodes codes into skin and
 * wrap (with normals, measurements, tapes) and embeds the high-res bones in the wrap.
 * Decodes run one at a time; the bone warp runs in slices and gives way to any new decode. */
import { AssetError, fetchManifest, VerifiedAssets } from './assets';
import { loadBodyAssets, type BodyAssets } from './bodyAssets';
import { DecoderSession, ortRuntime, preloadRuntime } from './decoderSession';
import type { LoadedModel, WorkerRequest, WorkerResponse } from './protocol';
import { vertexNormals } from '../geometry/normals';
import { layeredBodyGeometry, type LayerTopology } from '../geometry/layeredBody';
import { addWrapResidual, bonesFollowingRegion, wrapResidualWeights, type WrapResidualWeights } from '../geometry/boneEmbedding';
import { rbfCoefficients, warpPoints } from '../geometry/rbf';

interface LoadedState {
  assets: BodyAssets;
  session: DecoderSession;
  topology: LayerTopology;
  lastWrap: Float32Array | null;
  /** The bones' nearest template-wrap vertices, and which bones they tie to region E (head,
   * hands, feet), found at the first bone warp. */
  boneResidual: { weights: WrapResidualWeights; inRegionE: Uint8Array } | null;
}

const scope = self as unknown as DedicatedWorkerGlobalScope;
let loaded: LoadedState | null = null;
let loading: Promise<void> | null = null;
let pendingDecode: { requestId: number; code: Float32Array } | null = null;
let pendingBones: number | null = null;
let pumping: Promise<void> | null = null;

const post = (message: WorkerResponse, transfer: Transferable[] = []): void => scope.postMessage(message, transfer);

/** Lets queued messages in (a MessageChannel turn, not clamped like nested setTimeout). */
function yieldToMessages(): Promise<void> {
  return new Promise((resolve) => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => resolve();
    channel.port2.postMessage(null);
  });
}

function reportError(error: unknown): void {
  if (error instanceof AssetError) post({ type: 'error', message: error.message, file: error.file });
  else post({ type: 'error', message: error instanceof Error ? error.message : String(error) });
}

async function load(request: Extract<WorkerRequest, { type: 'load' }>): Promise<void> {
  const started = performance.now();
  const previous = loaded;
  loaded = null;
  pendingDecode = null;
  pendingBones = null;
  if (pumping) await pumping;
  if (previous) await previous.session.release();
  const ort = ortRuntime(request.threads ?? null, self.crossOriginIsolated, navigator.hardwareConcurrency || 1);
  preloadRuntime(ort.threads); // ORT's chunk loads while the assets are fetched and verified
  const manifest = await fetchManifest(request.modelsUrl);
  const verified = new VerifiedAssets(request.modelsUrl, manifest);
  const assets = await loadBodyAssets(verified, request.sex);
  const { info } = assets;
  const session = await DecoderSession.create(assets.decoderBytes, info.decoder.input, info.decoder.output,
    info.decoder.input_shape, ort.threads);
  const warmup = Float32Array.from(info.mean_code);
  for (let i = 0; i < 2; i++) await session.decode(warmup);
  const vertexCount = info.vertex_count;
  loaded = {
    assets, session, lastWrap: null, boneResidual: null,
    topology: { vertexCount, faces: assets.faces },
  };
  const model: LoadedModel = {
    sex: request.sex, info, faces: assets.faces, boneFaces: assets.boneFaces,
    skeletonWrapVertices: assets.skeletonWrapVertices,
    boneVertexCount: assets.boneVertices.length / 3, templateBones: assets.boneVertices.slice(),
    measurementNames: assets.measurements.names, bytesFetched: verified.bytesFetched,
    threads: ort.threads, threadsNote: ort.note, loadMs: performance.now() - started,
  };
  post({ type: 'ready', model });
}

async function decode(state: LoadedState, requestId: number, code: Float32Array): Promise<void> {
  const started = performance.now();
  const output = await state.session.decode(code);
  const inferenceMs = performance.now() - started;
  const body = layeredBodyGeometry(output, state.topology, state.assets.measurements);
  state.lastWrap = body.wrap.slice();
  const tapes = body.tapes;
  const transfer: Transferable[] = [body.skin.buffer, body.wrap.buffer, body.skinNormals.buffer, body.wrapNormals.buffer,
    ...Object.values(tapes).map((t) => t.hull.buffer)];
  post({ type: 'decoded', body: { requestId, ...body, inferenceMs, totalMs: performance.now() - started } }, transfer);
}

/** The bone warp in slices of vertices, then the wrap's residual (boneEmbedding.ts); returns
 * false if a decode arrived meanwhile. The bones follow the wrap shown: outside region E it is
 * decoded from the skeleton code alone, so soft tissue moves none of the bones held there;
 * inside E the wrap is the skin at the template offset, and the skull, hand and foot bones
 * follow the skin that the decoder gives those regions. */
async function warpBones(state: LoadedState, requestId: number): Promise<boolean> {
  if (!state.lastWrap) return false;
  const wrap = state.lastWrap;
  const started = performance.now();
  const coefficients = rbfCoefficients(state.assets.rbf, wrap);
  const bones = state.assets.boneVertices;
  const out = new Float32Array(bones.length);
  const slice = 3 * 4096;
  for (let at = 0; at < bones.length; at += slice) {
    const end = Math.min(bones.length, at + slice);
    warpPoints(state.assets.rbf, coefficients, bones.subarray(at, end), out.subarray(at, end));
    await yieldToMessages();
    if (pendingDecode || loaded !== state) return false;
  }
  const templateWrap = state.assets.rbf.templateWrap;
  if (templateWrap && !state.boneResidual) {
    const weights = wrapResidualWeights(templateWrap, bones);
    state.boneResidual = { weights, inRegionE: bonesFollowingRegion(weights, regionE(state)) };
  }
  if (state.boneResidual) addWrapResidual(state.assets.rbf, coefficients, wrap, state.boneResidual.weights, out);
  const normals = vertexNormals(out, state.assets.boneFaces);
  const inRegionE = state.boneResidual?.inRegionE.slice() ?? new Uint8Array(bones.length / 3);
  post({ type: 'bones', bones: { requestId, vertices: out, normals, inRegionE, warpMs: performance.now() - started } },
    [out.buffer, normals.buffer, inRegionE.buffer]);
  return true;
}

/** Region E as a vertex mask: the wrap vertices that are not skeleton proper. */
function regionE(state: LoadedState): Uint8Array {
  const mask = new Uint8Array(state.topology.vertexCount).fill(1);
  for (const v of state.assets.skeletonWrapVertices) mask[v] = 0;
  return mask;
}

/** Runs queued work one job at a time: the latest decode first, then the bones. */
function pump(): Promise<void> {
  pumping ??= runQueue().finally(() => (pumping = null));
  return pumping;
}

async function runQueue(): Promise<void> {
  try {
    while (loaded && (pendingDecode || pendingBones !== null)) {
      const state = loaded;
      if (pendingDecode) {
        const { requestId, code } = pendingDecode;
        pendingDecode = null;
        await decode(state, requestId, code);
      } else if (pendingBones !== null) {
        const requestId = pendingBones;
        pendingBones = null;
        if (!(await warpBones(state, requestId))) post({ type: 'bonesSkipped', requestId });
      }
      await yieldToMessages();
    }
  } catch (error) {
    reportError(error);
  }
}

/** ORT's pthreads are named em-pthread; should one ever load this script, ORT's own handler must
 * keep the thread's messages (replacing it is what hung threaded sessions before). */
const isOrtThread = scope.name.startsWith('em-pthread');

if (!isOrtThread) scope.onmessage = (event: MessageEvent<WorkerRequest>) => {
  const request = event.data;
  if (request.type === 'load') {
    loading = (loading ?? Promise.resolve()).then(() => load(request)).catch(reportError).then(() => pump());
  } else if (request.type === 'decode') {
    pendingDecode = { requestId: request.requestId, code: request.code };
    if (loaded) void pump();
  } else if (request.type === 'bones') {
    pendingBones = request.requestId;
    if (loaded) void pump();
  }
};
