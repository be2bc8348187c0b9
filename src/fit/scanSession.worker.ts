/** The scan-session worker: loads the fit graphs of one sex, fits a scan (progress, cancel),
 * keeps the fitted scan and applies delta edits to it (Eq. 11) with the post-processing of
 * Section 5 and the bone warp, answering with whole bodies ready to show. */
import * as ort from 'onnxruntime-web/wasm';
import wasmUrl from 'onnxruntime-web/ort-wasm-simd-threaded.wasm?url';
import { AssetError, fetchManifest, VerifiedAssets } from '../model/assets';
import { loadBodyAssets, type BodyAssets } from '../model/bodyAssets';
import { decoderPartFeed } from '../model/decoderParts';
import type { HeadStitchJson, TopologyJson } from '../model/bundleTypes';
import { decodeInt32, decodeUint8 } from '../geometry/base64';
import { layeredBodyGeometry, type LayerTopology } from '../geometry/layeredBody';
import { vertexNormals } from '../geometry/normals';
import { embedBones, wrapResidualWeights, type WrapResidualWeights } from '../geometry/boneEmbedding';
import { pointWarpReady, rbfCoefficients } from '../geometry/rbf';
import { pointsOutside, solidContainment } from '../postprocess/containment';
import { ALL_STEPS, postprocessLayers, type CollisionSteps, type FixedLayer, type PostprocessSteps,
  type PostprocessTopology } from '../postprocess/postprocessLayers';
import { parseHeadStitch, type HeadStitchRegion } from '../postprocess/headStitch';
import { buildPostprocessTopology } from '../postprocess/postprocessTopology';
import { PUSH_OUT_DEFAULTS, pushOutReference, type PushOutInput, type PushOutResult, type PushOutStats } from '../postprocess/pushOut';
import { buildSurfaceGrid, closestSurfacePoint, type SurfacePoint } from '../postprocess/surfaceQuery';
import type { WasmPushOut } from '../wasm/pushOutWasm';
import { loadCollisionEngine } from '../wasm/collisionEngine';
import { applyDelta, displacementMm, meanDistanceMm } from './deltaEdit';
import { OrtFitModel, startStepCount } from './fitModel';
import { LatentUnits } from './latentUnits';
import { fitScan } from './scanFit';
import { rotationDegrees } from '../scan/rigidAlignment';
import type { AuditedBody, FitPlacement, PersonBody, PersonShown, PushOutRace, ScanSessionRequest, ScanSessionResponse } from './scanSessionProtocol';

interface Loaded {
  assets: BodyAssets;
  model: OrtFitModel;
  layer: LayerTopology;
  post: PostprocessTopology;
  collisions: CollisionSteps;
  boneResidual: WrapResidualWeights | null;
}

interface FittedScan {
  scanSkin: Float32Array;
  /** g(z̃), skin then wrap rows. */
  reference: Float32Array;
  /** The wrap inferred for the scan, pushed under the scan's skin: the base of wrap edits. */
  wrap: Float32Array;
}

const scope = self as unknown as DedicatedWorkerGlobalScope;
let loaded: Loaded | null = null;
let fitted: FittedScan | null = null;
let cancelled = new Set<number>();
let queue: Promise<void> = Promise.resolve();
let wasmPushOut: WasmPushOut | null = null;
/** The last person's layers and push-out input, kept for the test hook's audit. */
let lastPerson: { skin: Float32Array; wrap: Float32Array; pushOutInput: PushOutInput | null } | null = null;

const post = (message: ScanSessionResponse, transfer: Transferable[] = []): void => scope.postMessage(message, transfer);

