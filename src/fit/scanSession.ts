/** A scan fitted to the loaded model, and the person edited from it: the fit's graphs (skin
 * encoder, start step, fit.onnx) beside the model's own decoder session, the fitted scan, and
 * delta edits of it (Eq. 11) with the post-processing of Section 5 and the bone warp, answered
 * as whole bodies ready to show. It runs in the model worker (src/model/model.worker.ts), which
 * lends it the ORT runtime, the decoder session, the assets and the kernels, so the scan flow
 * sets up none of them a second time; messaging stays with that worker. */
import type * as Ort from 'onnxruntime-web/wasm';
import { AssetError, type VerifiedAssets } from '../model/assets';
import type { BodyAssets } from '../model/bodyAssets';
import type { HeadStitchJson, Sex, TopologyJson } from '../model/bundleTypes';
import { decoderPartFeed } from '../model/decoderParts';
import type { PersonBody, PersonShown } from '../model/protocol';
import { decodeInt32, decodeUint8 } from '../io/base64';
import { embedBones, type WrapResidualWeights } from '../geometry/boneEmbedding';
import { layeredBodyGeometry, type LayerTopology } from '../geometry/layeredBody';
import { vertexNormals } from '../geometry/normals';
import { rbfCoefficients } from '../geometry/rbf';
import { parseHeadStitch, type HeadStitchRegion } from '../postprocess/headStitch';
import { postprocessLayers, type CollisionSteps, type FixedLayer, type PostprocessResult, type PostprocessSteps,
  type PostprocessTopology } from '../postprocess/postprocessLayers';
import { buildPostprocessTopology } from '../postprocess/postprocessTopology';
import type { PushOutStats } from '../postprocess/pushOut';
import type { KernelBackend } from '../wasm/kernelBackend';
import { alignToSkin, rotationDegrees } from '../scan/rigidAlignment';
import { applyDelta, displacementMm, meanDistanceMm } from './deltaEdit';
import { OrtFitModel, startStepCount } from './fitModel';
import { LatentUnits } from './latentUnits';
import { fitScan, type ScanFit } from './scanFit';
import type { FitPlacement, FitSummary } from './scanSessionProtocol';
import { posedPerson, type ScanPose } from './posedPerson';
import { registerScan } from './registration/registerScan';
import { RegistrationRefused, type PlacedScan, type Registration, type RegistrationModel,
  type RegistrationProgress } from './registration/registrationTypes';
import { loadRegistrationModel } from './registrationModel';
import { YieldingFitModel } from './yieldingFitModel';

/** What the model worker lends the scan session: all of it is the model's, set up once. */
export interface ScanRuntime {
  sex: Sex;
  ort: typeof Ort;
  /** The model's decoder.onnx session. */
  decoder: Ort.InferenceSession;
  verified: VerifiedAssets;
  assets: BodyAssets;
  kernels: KernelBackend;
  /** The bones' wrap residual weights (boneEmbedding.ts), null in bundles without the template wrap. */
  boneResidual: WrapResidualWeights | null;
}

export interface FittedScan {
  scanSkin: Float32Array;
  /** g(z̃), skin then wrap rows. */
  reference: Float32Array;
  /** The wrap inferred for the scan, pushed under the scan's skin: the base of wrap edits. */
  wrap: Float32Array;
  /** scanSkin − the skin rows of reference, made at its first use. */
  skinDetail?: Float32Array;
}

/** The post-processing topology of a model (adjacency, regions, head stitch; once per model). */
export async function loadPostprocessTopology(verified: VerifiedAssets, assets: BodyAssets, sex: Sex): Promise<PostprocessTopology> {
  const file = (key: string, fallback: string): string => `${sex}/${assets.info.files[key] ?? fallback}`;
  const [topology, headStitchJson] = await Promise.all([verified.json<TopologyJson>(file('topology', 'topology.json')),
    verified.json<HeadStitchJson>(file('head_stitch', 'head_stitch.json'))]);
  const n = assets.info.vertex_count;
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
  return buildPostprocessTopology(assets.faces, n, decodeUint8(topology.e_mask_u8_base64), decodeInt32(topology.mirror_pairs_i32_base64), headRegion);
}

/** The wrap inferred from a fit's decoding `decoded` (g(z̃)), pushed 2.5 mm under the scan
 * (the scan is ground truth) when `pushOut`. */
