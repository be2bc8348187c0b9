/** The model worker: owns the ORT session of the current sex, decodes codes into skin and
 * wrap (with normals, measurements, tapes) and embeds the high-res bones in the wrap. It
 * decodes the skin itself while a worker of its own decodes the wrap (wrapDecoder.ts), so
 * the two parts of decoder.onnx run at once on two cores; once an
 * edit settles, the collision step (in collision.worker.ts) pushes the skin out over the wrap
 * (switchable in the page). Decodes run one at a time; the bone warp runs in slices, and both
 * it and the wait for the collision step give way to any new decode.
 * The scan session (src/fit/scanSession.ts) runs here too, on the same runtime, decoder and
 * assets: its requests come on a port of their own and run in this worker's queue; while a
 * fitted scan is shown, a decode is turned into the edited person here and answered as such. */
import { AssetError, fetchManifest, VerifiedAssets } from './assets';
import { loadBodyAssets, type BodyAssets } from './bodyAssets';
import { DecoderSession, ortRuntime, preloadRuntime } from './decoderSession';
import type { CollisionRequest, CollisionResponse, LoadedModel, PersonAsk, SettledBody, WeightPersonAsk, WorkerRequest, WorkerResponse } from './protocol';
import { vertexNormals } from '../geometry/normals';
import { bodyReadings, layersGeometry, type LayerTopology } from '../geometry/layeredBody';
import { addSkinInRegionE, decoderPartFeed, wrapCodeEntries, type DecoderPartFeed } from './decoderParts';
import { WrapDecoder } from './wrapDecoder';
import { addWrapResidual, bonesFollowingRegion, wrapResidualWeights, type WrapResidualWeights } from '../geometry/boneEmbedding';
import { rbfCoefficients, warpPoints } from '../geometry/rbf';
import { kernelBackend, type KernelBackend } from '../wasm/kernelBackend';
import { personTransferables, ScanSession } from '../fit/scanSession';
import type { ScanSessionRequest, ScanSessionResponse } from '../fit/scanSessionProtocol';
import { RegistrationRefused } from '../fit/registration/registrationTypes';
import { WeightJobs, type WeightShown } from './weightJob';

interface LoadedState {
  sex: LoadedModel['sex'];
  verified: VerifiedAssets;
  assets: BodyAssets;
  /** The kernels (TypeScript or WebAssembly) of the bone warp and the scan's post-processing. */
  kernels: KernelBackend;
  /** decoder.onnx, run here: both layers until the wrap decoder's worker is ready (and if it
   * cannot start), then the skin part while that worker runs the wrap part. */
  session: DecoderSession;
  /** The part feeds: both layers and the skin run here, the wrap in the wrap decoder's worker. */
  parts: Record<'both' | 'skin' | 'wrap', DecoderPartFeed>;
  wrapDecoder: WrapDecoder | null;
  /** Whether the wrap decoder's worker was started (once, when this worker first goes idle). */
  wrapDecoderStarted: boolean;
  topology: LayerTopology;
  /** The last decoded layers (kept for the bone warp and the collision step). */
  lastLayers: { skin: Float32Array; wrap: Float32Array } | null;
  /** The last decode's times, which its settled body carries on. */
  lastTimings: { inferenceMs: number; totalMs: number };
  /** Whether the collision worker holds this model's triangulation (sent at the first step). */
  collisionTopologySent: boolean;
  /** The bones' nearest template-wrap vertices, and which bones they tie to region E (head,
   * hands, feet), found at the first bone warp. */
  boneResidual: { weights: WrapResidualWeights; inRegionE: Uint8Array } | null;
  /** The scan session of this model, set up at its first request; `scanReady` once it is. */
  scan: Promise<ScanSession> | null;
  scanReady: ScanSession | null;
  /** The weight dial's paths on this model. */
  weight: WeightJobs;
}

const scope = self as unknown as DedicatedWorkerGlobalScope;
let loaded: LoadedState | null = null;
let loading: Promise<void> | null = null;
let pendingDecode: { requestId: number; code: Float32Array; wrapShown: boolean; person: PersonAsk | null } | null = null;
let pendingBones: { requestId: number; resolveCollisions: boolean } | null = null;
/** The newest weight dial value asked (an older one waiting is answered by it). */
let pendingWeight: Extract<WorkerRequest, { type: 'weight' }> | null = null;
let pumping: Promise<void> | null = null;
/** The scan session's requests, run in the queue after the latest decode (each answers its
 * own errors on the scan port). */