async function load(sex: 'female' | 'male', modelsUrl: string): Promise<void> {
  loaded = null;
  fitted = null;
  ort.env.wasm.wasmPaths = { wasm: wasmUrl };
  ort.env.wasm.numThreads = 1;
  ort.env.logLevel = 'error';
  const verified = new VerifiedAssets(modelsUrl, await fetchManifest(modelsUrl));
  const assets = await loadBodyAssets(verified, sex);
  const file = (key: string, fallback: string): string => `${sex}/${assets.info.files[key] ?? fallback}`;
  // The start step is optional: a bundle without it starts the fit from the encoder's code.
  const startSteps = startStepCount(assets.info, `${sex}/model.json`);
  const [fitBytes, encoderBytes, startStepBytes, topology, headStitchJson] = await Promise.all([
    verified.bytes(file('fit', 'fit.onnx')), verified.bytes(file('skin_encoder', 'skin_encoder.onnx')),
    startSteps > 0 ? verified.bytes(file('start_step', 'start_step.onnx')) : Promise.resolve(null),
    verified.json<TopologyJson>(file('topology', 'topology.json')),
    verified.json<HeadStitchJson>(file('head_stitch', 'head_stitch.json')),
  ]);
  const options: ort.InferenceSession.SessionOptions = { executionProviders: ['wasm'], graphOptimizationLevel: 'all', logSeverityLevel: 3 };
  const [encoder, fit, decoder, startStep] = await Promise.all([
    ort.InferenceSession.create(new Uint8Array(encoderBytes), options),
    ort.InferenceSession.create(new Uint8Array(fitBytes), options),
    ort.InferenceSession.create(new Uint8Array(assets.decoderBytes), options),
    startStepBytes ? ort.InferenceSession.create(new Uint8Array(startStepBytes), options) : Promise.resolve(null),
  ]);
  const n = assets.info.vertex_count;
  const model = new OrtFitModel(ort.Tensor, {
    encoder, fit, decoder, decoderPart: decoderPartFeed(assets.info.decoder, 'both', `${sex}/model.json`),
    startStep: startStep ? { session: startStep, steps: startSteps } : undefined,
  }, n, assets.info.mean_code.length, LatentUnits.fromLatents(assets.info.latents));
  const meanDecoded = await model.decode(Float32Array.from(assets.info.mean_code));
  const meanSkin = meanDecoded.slice(0, 3 * n);
  if (!topology.e_mask_u8_base64 || !topology.mirror_pairs_i32_base64) {
    throw new AssetError(`${sex}/topology.json`, `${sex}/topology.json has no E mask or mirror pairs (needed to post-process a scan)`);
  }
  let headRegion: HeadStitchRegion;
  try {
    headRegion = parseHeadStitch(headStitchJson, n);
  } catch (error) {
    const name = file('head_stitch', 'head_stitch.json');
    throw new AssetError(name, `${name}: ${error instanceof Error ? error.message : String(error)}`);
  }
  // Once per model: adjacency and regions (no edit pays for them).
  const postTopology: PostprocessTopology = buildPostprocessTopology(assets.faces, n, decodeUint8(topology.e_mask_u8_base64),
    decodeInt32(topology.mirror_pairs_i32_base64), headRegion);
  const engine = await loadCollisionEngine();
  const collisions = engine.steps;
  const backend = engine.backend;
  wasmPushOut = engine.wasm;
  // The bone warp's WebAssembly kernel (it loads by itself): in place before the first edit.
  await pointWarpReady;
  const templateWrap = assets.rbf.templateWrap;
  loaded = {
    assets, model, post: postTopology, collisions,
    boneResidual: templateWrap ? wrapResidualWeights(templateWrap, assets.boneVertices) : null,
    layer: { vertexCount: n, faces: assets.faces },
  };
  const faces = assets.faces.slice();
  post({ type: 'ready', sex, meanSkin, faces, vertexCount: n, pushOutBackend: backend }, [meanSkin.buffer, faces.buffer]);
}