export function fittedWrap(post: PostprocessTopology, decoded: Float32Array, scanSkin: Float32Array, pushOut: boolean,
  collisions: CollisionSteps): Float32Array {
  const vertexCount = post.collisionActive.length;
  const n = 3 * vertexCount;
  const wrap0 = decoded.slice(n, 2 * n);
  // In E (head, hands, feet) the decoded wrap is the decoded skin plus the template offset:
  // put it at that offset under the scan's own skin, not under the model's.
  for (let v = 0; v < vertexCount; v++) {
    if (post.collisionActive[v]) continue;
    for (let a = 0; a < 3; a++) wrap0[3 * v + a] += scanSkin[3 * v + a] - decoded[3 * v + a];
  }
  return pushOut ? collisions.pushOut({ free: wrap0, fixed: scanSkin, faces: post.faces, adjacency: post.adjacency, side: 1,
    active: post.collisionActive }).positions : wrap0;
}

/** Eq. (11), X' = X + g(z) − g(z̃) for the skin (X = the scan) and the wrap (X = its fitted
 * wrap), then the post-processing steps. `decoded`: g(z), skin then wrap rows. */
export function editedLayers(scan: FittedScan, decoded: Float32Array, post: PostprocessTopology, steps: PostprocessSteps,
  fixedLayer: FixedLayer, collisions: CollisionSteps): { result: PostprocessResult; deltaMs: number } {
  const n = 3 * post.collisionActive.length;
  const started = performance.now();
  const skin = applyDelta(scan.scanSkin, decoded.subarray(0, n), scan.reference.subarray(0, n));
  const wrap = applyDelta(scan.wrap, decoded.subarray(n, 2 * n), scan.reference.subarray(n, 2 * n));
  const deltaMs = performance.now() - started;
  return { result: postprocessLayers(skin, wrap, post, steps, fixedLayer, collisions, scan.scanSkin), deltaMs };
}

/** How a fit or registration reports and is stopped. */
export interface SessionFitControl {
  onProgress: (step: number, maxSteps: number, lossMm: number) => void;
  isCancelled: () => boolean;
}

export interface SessionRegistrationControl extends SessionFitControl {
  onRegistrationProgress: (progress: RegistrationProgress) => void;
}

export class ScanSession {
  private fitted: FittedScan | null = null;
  /** The pose the fitted scan was found in, when it was a registered raw scan. */
  private pose: ScanPose | null = null;
  /** What registration needs of this model (rig, region E), gathered at the first raw scan. */
  private registrationModel: Promise<RegistrationModel> | null = null;

  private constructor(private readonly runtime: ScanRuntime, private readonly model: OrtFitModel,
    private readonly sessions: Ort.InferenceSession[], readonly post: PostprocessTopology, readonly layer: LayerTopology,
    readonly meanSkin: Float32Array) {}

  /** The fit's graphs of the runtime's model (the start step is optional: a bundle without it
   * starts the fit from the encoder's code), and the post-processing topology. */
  static async create(runtime: ScanRuntime): Promise<ScanSession> {
    const { ort, verified, assets, sex } = runtime;
    const file = (key: string, fallback: string): string => `${sex}/${assets.info.files[key] ?? fallback}`;
    const startSteps = startStepCount(assets.info, `${sex}/model.json`);
    const [fitBytes, encoderBytes, startStepBytes, post] = await Promise.all([
      verified.bytes(file('fit', 'fit.onnx')), verified.bytes(file('skin_encoder', 'skin_encoder.onnx')),
      startSteps > 0 ? verified.bytes(file('start_step', 'start_step.onnx')) : Promise.resolve(null),
      loadPostprocessTopology(verified, assets, sex),
    ]);
    const options: Ort.InferenceSession.SessionOptions = { executionProviders: ['wasm'], graphOptimizationLevel: 'all', logSeverityLevel: 3 };
    const [encoder, fit, startStep] = await Promise.all([
      ort.InferenceSession.create(new Uint8Array(encoderBytes), options),
      ort.InferenceSession.create(new Uint8Array(fitBytes), options),
      startStepBytes ? ort.InferenceSession.create(new Uint8Array(startStepBytes), options) : Promise.resolve(null),
    ]);
    const n = assets.info.vertex_count;
    const model = new OrtFitModel(ort.Tensor, {
      encoder, fit, decoder: runtime.decoder, decoderPart: decoderPartFeed(assets.info.decoder, 'both', `${sex}/model.json`),
      startStep: startStep ? { session: startStep, steps: startSteps } : undefined,
    }, n, assets.info.mean_code.length, LatentUnits.fromLatents(assets.info.latents));
    const meanSkin = (await model.decode(Float32Array.from(assets.info.mean_code))).slice(0, 3 * n);
    const own = [encoder, fit, ...(startStep ? [startStep] : [])];
    return new ScanSession(runtime, model, own, post, { vertexCount: n, faces: assets.faces }, meanSkin);
  }

