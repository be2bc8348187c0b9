/** The bench's audit worker (started by the test hook only): its own decoder session and the
 * post-processing topology of one sex, to count the protrusions left after post-processing, to
 * time the push-out's two builds on the input of a person's edit, made again here with the
 * scan session's own functions, and to decode a fitted code again (the fit benchmark's g(z̃)). */
import { fetchManifest, VerifiedAssets } from '../model/assets';
import { loadBodyAssets } from '../model/bodyAssets';
import type { Sex } from '../model/bundleTypes';
import { decoderPartFeed, type DecoderPartFeed } from '../model/decoderParts';
import { DecoderSession } from '../model/decoderSession';
import { pointsOutside, solidContainment } from '../postprocess/containment';
import { ALL_STEPS, postprocessLayers, type FixedLayer, type PostprocessTopology } from '../postprocess/postprocessLayers';
import { PUSH_OUT_DEFAULTS, pushOutReference, type PushOutInput, type PushOutResult } from '../postprocess/pushOut';
import { buildSurfaceGrid, closestSurfacePoint, type SurfacePoint } from '../postprocess/surfaceQuery';
import { kernelBackend, type KernelBackend } from '../wasm/kernelBackend';
import { editedLayers, fittedWrap, loadPostprocessTopology } from './scanSession';
import type { AuditedBody, PersonEdit, PushOutRace, ScanAuditRequest, ScanAuditResponse } from './scanAuditProtocol';

interface Loaded {
  sex: Sex;
  decoder: DecoderSession;
  both: DecoderPartFeed;
  post: PostprocessTopology;
  kernels: KernelBackend;
  codeSize: number;
}

const scope = self as unknown as DedicatedWorkerGlobalScope;
let loaded: Promise<Loaded> | null = null;
let queue: Promise<void> = Promise.resolve();

const post = (message: ScanAuditResponse): void => scope.postMessage(message);

async function load(sex: Sex, modelsUrl: string): Promise<Loaded> {
  const verified = new VerifiedAssets(modelsUrl, await fetchManifest(modelsUrl));
  const assets = await loadBodyAssets(verified, sex);
  const { input, output, input_shape: inputShape } = assets.info.decoder;
  const [decoder, post, kernels] = await Promise.all([DecoderSession.create(assets.decoderBytes, input, output, inputShape, 1),
    loadPostprocessTopology(verified, assets, sex), kernelBackend()]);
  return { sex, decoder, both: decoderPartFeed(assets.info.decoder, 'both', `${sex}/model.json`), post, kernels,
    codeSize: assets.info.mean_code.length };
}

/** Wrap vertices outside the skin (winding-number test, no search radius): the skeleton part
 * (outside E, what the push-out resolves) and all of them (E rows are skin plus an offset), and
 * how far the skeleton part's farthest one lies outside (mm, to the closest skin point). */
function protrusions(post: PostprocessTopology, skin: Float32Array, wrap: Float32Array): { skeleton: number; all: number; deepestMm: number } {
  const solid = solidContainment(skin, post.faces);
  const outside = pointsOutside(solid, wrap, post.collisionActive);
  let deepest = 0;
  if (outside.length > 0) {
    const grid = buildSurfaceGrid(skin, post.faces, PUSH_OUT_DEFAULTS.cellSizeM, PUSH_OUT_DEFAULTS.marginM);
    const point: SurfacePoint = { found: false, point: new Float64Array(3), normal: new Float64Array(3), distance: 0 };
    for (const v of outside) {
      closestSurfacePoint(grid, wrap[3 * v], wrap[3 * v + 1], wrap[3 * v + 2], Infinity, point);
      if (point.found) deepest = Math.max(deepest, point.distance);
    }
  }
  return { skeleton: outside.length, all: pointsOutside(solid, wrap).length, deepestMm: 1000 * deepest };
}