/** Skin and wrap to a whole body: normals, measurements, tapes, bones warped into the wrap. */
function personBody(state: Loaded, scan: FittedScan, skin: Float32Array, wrap: Float32Array, requestId: number,
  postprocess: { pushOut: PushOutStats | null; wrapCollisions: PersonBody['wrapCollisions']; ms: number;
    stepsMs: Record<string, number> }): PersonBody {
  const n = 3 * state.layer.vertexCount;
  const rows = new Float32Array(2 * n);
  rows.set(skin, 0);
  rows.set(wrap, n);
  const started = performance.now();
  const body = layeredBodyGeometry(rows, state.layer, state.assets.measurements);
  const warpStarted = performance.now();
  // Section 5.3, the last post-processing step: the high-res bones re-embedded in the wrap.
  // The warp, then its residual at the wrap: the person's own head, hands and feet (E) hold
  // the bones there, not the warp's extrapolation from outside E (boneEmbedding.ts).
  const coefficients = rbfCoefficients(state.assets.rbf, body.wrap);
  const bones = embedBones(state.assets.rbf, coefficients, body.wrap, state.assets.boneVertices, state.boneResidual);
  const boneWarpMs = performance.now() - warpStarted;
  const boneNormals = vertexNormals(bones, state.assets.boneFaces);
  return { requestId, ...body, bones, boneNormals, displacementMm: displacementMm(body.skin, scan.scanSkin),
    scanSkin: scan.scanSkin.slice(), pushOut: postprocess.pushOut, wrapCollisions: postprocess.wrapCollisions, postprocessMs: postprocess.ms + boneWarpMs,
    postprocessStepsMs: { ...postprocess.stepsMs, boneWarp: boneWarpMs },
    inferenceMs: 0, totalMs: postprocess.ms + performance.now() - started };
}

const transferables = (person: PersonBody): Transferable[] => [person.skin.buffer, person.wrap.buffer, person.skinNormals.buffer,
  person.wrapNormals.buffer, person.bones.buffer, person.boneNormals.buffer, person.displacementMm.buffer, person.scanSkin.buffer,
  ...Object.values(person.tapes).map((t) => t.hull.buffer)];

function editedPerson(state: Loaded, scan: FittedScan, decoded: Float32Array, steps: PostprocessSteps, fixedLayer: FixedLayer,
  show: PersonShown, requestId: number): PersonBody {
  const n = 3 * state.layer.vertexCount;
  const started = performance.now();
  if (show === 'scan') {
    lastPerson = { skin: scan.scanSkin, wrap: scan.wrap, pushOutInput: null };
    return personBody(state, scan, scan.scanSkin, scan.wrap, requestId, { pushOut: null, wrapCollisions: null, ms: 0, stepsMs: {} });
  }
  // Eq. (11): X' = X + g(z) − g(z̃), for the skin (X = the scan) and the wrap (X = its fitted wrap).
  const skin = applyDelta(scan.scanSkin, decoded.subarray(0, n), scan.reference.subarray(0, n));
  const wrap = applyDelta(scan.wrap, decoded.subarray(n, 2 * n), scan.reference.subarray(n, 2 * n));
  const deltaMs = performance.now() - started;
  let pushOutInput: PushOutInput | null = null;
  const result = postprocessLayers(skin, wrap, state.post, steps, fixedLayer, {
    ...state.collisions,
    pushOut: (input) => {
      pushOutInput = input;
      return state.collisions.pushOut(input);
    },
  }, scan.scanSkin);
  lastPerson = { skin: result.skin, wrap: result.wrap, pushOutInput };
  const wrapSide = result.clearance ?? result.pushOut;
  const wrapCollisions = wrapSide ? { tooClose: wrapSide.initialViolations, outside: wrapSide.outside } : null;
  return personBody(state, scan, result.skin, result.wrap, requestId, { pushOut: result.pushOut, wrapCollisions,
    ms: performance.now() - started, stepsMs: { delta: deltaMs, ...result.ms } });
}

/** Wrap vertices outside the skin (winding-number test, no search radius): the skeleton part
 * (outside E, what the push-out resolves) and all of them (E rows are skin plus an offset), and
 * how far the skeleton part's farthest one lies outside (mm, to the closest skin point). */
