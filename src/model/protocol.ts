/** Messages between the UI thread and the model worker (which owns the ORT sessions, the
 * model's and the scan fit's). Vertex arrays travel as transferred buffers; nothing here
 * touches the DOM. The scan session's own requests (fit, cancel, re-derive the person) travel
 * on a port of their own (src/fit/scanSessionProtocol.ts). */
import type { ModelInfo, Sex } from './bundleTypes';
import type { BodyReadings, LayeredBodyGeometry } from '../geometry/layeredBody';
import type { FixedLayer, PostprocessSteps } from '../postprocess/postprocessLayers';
import type { PushOutStats } from '../postprocess/pushOut';
import type { CodeSampler, EditDirections } from './latentSpace';
import type { WeightSolution } from './weightPath';

export type WorkerRequest =
  /** `threads`: ORT threads asked for (null: the default); one when not cross-origin isolated. */
  | { type: 'load'; sex: Sex; modelsUrl: string; threads: number | null }
  /** `wrapShown`: the wrap is drawn, so its normals belong in the first answer (else they come
   * with the readings). */
  | { type: 'decode'; requestId: number; code: Float32Array; wrapShown: boolean;
    /** While a fitted scan is shown: the decoding becomes the person edited to it, answered as
     * `person` (the layers never leave the worker); null for a body of the model. */
    person: PersonAsk | null }
  /** Embed the high-res bones in the last decoded wrap (abandoned if a decode arrives); with
   * `resolveCollisions`, first push the skin out over that wrap (the skeleton is kept). */
  | { type: 'bones'; requestId: number; resolveCollisions: boolean }
  /** The weight dial: `baseCode`'s body changed by `percent` % of its BMI, soft tissue only
   * (weightPath.ts), measured as the page shows it: the fitted person when `person` (and a fit
   * is held), else the model body after the collision step when `settle`. */
  | { type: 'weight'; requestId: number; baseCode: Float32Array; percent: number; person: WeightPersonAsk | null; settle: boolean }
  /** Opens the scan session: its requests and answers travel on `port`. */
  | { type: 'scanSession'; port: MessagePort };

/** How the weight dial's person is shown: at the base code, and at a code whose soft tissue
 * differs from it (the dial's), which may keep another layer. */
export interface WeightPersonAsk {
  base: PersonAsk;
  edited: PersonAsk;
}

/** 'edited': the delta-edited person; 'scan': the original scan with the inferred wrap. */
export type PersonShown = 'edited' | 'scan';

/** How a decoding becomes the person shown: the post-processing steps, the layer kept, and
 * what is shown. */
export interface PersonAsk {
  steps: PostprocessSteps;
  fixedLayer: FixedLayer;
  show: PersonShown;
  /** Shown in the pose a registered raw scan was found in (skin, wrap and bones posed by the
   * registration's transforms); the rest pose when false, absent, or the scan was registered. */
  posed?: boolean;
}

export type TapeData = LayeredBodyGeometry['tapes'][string];

export interface LoadedModel {
  sex: Sex;
  info: ModelInfo;
  /** Triangles shared by skin and wrap (3F). */
  faces: Uint32Array;
  /** Wrap vertices outside region E: the skeleton layer proper (E follows the skin). */
  skeletonWrapVertices: Uint32Array;
  boneVertexCount: number;
  boneFaces: Uint32Array;
  /** Random bodies with the codes' correlation (built and checked once, in the worker). */
  sampler: CodeSampler | null;
  /** What each measurement slider moves the code along (null: the bundle has none). */
  editDirections: EditDirections | null;
  /** Template bones (3B), shown until the first warp arrives. */
  templateBones: Float32Array;
  measurementNames: string[];
  bytesFetched: number;
  /** ORT threads in use, and why that many. */
  threads: number;
  threadsNote: string;
  loadMs: number;
}

/** The first answer to a decode, what the view draws: both layers, the skin's normals, and the
 * wrap's when the wrap is shown. It is posted before the readings are measured, so the body
 * on screen never waits for them. */
export interface DecodedLayers {
  requestId: number;
  skin: Float32Array;
  wrap: Float32Array;
  skinNormals: Float32Array;
  /** Null when the wrap was hidden at the request: then they come in `MeasuredLayers`. */
  wrapNormals: Float32Array | null;
  inferenceMs: number;
  totalMs: number;
  /** Whether the wrap part ran in the wrap decoder's worker (else both layers ran here). */
  wrapInWorker: boolean;
}