async function auditCodes(state: Loaded, codes: Float32Array, fixedLayer: FixedLayer): Promise<AuditedBody[]> {
  const n = 3 * state.post.collisionActive.length;
  const out: AuditedBody[] = [];
  for (let k = 0; k < codes.length / state.codeSize; k++) {
    const decoded = await state.decoder.decode(codes.slice(k * state.codeSize, (k + 1) * state.codeSize), state.both);
    const started = performance.now();
    const result = postprocessLayers(decoded.slice(0, n), decoded.slice(n, 2 * n), state.post, { ...ALL_STEPS, stitchHead: false },
      fixedLayer, state.kernels.collisions, null);
    const postprocessMs = performance.now() - started;
    const counts = protrusions(state.post, result.skin, result.wrap);
    out.push({ outsideSkeleton: counts.skeleton, outsideAll: counts.all, deepestOutsideMm: counts.deepestMm, postprocessMs, pushOut: result.pushOut });
  }
  return out;
}

/** The edit's push-out input through the TypeScript oracle and the WebAssembly build, median of
 * `repeats` runs each, and how far their results differ. */
async function racePushOut(state: Loaded, edit: PersonEdit, repeats: number): Promise<PushOutRace> {
  if (state.kernels.name !== 'wasm') throw new Error('the WebAssembly push-out is not loaded');
  const collisions = state.kernels.collisions;
  const reference = await state.decoder.decode(edit.fittedCode, state.both);
  const scan = { scanSkin: edit.scanSkin, reference, wrap: fittedWrap(state.post, reference, edit.scanSkin, edit.steps.pushOut, collisions) };
  const captured: { input: PushOutInput | null } = { input: null };
  editedLayers(scan, await state.decoder.decode(edit.code, state.both), state.post, edit.steps, edit.fixedLayer, {
    ...collisions,
    pushOut: (given) => {
      captured.input = given;
      return collisions.pushOut(given);
    },
  });
  const raced = captured.input;
  if (!raced) throw new Error('no push-out to time (the edit ran without it)');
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
  const typescript = time(() => pushOutReference(raced));
  const wasm = time(() => collisions.pushOut(raced));
  let maxDifferenceM = 0;
  for (let i = 0; i < wasm.result.positions.length; i++) {
    maxDifferenceM = Math.max(maxDifferenceM, Math.abs(wasm.result.positions[i] - typescript.result.positions[i]));
  }
  return { typescriptMs: typescript.ms, wasmMs: wasm.ms, maxDifferenceM, vertices: raced.free.length / 3,
    initialViolations: wasm.result.stats.initialViolations };
}

scope.onmessage = (event: MessageEvent<ScanAuditRequest>) => {
  const request = event.data;
  if (request.type === 'load') {
    loaded = load(request.sex, request.modelsUrl);
    loaded.catch((error: unknown) => post({ type: 'error', requestId: null, message: error instanceof Error ? error.message : String(error) }));
    return;
  }
  const state = loaded;
  queue = queue.then(async () => {
    if (!state) throw new Error('the audit worker has no model');
    const ready = await state;
    if (request.type === 'codes') post({ type: 'bodies', requestId: request.requestId, bodies: await auditCodes(ready, request.codes, request.fixedLayer) });
    else if (request.type === 'person') {
      const counts = protrusions(ready.post, request.skin, request.wrap);
      post({ type: 'bodies', requestId: request.requestId, bodies: [{ outsideSkeleton: counts.skeleton, outsideAll: counts.all,
        deepestOutsideMm: counts.deepestMm, postprocessMs: 0, pushOut: null }] });
    } else if (request.type === 'decode') {
      const rows = await ready.decoder.decode(request.code, ready.both);
      scope.postMessage({ type: 'decoded', requestId: request.requestId, rows } satisfies ScanAuditResponse, [rows.buffer]);
    } else post({ type: 'race', requestId: request.requestId, race: await racePushOut(ready, request.edit, request.repeats) });
  }).catch((error: unknown) => post({ type: 'error', requestId: request.requestId, message: error instanceof Error ? error.message : String(error) }));
};