function protrusions(state: Loaded, skin: Float32Array, wrap: Float32Array): { skeleton: number; all: number; deepestMm: number } {
  const solid = solidContainment(skin, state.post.faces);
  const outside = pointsOutside(solid, wrap, state.post.collisionActive);
  let deepest = 0;
  if (outside.length > 0) {
    const grid = buildSurfaceGrid(skin, state.post.faces, PUSH_OUT_DEFAULTS.cellSizeM, PUSH_OUT_DEFAULTS.marginM);
    const point: SurfacePoint = { found: false, point: new Float64Array(3), normal: new Float64Array(3), distance: 0 };
    for (const v of outside) {
      closestSurfacePoint(grid, wrap[3 * v], wrap[3 * v + 1], wrap[3 * v + 2], Infinity, point);
      if (point.found) deepest = Math.max(deepest, point.distance);
    }
  }
  return { skeleton: outside.length, all: pointsOutside(solid, wrap).length, deepestMm: 1000 * deepest };
}

/** Test hook (bench): decodes `codes` (K × code size, flat), post-processes each as a model
 * body (symmetrize, smooth, push-out with `fixedLayer` kept; no scan, so no head stitching)
 * and counts the protrusions left; without codes, audits the last person shown. */
async function audit(state: Loaded, codes: Float32Array | null, fixedLayer: FixedLayer): Promise<AuditedBody[]> {
  if (!codes) {
    if (!lastPerson) throw new Error('no person to audit');
    const counts = protrusions(state, lastPerson.skin, lastPerson.wrap);
    return [{ outsideSkeleton: counts.skeleton, outsideAll: counts.all, deepestOutsideMm: counts.deepestMm, postprocessMs: 0, pushOut: null }];
  }
  const size = state.assets.info.mean_code.length;
  const n = 3 * state.layer.vertexCount;
  const out: AuditedBody[] = [];
  for (let k = 0; k < codes.length / size; k++) {
    const decoded = await state.model.decode(codes.slice(k * size, (k + 1) * size));
    const started = performance.now();
    const result = postprocessLayers(decoded.slice(0, n), decoded.slice(n, 2 * n), state.post, { ...ALL_STEPS, stitchHead: false },
      fixedLayer, state.collisions, null);
    const postprocessMs = performance.now() - started;
    const counts = protrusions(state, result.skin, result.wrap);
    out.push({ outsideSkeleton: counts.skeleton, outsideAll: counts.all, deepestOutsideMm: counts.deepestMm, postprocessMs, pushOut: result.pushOut });
  }
  return out;
}

/** Test hook (bench): the last person's push-out input through the TypeScript oracle and the
 * WebAssembly build, median of `repeats` runs each, and how far their results differ. */
function racePushOut(repeats: number): PushOutRace {
  const input = lastPerson?.pushOutInput;
  if (!input || !wasmPushOut) throw new Error(input ? 'the WebAssembly push-out is not loaded' : 'no push-out to time (edit the person first)');
  const engine = wasmPushOut;
  const time = (run: () => PushOutResult): { ms: number; result: PushOutResult } => {
    let result = run();
    const samples: number[] = [];
    for (let r = 0; r < repeats; r++) {
      const t = performance.now();
      result = run();
      samples.push(performance.now() - t);
    }
    return { ms: samples.sort((a, b) => a - b)[Math.floor(samples.length / 2)], result };
  };
  const typescript = time(() => pushOutReference(input));
  const wasm = time(() => engine.run(input));
  let maxDifferenceM = 0;
  for (let i = 0; i < wasm.result.positions.length; i++) {
    maxDifferenceM = Math.max(maxDifferenceM, Math.abs(wasm.result.positions[i] - typescript.result.positions[i]));
  }
  return { typescriptMs: typescript.ms, wasmMs: wasm.ms, maxDifferenceM, vertices: input.free.length / 3,
    initialViolations: wasm.result.stats.initialViolations };
}