const scanJobs: ((state: LoadedState) => Promise<void>)[] = [];
let scanPort: MessagePort | null = null;
/** Fits asked to stop (read between the fit's steps). */
let cancelledFits = new Set<number>();

/** The collision step starts only after the body has been left alone this long: it runs in
 * one piece (tens of milliseconds, more on the first call), so it waits out a drag's pauses. */
const COLLISION_QUIET_MS = 150;
/** The readings of a decode wait this long for a newer decode, which then replaces them. */
const READINGS_QUIET_MS = 2;
/** Ends the current wait (the quiet time, or the collision worker's answer) when a decode arrives. */
let interruptWait: (() => void) | null = null;

/** Resolves true after `ms`, or false as soon as a decode request arrives. */
function quietFor(ms: number): Promise<boolean> {
  return new Promise((resolve) => {
    const timer = setTimeout(() => {
      interruptWait = null;
      resolve(true);
    }, ms);
    interruptWait = () => {
      clearTimeout(timer);
      interruptWait = null;
      resolve(false);
    };
  });
}

/** The collision worker, started at the first collision step; its answers by job. */
let collisionWorker: Worker | null = null;
let collisionJobs = 0;
const collisionWaiters = new Map<number, (response: CollisionResponse | null) => void>();
/** Per job sent and not answered yet (its wait may have ended), the timer that gives up on it. */
const collisionTimers = new Map<number, ReturnType<typeof setTimeout>>();
/** A job unanswered this long is taken to be stuck: a step takes 50–200 ms (a little more the
 * first time), but a body whose closest-point searches sweep the whole grid can take minutes,
 * and every later job would queue behind it. */
const COLLISION_TIMEOUT_MS = 20_000;

/** Stops the collision worker: its waiting jobs fail with `message`, and the next step starts a
 * fresh worker (sent the triangulation again), so no wait is left hanging. */
function dropCollisionWorker(message: string): void {
  collisionWorker?.terminate();
  collisionWorker = null;
  for (const [jobId, resolve] of collisionWaiters) resolve({ type: 'failed', jobId, message });
  collisionWaiters.clear();
  for (const timer of collisionTimers.values()) clearTimeout(timer);
  collisionTimers.clear();
  if (loaded) loaded.collisionTopologySent = false;
}

/** One collision step in the collision worker; `interruptible`: a decode arriving ends the wait
 * (the weight dial's table waits it out, being one job of the queue). */