  /** Releases the fit's own sessions (the decoder is the model's). */
  async release(): Promise<void> {
    this.fitted = null;
    await Promise.all(this.sessions.map((session) => session.release()));
  }

  get sex(): Sex {
    return this.runtime.sex;
  }

  get hasFit(): boolean {
    return this.fitted !== null;
  }

  /** X − g(z̃) of the skin (Eq. 11): what a decoding gains to become the person (null without
   * a fit). One array per fit, so its identity tells two fits apart. */
  get skinDetail(): Float32Array | null {
    const scan = this.fitted;
    if (!scan) return null;
    scan.skinDetail ??= scan.scanSkin.map((value, i) => value - scan.reference[i]);
    return scan.skinDetail;
  }

  /** Fits `givenSkin` (aligned to the mean skin) and keeps the fitted scan; answers with the
   * fit's summary and the person at the fitted code. */
  async fit(requestId: number, givenSkin: Float32Array, steps: PostprocessSteps, control: SessionFitControl):
    Promise<{ fit: FitSummary; person: PersonBody }> {
    const fit = await fitScan(this.model, givenSkin, {
      onProgress: (p) => control.onProgress(p.step, p.maxSteps, 1000 * p.loss),
      isCancelled: control.isCancelled,
    });
    return this.keepFit(fit, steps, requestId, null);
  }

  /** Registers a raw scan placed in the model's frame (registerScan), then fits its registered
   * rest skin as a registered scan is fitted: aligned to the mean skin, then `fit` with its
   * re-placement rounds (fitted where the registration left it, without them, the person shown
   * never settled: the page's wait for an idle body never ended). Nothing is
   * kept unless both finish: a refusal, a failure or a cancel (RegistrationRefused 'cancelled')
   * leaves the fitted scan before it in place. */
  async register(requestId: number, scan: PlacedScan, steps: PostprocessSteps, control: SessionRegistrationControl):
    Promise<{ registration: Registration; fit: FitSummary; person: PersonBody }> {
    const { verified, assets, sex, kernels } = this.runtime;
    // Graph runs that let a cancel in: registration and its fit are long chains of them.
    const yielding = new YieldingFitModel(this.model);
    const pending = this.registrationModel ??= loadRegistrationModel(yielding, verified, assets, sex);
    pending.catch(() => {
      if (this.registrationModel === pending) this.registrationModel = null;
    });
    const model = await pending;
    const cancelled = (): never => { throw new RegistrationRefused('cancelled', 'the registration was cancelled'); };
    if (control.isCancelled()) cancelled();
    const registration = await registerScan(model, scan, kernels.closestPoints, {
      isCancelled: control.isCancelled, onProgress: control.onRegistrationProgress,
    });
    if (control.isCancelled()) cancelled();
    const { aligned } = alignToSkin(registration.restSkin, this.meanSkin);
    const fit = await fitScan(yielding, aligned, {
      onProgress: (p) => control.onProgress(p.step, p.maxSteps, 1000 * p.loss),
      isCancelled: control.isCancelled,
    });
    if (control.isCancelled() || fit.stopReason === 'cancelled') cancelled();
    return { registration, ...this.keepFit(fit, steps, requestId, { rig: model.rig, transforms: registration.transforms }) };
  }

  /** Keeps `fit` as the scan edited from now on (with the pose it was found in, for a raw scan). */
  private keepFit(fit: ScanFit, steps: PostprocessSteps, requestId: number, pose: ScanPose | null):
    { fit: FitSummary; person: PersonBody } {
    // The scan as fitted: moved by the fit onto the fitted skin, in the frame the model decodes
    // in, which every delta edit and distance below needs.
    const scanSkin = fit.scanSkin;
    const n = 3 * this.layer.vertexCount;
    const wrap = fittedWrap(this.post, fit.decoded, scanSkin, steps.pushOut, this.runtime.kernels.collisions);
    this.fitted = { scanSkin, reference: fit.decoded, wrap };
    this.pose = pose;
    const person = this.person(fit.decoded, steps, 'skin', 'edited', requestId);
    const fittedSkinToScanMm = meanDistanceMm(fit.decoded.subarray(0, n), scanSkin);
    const t = fit.placement.translation;
    const placement: FitPlacement = { rounds: fit.placementRounds, turnedDegrees: rotationDegrees(fit.placement.rotation),
      translationMm: [1000 * t[0], 1000 * t[1], 1000 * t[2]], rotation: Array.from(fit.placement.rotation) };
    return { person, fit: { code: fit.code, encoderMaeMm: fit.encoderMaeMm, startMaeMm: fit.startMaeMm, maeMm: fit.maeMm, fittedSkinToScanMm,
      steps: fit.steps, stepHalvings: fit.stepHalvings, stopReason: fit.stopReason, fitMs: fit.ms, placement } };
  }