/** The second answer: the readings of that body, and the wrap's normals if they were left out. */
export interface MeasuredLayers {
  requestId: number;
  readings: BodyReadings;
  wrapNormals: Float32Array | null;
}

/** A decoded body: the layered geometry the worker derived from one decoder output. */
export interface DecodedBody extends LayeredBodyGeometry {
  requestId: number;
  inferenceMs: number;
  totalMs: number;
}

/** A decoded body after the collision step (Section 5.2) with the skeleton kept: the skin is
 * pushed 2.5 mm out over the wrap wherever the decoder put it closer or inside. Its
 * `inferenceMs` / `totalMs` are those of the decode it came from. */
export interface SettledBody extends DecodedBody {
  /** Skin vertices the step moved by more than 0.5 mm, and the largest move (mm). */
  skinVerticesMoved: number;
  skinMaxMoveMm: number;
  /** Wrap vertices (outside E) still outside the skin after it (the winding test). */
  wrapOutside: number;
  collisionMs: number;
  backend: 'wasm' | 'typescript';
}

/** A fitted scan's person at one code (Eq. 11), post-processed, with its bones. */
export interface PersonBody extends DecodedBody {
  bones: Float32Array;
  boneNormals: Float32Array;
  /** Per-vertex distance of the shown skin from the original scan, mm (Fig. 11's heatmap). */
  displacementMm: Float32Array;
  /** The original scan's skin, for the overlay. */
  scanSkin: Float32Array;
  pushOut: PushOutStats | null;
  /** Wrap vertices (outside E) within the 2.5 mm margin of the skin before the collision
   * steps, and those left outside the skin after them: from the push-out when the skin was
   * kept, from the wrap-side test of a soft-tissue edit (after the skin's push-out) when the wrap
   * was kept. */
  wrapCollisions: { tooClose: number; outside: number } | null;
  /** All of Section 5 for this edit in the worker: delta edit, symmetrization, smoothing, head
   * stitching, push-out and the bones' RBF re-embedding (ms). */
  postprocessMs: number;
  /** The same by step (delta, symmetrize, smooth, stitchHead, pushOut, boneWarp). */
  postprocessStepsMs: Record<string, number>;
}

export interface WarpedBones {
  requestId: number;
  vertices: Float32Array;
  normals: Float32Array;
  /** 1 for a bone vertex tied to region E (skull, hands, feet), which follows the skin there;
   * the others follow the skeleton part of the wrap alone. */
  inRegionE: Uint8Array;
  /** The body the bones belong to, when the collision step changed the decoded one. */
  settled: SettledBody | null;
  /** Why the collision step failed for this body (the decoded body is shown as it is); null
   * when it ran or was not asked for. */
  collisionFailure: string | null;
  warpMs: number;
}

export type WorkerResponse =
  | { type: 'ready'; model: LoadedModel }
  | { type: 'decoded'; layers: DecodedLayers }
  | { type: 'measured'; body: MeasuredLayers }
  | { type: 'bones'; bones: WarpedBones }
  | { type: 'bonesSkipped'; requestId: number }
  /** The answer to a decode that asked for the person: the person, or null and why not. */
  | { type: 'person'; requestId: number; person: PersonBody | null; failure: string | null }
  | { type: 'weight'; answer: WeightAnswer }
  | { type: 'error'; message: string; file?: string };

/** The weight dial's answer: the code found, or why there is none. */
export type WeightAnswer =
  | { requestId: number; ok: true; solution: WeightSolution; reach: { min: number; max: number }; ms: number; buildMs: number }
  | { requestId: number; ok: false; failure: string };

/** Model worker → collision worker (collision.worker.ts): the body's triangulation once per
 * model, then one job per settled edit. */
export type CollisionRequest =
  | { type: 'topology'; faces: Uint32Array; vertexCount: number; regionE: Uint8Array }
  | { type: 'resolve'; jobId: number; skin: Float32Array; wrap: Float32Array };

export type CollisionResponse =
  | { type: 'resolved'; jobId: number; skin: Float32Array; wrapOutside: number; backend: 'wasm' | 'typescript' }
  | { type: 'failed'; jobId: number; message: string };