function collisionStep(state: LoadedState, skin: Float32Array, wrap: Float32Array, interruptible = true): Promise<CollisionResponse | null> {
  if (!collisionWorker) {
    collisionWorker = new Worker(new URL('./collision.worker.ts', import.meta.url), { type: 'module', name: 'tailorme-collisions' });
    collisionWorker.onmessage = (event: MessageEvent<CollisionResponse>) => {
      const { jobId } = event.data;
      clearTimeout(collisionTimers.get(jobId));
      collisionTimers.delete(jobId);
      collisionWaiters.get(jobId)?.(event.data);
      collisionWaiters.delete(jobId);
    };
    // A worker that cannot load or crashes fails its jobs (the decoded body stays shown).
    collisionWorker.onerror = (event) => {
      event.preventDefault();
      dropCollisionWorker(`the collision worker stopped${event.message ? ` (${event.message})` : ''}; the next body is processed afresh`);
    };
  }
  const worker = collisionWorker;
  const send = (message: CollisionRequest, transfer: Transferable[] = []) => worker.postMessage(message, transfer);
  if (!state.collisionTopologySent) {
    send({ type: 'topology', faces: state.assets.faces, vertexCount: state.topology.vertexCount, regionE: state.assets.regionE });
    state.collisionTopologySent = true;
  }
  const jobId = ++collisionJobs;
  const job = { skin: skin.slice(), wrap: wrap.slice() };
  send({ type: 'resolve', jobId, ...job }, [job.skin.buffer, job.wrap.buffer]);
  collisionTimers.set(jobId, setTimeout(() => {
    collisionTimers.delete(jobId);
    if (collisionWorker === worker) dropCollisionWorker('the collision step took too long for this body; the next body is processed afresh');
  }, COLLISION_TIMEOUT_MS));
  return new Promise((resolve) => {
    collisionWaiters.set(jobId, resolve);
    if (!interruptible) return;
    // A decode request (or another model) ends the wait; the worker's late answer is dropped.
    interruptWait = () => {
      interruptWait = null;
      collisionWaiters.delete(jobId);
      resolve(null);
    };
  });
}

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
  pendingWeight = null;
  interruptWait?.();
  if (pumping) await pumping;
  if (previous) {
    previous.wrapDecoder?.terminate();
    await previous.scanReady?.release();
    await previous.session.release();
  }
  const ort = ortRuntime(request.threads ?? null, self.crossOriginIsolated, navigator.hardwareConcurrency || 1);
  preloadRuntime(ort.threads); // ORT's chunk loads while the assets are fetched and verified
  const kernels = kernelBackend(); // and the kernels module
  const manifest = await fetchManifest(request.modelsUrl);
  const verified = new VerifiedAssets(request.modelsUrl, manifest);
  const assets = await loadBodyAssets(verified, request.sex);
  const { info } = assets;
  const file = `${request.sex}/model.json`;
  const parts = { both: decoderPartFeed(info.decoder, 'both', file), skin: decoderPartFeed(info.decoder, 'skin', file),
    wrap: decoderPartFeed(info.decoder, 'wrap', file) };
  const { input, output, input_shape: inputShape } = info.decoder;
  const session = await DecoderSession.create(assets.decoderBytes, input, output, inputShape, ort.threads);
  const warmup = Float32Array.from(info.mean_code);
  for (let i = 0; i < 2; i++) await session.decode(warmup, parts.both);
  const vertexCount = info.vertex_count;
  const state: LoadedState = {
    sex: request.sex, verified, kernels: await kernels, scan: null, scanReady: null,
    assets, session, parts, wrapDecoder: null, wrapDecoderStarted: false, lastLayers: null, lastTimings: { inferenceMs: 0, totalMs: 0 },
    collisionTopologySent: false, boneResidual: null, topology: { vertexCount, faces: assets.faces },
    weight: new WeightJobs({ info, faces: assets.faces, decodeSkin: (code) => session.decode(code, parts.skin) }),
  };
  loaded = state;
  const model: LoadedModel = {
    sex: request.sex, info, faces: assets.faces, boneFaces: assets.boneFaces,
    skeletonWrapVertices: assets.skeletonWrapVertices, sampler: assets.sampler, editDirections: assets.editDirections,
    boneVertexCount: assets.boneVertices.length / 3, templateBones: assets.boneVertices.slice(),
    measurementNames: assets.measurements.names, bytesFetched: verified.bytesFetched,
    threads: ort.threads, threadsNote: ort.note, loadMs: performance.now() - started,
  };
  post({ type: 'ready', model });
}

/** Both parts at once: the wrap in its worker (or kept, when the edit left the entries it reads
 * alone), the skin here; then the skin's region-E rows are added to the wrap. (Both layers
 * here while that worker is not ready, or after it failed.) What the view draws is posted
 * first; the readings (and the wrap's normals, when the wrap is hidden) follow in a second
 * message, so the body on screen never waits for them, and give way to a newer decode that
 * arrives within READINGS_QUIET_MS. */