  /** The skin of the person edited to `decoded` (skin then wrap rows) and post-processed as
   * shown, without the bones and measurements (the weight dial measures it). */
  personSkin(decoded: Float32Array, steps: PostprocessSteps, fixedLayer: FixedLayer): Float32Array {
    const scan = this.fitted;
    if (!scan) throw new Error('no fitted scan to edit');
    return editedLayers(scan, decoded, this.post, steps, fixedLayer, this.runtime.kernels.collisions).result.skin;
  }

  /** Whether the fitted scan was a registered raw scan, with a pose to show it in. */
  get hasPose(): boolean {
    return this.pose !== null;
  }

  /** The person edited to the code whose decoding is `decoded` (skin then wrap rows), or the
   * original scan with its inferred wrap (`show` 'scan'); in the raw scan's pose when `posed`
   * (and the fitted scan was registered), else in the rest pose. */
  person(decoded: Float32Array, steps: PostprocessSteps, fixedLayer: FixedLayer, show: PersonShown, requestId: number, posed = false): PersonBody {
    const body = this.restPerson(decoded, steps, fixedLayer, show, requestId);
    return posed && this.pose ? posedPerson(body, this.pose, this.layer.faces, this.runtime.assets.boneFaces) : body;
  }

  private restPerson(decoded: Float32Array, steps: PostprocessSteps, fixedLayer: FixedLayer, show: PersonShown, requestId: number): PersonBody {
    const scan = this.fitted;
    if (!scan) throw new Error('no fitted scan to edit');
    const started = performance.now();
    if (show === 'scan') return this.personBody(scan, scan.scanSkin, scan.wrap, requestId, { pushOut: null, wrapCollisions: null, ms: 0, stepsMs: {} });
    const { result, deltaMs } = editedLayers(scan, decoded, this.post, steps, fixedLayer, this.runtime.kernels.collisions);
    const wrapSide = result.clearance ?? result.pushOut;
    const wrapCollisions = wrapSide ? { tooClose: wrapSide.initialViolations, outside: wrapSide.outside } : null;
    return this.personBody(scan, result.skin, result.wrap, requestId, { pushOut: result.pushOut, wrapCollisions,
      ms: performance.now() - started, stepsMs: { delta: deltaMs, ...result.ms } });
  }

  /** Skin and wrap to a whole body: normals, measurements, tapes, bones warped into the wrap. */
  private personBody(scan: FittedScan, skin: Float32Array, wrap: Float32Array, requestId: number,
    postprocess: { pushOut: PushOutStats | null; wrapCollisions: PersonBody['wrapCollisions']; ms: number;
      stepsMs: Record<string, number> }): PersonBody {
    const { assets, kernels, boneResidual } = this.runtime;
    const n = 3 * this.layer.vertexCount;
    const rows = new Float32Array(2 * n);
    rows.set(skin, 0);
    rows.set(wrap, n);
    const started = performance.now();
    const body = layeredBodyGeometry(rows, this.layer, assets.measurements);
    const warpStarted = performance.now();
    // Section 5.3, the last post-processing step: the high-res bones re-embedded in the wrap.
    // The warp, then its residual at the wrap: the person's own head, hands and feet (E) hold
    // the bones there, not the warp's extrapolation from outside E (boneEmbedding.ts).
    const coefficients = rbfCoefficients(assets.rbf, body.wrap);
    const bones = embedBones(assets.rbf, coefficients, body.wrap, assets.boneVertices, boneResidual, undefined, kernels.pointWarp);
    const boneWarpMs = performance.now() - warpStarted;
    const boneNormals = vertexNormals(bones, assets.boneFaces);
    return { requestId, ...body, bones, boneNormals, displacementMm: displacementMm(body.skin, scan.scanSkin),
      scanSkin: scan.scanSkin.slice(), pushOut: postprocess.pushOut, wrapCollisions: postprocess.wrapCollisions,
      postprocessMs: postprocess.ms + boneWarpMs, postprocessStepsMs: { ...postprocess.stepsMs, boneWarp: boneWarpMs },
      inferenceMs: 0, totalMs: postprocess.ms + performance.now() - started };
  }
}

/** The buffers of a person body, to transfer. */
export const personTransferables = (person: PersonBody): Transferable[] => [person.skin.buffer, person.wrap.buffer,
  person.skinNormals.buffer, person.wrapNormals.buffer, person.bones.buffer, person.boneNormals.buffer, person.displacementMm.buffer,
  person.scanSkin.buffer, ...Object.values(person.tapes).map((t) => t.hull.buffer)];