async function runFit(state: Loaded, requestId: number, givenSkin: Float32Array, steps: PostprocessSteps): Promise<void> {
  const fit = await fitScan(state.model, givenSkin, {
    onProgress: (p) => post({ type: 'progress', requestId, step: p.step, maxSteps: p.maxSteps, lossMm: 1000 * p.loss }),
    isCancelled: () => cancelled.has(requestId),
  });
  // The scan as fitted: moved by the fit onto the fitted skin, in the frame the model decodes
  // in, which every delta edit and distance below needs.
  const scanSkin = fit.scanSkin;
  const n = 3 * state.layer.vertexCount;
  // The wrap inferred from the skin, pushed 2.5 mm under the scan (the scan is ground truth).
  const wrap0 = fit.decoded.slice(n, 2 * n);
  // In E (head, hands, feet) the decoded wrap is the decoded skin plus the template offset:
  // put it at that offset under the scan's own skin, not under the model's.
  for (let v = 0; v < state.layer.vertexCount; v++) {
    if (state.post.collisionActive[v]) continue;
    for (let a = 0; a < 3; a++) wrap0[3 * v + a] += scanSkin[3 * v + a] - fit.decoded[3 * v + a];
  }
  const wrap = steps.pushOut ? state.collisions.pushOut({ free: wrap0, fixed: scanSkin, faces: state.post.faces,
    adjacency: state.post.adjacency, side: 1, active: state.post.collisionActive }).positions : wrap0;
  fitted = { scanSkin, reference: fit.decoded, wrap };
  const person = editedPerson(state, fitted, fit.decoded, steps, 'skin', 'edited', requestId);
  const fittedSkinToScanMm = meanDistanceMm(fit.decoded.subarray(0, n), scanSkin);
  const t = fit.placement.translation;
  const placement: FitPlacement = { rounds: fit.placementRounds, turnedDegrees: rotationDegrees(fit.placement.rotation),
    translationMm: [1000 * t[0], 1000 * t[1], 1000 * t[2]], rotation: Array.from(fit.placement.rotation) };
  post({ type: 'fitted', requestId, person, fit: { code: fit.code, encoderMaeMm: fit.encoderMaeMm, startMaeMm: fit.startMaeMm, maeMm: fit.maeMm, fittedSkinToScanMm, steps: fit.steps,
    stopReason: fit.stopReason, fitMs: fit.ms, placement } }, transferables(person));
}

function reportError(error: unknown, requestId?: number): void {
  post({ type: 'error', requestId, message: error instanceof Error ? error.message : String(error) });
}

/** Work runs one job at a time, in order; a cancel message is read between fit steps. */
function enqueue(job: () => Promise<void>, requestId?: number): void {
  queue = queue.then(job).catch((error) => reportError(error, requestId));
}

scope.onmessage = (event: MessageEvent<ScanSessionRequest>) => {
  const request = event.data;
  switch (request.type) {
    case 'load':
      enqueue(() => load(request.sex, request.modelsUrl));
      break;
    case 'cancel':
      cancelled.add(request.requestId);
      break;
    case 'fit':
      cancelled = new Set();
      enqueue(async () => {
        if (!loaded) throw new Error('the fit model is not loaded');
        await runFit(loaded, request.requestId, request.scanSkin, request.steps);
      }, request.requestId);
      break;
    case 'audit':
      enqueue(async () => {
        if (!loaded) throw new Error('the fit model is not loaded');
        const bodies = request.codes || lastPerson ? await audit(loaded, request.codes, request.fixedLayer) : [];
        const race = request.racePushOut ? racePushOut(request.racePushOut) : null;
        post({ type: 'audit', requestId: request.requestId, bodies, race });
      }, request.requestId);
      break;
    case 'person':
      enqueue(async () => {
        if (!loaded || !fitted) throw new Error('no fitted scan to edit');
        const person = editedPerson(loaded, fitted, request.decoded, request.steps, request.fixedLayer, request.show, request.requestId);
        post({ type: 'person', requestId: request.requestId, person }, transferables(person));
      }, request.requestId);
      break;
  }
};