async function decode(state: LoadedState, requestId: number, code: Float32Array, wrapShown: boolean, person: PersonAsk | null): Promise<void> {
  const started = performance.now();
  let layers: { skin: Float32Array; wrap: Float32Array } | null = null;
  const wrapDecoder = state.wrapDecoder;
  if (wrapDecoder) {
    const wrapRows = wrapDecoder.decode(code);
    wrapRows.catch(() => undefined); // handled below, after the skin
    const skinRows = await state.session.decode(code, state.parts.skin);
    try {
      layers = { skin: skinRows, wrap: addSkinInRegionE((await wrapRows).slice(), skinRows, state.assets.regionE) };
    } catch (error) {
      // A wrap worker that fails is let go: this worker decodes both layers from now on.
      console.warn(`decoding both layers in one worker: ${error instanceof Error ? error.message : String(error)}`);
      wrapDecoder.terminate();
      if (state.wrapDecoder === wrapDecoder) state.wrapDecoder = null;
    }
  }
  const wrapInWorker = layers !== null;
  if (!layers) {
    const both = await state.session.decode(code, state.parts.both);
    const n = 3 * state.topology.vertexCount;
    layers = { skin: both.slice(0, n), wrap: both.slice(n, 2 * n) };
  }
  const { skin, wrap } = layers;
  const inferenceMs = performance.now() - started;
  const scan = person ? state.scanReady : null;
  if (person && scan?.hasFit) {
    // A fitted scan is shown: the decoding becomes the person here, and only the person leaves.
    state.lastLayers = { skin, wrap };
    state.lastTimings = { inferenceMs, totalMs: performance.now() - started };
    answerPerson(state, scan, requestId, person);
    return;
  }
  const { faces } = state.topology;
  const skinNormals = vertexNormals(skin, faces);
  const wrapNormals = wrapShown ? vertexNormals(wrap, faces) : null;
  const kept = { skin: skin.slice(), wrap: wrap.slice() };
  state.lastLayers = kept;
  state.lastTimings = { inferenceMs, totalMs: performance.now() - started };
  const drawn: Transferable[] = [skin.buffer, wrap.buffer, skinNormals.buffer, ...(wrapNormals ? [wrapNormals.buffer] : [])];
  post({ type: 'decoded', layers: { requestId, skin, wrap, skinNormals, wrapNormals, ...state.lastTimings,
    wrapInWorker } }, drawn);
  // A newer code arriving meanwhile (a drag faster than the decodes) would make these readings
  // stale before they are shown: they wait a moment and give way to it (the latest wins here
  // too, and the body a drag stops at gets them).
  if (!(await quietFor(READINGS_QUIET_MS)) || pendingDecode || loaded !== state) return;
  const readings = bodyReadings(kept.skin, kept.wrap, state.topology, state.assets.measurements);
  const lateNormals = wrapNormals ? null : vertexNormals(kept.wrap, faces);
  const transfer: Transferable[] = [...(lateNormals ? [lateNormals.buffer] : []), ...Object.values(readings.tapes).map((t) => t.hull.buffer)];
  post({ type: 'measured', body: { requestId, readings, wrapNormals: lateNormals } }, transfer);
}

/** The bone warp in slices of vertices, then the wrap's residual (boneEmbedding.ts); returns
 * false if a decode arrived meanwhile. The bones follow the wrap shown: outside region E it is
 * decoded from the skeleton code alone, so soft tissue moves none of the bones held there;
 * inside E the wrap is the skin at the template offset, and the skull, hand and foot bones
 * follow the skin that the decoder gives those regions. */
async function warpBones(state: LoadedState, requestId: number, withCollisions: boolean): Promise<boolean> {
  if (!state.lastLayers) return false;
  const { skin, wrap } = state.lastLayers;
  const started = performance.now();
  const coefficients = rbfCoefficients(state.assets.rbf, wrap);
  const bones = state.assets.boneVertices;
  const out = new Float32Array(bones.length);
  const slice = 3 * 4096;
  for (let at = 0; at < bones.length; at += slice) {
    const end = Math.min(bones.length, at + slice);
    warpPoints(state.assets.rbf, coefficients, bones.subarray(at, end), out.subarray(at, end), state.kernels.pointWarp);
    await yieldToMessages();
    if (pendingDecode || pendingWeight || loaded !== state) return false;
  }
  const residual = boneResidualOf(state);
  if (residual) addWrapResidual(state.assets.rbf, coefficients, wrap, residual.weights, out, state.kernels.pointWarp);
  const warpMs = performance.now() - started;
  if (withCollisions && !(await quietFor(COLLISION_QUIET_MS))) return false;
  if (pendingDecode || pendingWeight || loaded !== state) return false;
  const { settled, collisionFailure } = withCollisions ? await settleCollisions(state, requestId, skin, wrap)
    : { settled: null, collisionFailure: null };
  if (pendingDecode || pendingWeight || loaded !== state) return false;
  const normals = vertexNormals(out, state.assets.boneFaces);
  const inRegionE = state.boneResidual?.inRegionE.slice() ?? new Uint8Array(bones.length / 3);
  const transfer: Transferable[] = [out.buffer, normals.buffer, inRegionE.buffer];
  if (settled) {
    transfer.push(settled.skin.buffer, settled.wrap.buffer, settled.skinNormals.buffer, settled.wrapNormals.buffer,
      ...Object.values(settled.tapes).map((t) => t.hull.buffer));
  }
  post({ type: 'bones', bones: { requestId, vertices: out, normals, inRegionE, settled, collisionFailure, warpMs } }, transfer);
  return true;
}

/** The collision step on the decoded body with the skeleton kept (the paper's rule for a
 * soft-tissue edit; in the model view the skeleton code alone defines the skeleton, so it is
 * kept for every edit, and the bones, which follow it, still move with the skeleton only): the
 * skin pushed out over the wrap, then measured again. `settled` is null when nothing moved or
 * the step failed; `collisionFailure` then says why it failed. */
async function settleCollisions(state: LoadedState, requestId: number, skin: Float32Array, wrap: Float32Array):
  Promise<{ settled: SettledBody | null; collisionFailure: string | null }> {
  const started = performance.now();
  const response = await collisionStep(state, skin, wrap);
  if (!response || pendingDecode || pendingWeight || loaded !== state) return { settled: null, collisionFailure: null };
  // A failed post-processing step leaves the decoded body as it is; it is not a model error,
  // and the page says it in its status line.
  if (response.type === 'failed') return { settled: null, collisionFailure: response.message };
  const resolvedSkin = response.skin;
  let moved = 0, maxMove = 0;
  for (let v = 0; v < state.topology.vertexCount; v++) {
    const d = Math.hypot(resolvedSkin[3 * v] - skin[3 * v], resolvedSkin[3 * v + 1] - skin[3 * v + 1], resolvedSkin[3 * v + 2] - skin[3 * v + 2]);
    if (d > 0.0005) moved++;
    maxMove = Math.max(maxMove, d);
  }
  if (maxMove === 0) return { settled: null, collisionFailure: null };
  const body = layersGeometry(resolvedSkin, wrap.slice(), state.topology, state.assets.measurements);
  const ms = performance.now() - started;
  return { settled: { requestId, ...body, ...state.lastTimings, skinVerticesMoved: moved, skinMaxMoveMm: 1000 * maxMove,
    wrapOutside: response.wrapOutside, collisionMs: ms, backend: response.backend }, collisionFailure: null };
}

/** The bones' nearest template-wrap vertices (found once per model), null in bundles without
 * the template wrap. */
function boneResidualOf(state: LoadedState): LoadedState['boneResidual'] {
  const templateWrap = state.assets.rbf.templateWrap;
  if (templateWrap && !state.boneResidual) {
    const weights = wrapResidualWeights(templateWrap, state.assets.boneVertices);
    state.boneResidual = { weights, inRegionE: bonesFollowingRegion(weights, state.assets.regionE) };
  }
  return state.boneResidual;
}

const postScan = (message: ScanSessionResponse, transfer: Transferable[] = []): void => scanPort?.postMessage(message, transfer);
const messageOf = (error: unknown): string => (error instanceof Error ? error.message : String(error));

/** The scan session of this model, set up once on its runtime (again after a failed try). */
function scanSessionOf(state: LoadedState): Promise<ScanSession> {
  state.scan ??= ScanSession.create({ sex: state.sex, ort: state.session.ort, decoder: state.session.inference, verified: state.verified,
    assets: state.assets, kernels: state.kernels, boneResidual: boneResidualOf(state)?.weights ?? null });
  const pending = state.scan;
  pending.then((scan) => {
    if (state.scan === pending) state.scanReady = scan;
  }, () => {
    if (state.scan === pending) state.scan = null;
  });
  return pending;
}

/** The last decoding as the fitted scan's person, posted as the answer to decode `requestId`. */
function answerPerson(state: LoadedState, scan: ScanSession, requestId: number, ask: PersonAsk): void {
  const { skin, wrap } = state.lastLayers!;
  const rows = new Float32Array(skin.length + wrap.length);
  rows.set(skin, 0);
  rows.set(wrap, skin.length);
  try {
    const person = scan.person(rows, ask.steps, ask.fixedLayer, ask.show, requestId, ask.posed);
    post({ type: 'person', requestId, person, failure: null }, personTransferables(person));
  } catch (error) {
    post({ type: 'person', requestId, person: null, failure: messageOf(error) });
  }
}

/** How the weight dial's bodies are shown: the fitted person (her skin detail, and her skin
 * after the delta edit and the post-processing), or a model body, settled by the collision step
 * when it is on (a step that fails leaves the decoded skin, as the page does). */
function weightShownOf(state: LoadedState, ask: WeightPersonAsk | null, settle: boolean, baseCode: Float32Array): WeightShown {
  const scan = ask ? state.scanReady : null;
  const detail = scan?.skinDetail;
  if (ask && scan && detail) {
    return { person: { detail, shownSkin: async (code) => {
      const shown = code.every((value, i) => value === baseCode[i]) ? ask.base : ask.edited;
      return scan.personSkin(await state.session.decode(code, state.parts.both), shown.steps, shown.fixedLayer);
    } } };
  }
  if (!settle) return { settledSkin: null };
  const n = 3 * state.topology.vertexCount;
  return { settledSkin: async (code) => {
    const both = await state.session.decode(code, state.parts.both);
    const skin = both.slice(0, n);
    const response = await collisionStep(state, skin, both.slice(n, 2 * n), false);
    return response?.type === 'resolved' ? response.skin : skin;
  } };
}

/** A scan request, run in the queue once the models asked for so far are loaded. */
function scheduleScan(job: (state: LoadedState) => Promise<void>, requestId?: number): void {
  const guarded = (state: LoadedState): Promise<void> => job(state).catch((error: unknown) => postScan({ type: 'error', requestId, message: messageOf(error) }));
  void (loading ?? Promise.resolve()).then(() => {
    scanJobs.push(guarded);
    if (loaded) void pump();
  });
}

function openScanSession(port: MessagePort): void {
  scanPort?.close();
  scanPort = port;
  port.onmessage = (event: MessageEvent<ScanSessionRequest>) => {
    const request = event.data;
    switch (request.type) {
      case 'load':
        scheduleScan(async (state) => {
          if (state.sex !== request.sex) throw new Error(`the ${state.sex} model is loaded, not the ${request.sex} one`);
          const scan = await scanSessionOf(state);
          const meanSkin = scan.meanSkin.slice();
          const faces = state.assets.faces.slice();
          postScan({ type: 'ready', sex: state.sex, meanSkin, faces, vertexCount: state.topology.vertexCount, pushOutBackend: state.kernels.name },
            [meanSkin.buffer, faces.buffer]);
        });
        break;
      case 'cancel':
        cancelledFits.add(request.requestId);
        break;
      case 'fit':
        cancelledFits = new Set();
        scheduleScan(async (state) => {
          const scan = await scanSessionOf(state);
          const { fit, person } = await scan.fit(request.requestId, request.scanSkin, request.steps, {
            onProgress: (step, maxSteps, lossMm) => postScan({ type: 'progress', requestId: request.requestId, step, maxSteps, lossMm }),
            isCancelled: () => cancelledFits.has(request.requestId),
          });
          postScan({ type: 'fitted', requestId: request.requestId, fit, person }, personTransferables(person));
        }, request.requestId);
        break;
      case 'register':
        cancelledFits = new Set();
        scheduleScan(async (state) => {
          const { requestId, points, faces, steps } = request;
          const scan = await scanSessionOf(state);
          const isCancelled = (): boolean => cancelledFits.has(requestId);
          try {
            const { registration, fit, person } = await scan.register(requestId, { points, faces }, steps, {
              onRegistrationProgress: (p) => postScan({ type: 'registerProgress', requestId, stage: p.stage, fraction: p.fraction, scanToModelMm: p.scanToModelMm }),
              onProgress: (step, maxSteps, lossMm) => postScan({ type: 'progress', requestId, step, maxSteps, lossMm }),
              isCancelled,
            });
            const { restSkin, scanToModelMm, scanToModelMedianMm, scanToModelP90Mm, coverage, iterations, stageMs, ms } = registration;
            // The registration is not kept here: its arrays go to the page as they are.
            const summary = { restSkin, scanToModelMm, scanToModelMedianMm, scanToModelP90Mm, coverage, iterations, stageMs: { ...stageMs }, ms };
            postScan({ type: 'registered', requestId, registration: summary, fit, person, points },
              [...personTransferables(person), summary.restSkin.buffer, summary.scanToModelMm.buffer, points.buffer]);
          } catch (error) {
            if (!(error instanceof RegistrationRefused)) throw error;
            postScan({ type: 'refused', requestId, reason: error.reason, message: error.message, figure: error.figure });
          }
        }, request.requestId);
        break;
      case 'person':
        scheduleScan(async (state) => {
          const scan = state.scanReady;
          if (!scan?.hasFit || !state.lastLayers) throw new Error('no fitted scan to edit');
          const { skin, wrap } = state.lastLayers;
          const rows = new Float32Array(skin.length + wrap.length);
          rows.set(skin, 0);
          rows.set(wrap, skin.length);
          const person = scan.person(rows, request.steps, request.fixedLayer, request.show, request.requestId, request.posed);
          postScan({ type: 'person', requestId: request.requestId, person }, personTransferables(person));
        }, request.requestId);
        break;
    }
  };
}

/** Starts the wrap decoder's worker, which takes over the wrap part once its session is ready.
 * It starts once this worker first goes idle (the first body decoded and its bones warped):
 * its wasm compile then competes with nothing the page waits for, and ORT's wasm is in the
 * browser's cache. Until it is ready, and if it cannot start, this worker decodes both layers. */
function startWrapDecoder(state: LoadedState): void {
  state.wrapDecoderStarted = true;
  const { info } = state.assets;
  const { input, output, input_shape: inputShape } = info.decoder;
  const wrapDecoder = new WrapDecoder(state.assets.decoderBytes, input, output, inputShape, state.parts.wrap,
    wrapCodeEntries(info), Float32Array.from(info.mean_code));
  wrapDecoder.whenReady().then(() => {
    if (loaded === state) state.wrapDecoder = wrapDecoder;
    else wrapDecoder.terminate();
  }, (error: unknown) => {
    wrapDecoder.terminate();
    console.warn(`decoding both layers in one worker: ${error instanceof Error ? error.message : String(error)}`);
  });
}

/** Runs queued work one job at a time: the latest decode first, then the bones. */
function pump(): Promise<void> {
  pumping ??= runQueue().finally(() => (pumping = null));
  return pumping;
}

async function runQueue(): Promise<void> {
  try {
    while (loaded && (pendingDecode || pendingWeight || scanJobs.length > 0 || pendingBones !== null)) {
      const state = loaded;
      if (pendingDecode) {
        const { requestId, code, wrapShown, person } = pendingDecode;
        pendingDecode = null;
        await decode(state, requestId, code, wrapShown, person);
      } else if (pendingWeight) {
        const { requestId, baseCode, percent, person, settle } = pendingWeight;
        pendingWeight = null;
        const answer = await state.weight.answer(requestId, baseCode, percent, weightShownOf(state, person, settle, baseCode));
        if (loaded === state) post({ type: 'weight', answer }, answer.ok ? [answer.solution.code.buffer] : []);
      } else if (scanJobs.length > 0) {
        await scanJobs.shift()!(state);
      } else if (pendingBones !== null) {
        const bones = pendingBones;
        pendingBones = null;
        if (!(await warpBones(state, bones.requestId, bones.resolveCollisions))) {
          // A weight dial value asked meanwhile goes first; these bones follow it unless a decode
          // replaces the body (then its own bones are asked for).
          if (pendingWeight && !pendingDecode && loaded === state) pendingBones ??= bones;
          else post({ type: 'bonesSkipped', requestId: bones.requestId });
        }
      }
      await yieldToMessages();
    }
    if (loaded && !loaded.wrapDecoderStarted) startWrapDecoder(loaded);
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
    pendingDecode = { requestId: request.requestId, code: request.code, wrapShown: request.wrapShown, person: request.person };
    interruptWait?.();
    if (loaded) void pump();
  } else if (request.type === 'bones') {
    pendingBones = { requestId: request.requestId, resolveCollisions: request.resolveCollisions };
    if (loaded) void pump();
  } else if (request.type === 'weight') {
    pendingWeight = request;
    interruptWait?.();
    if (loaded) void pump();
  } else if (request.type === 'scanSession') {
    openScanSession(request.port);
  }
};
