/** A small, read-mostly hook on window for end-to-end tests and the benchmark: reading the
 * vertices shown, the readouts, and timing decodes inside the page (apart from rendering). */
import type { AuditedBody, PushOutRace } from '../fit/scanAuditProtocol';
import type { FitSummary } from '../fit/scanSessionProtocol';
import type { LatentGroup } from '../model/latentSpace';
import type { FixedLayer } from '../postprocess/postprocessLayers';
import type { BodyState } from './bodyState';
import type { BodyReadouts } from './readouts';
import type { ResultsTestHook } from './study/resultsTestHook';
import type { WeightDialOutcome } from './weightDial';

export interface TailorMeTestHook {
  /** Resolves when a body decoded from the current state is shown. */
  whenIdle(): Promise<void>;
  /** Resolves when the bones were warped for the body shown. */
  whenBonesReady(): Promise<void>;
  state(): BodyState;
  readouts(): BodyReadouts | null;
  skinVertices(): number[];
  wrapVertices(): number[];
  /** The wrap outside region E (xyz per vertex), the part that is skeleton only. */
  skeletonWrapVertices(): number[];
  boneVertices(): number[];
  /** Per bone vertex, 1 where it is tied to region E (skull, hands, feet) and follows the skin
   * there (model bodies; empty until their first bone warp). */
  boneRegionE(): number[];
  /** The model view's last collision step (null: off, or nothing to move on the body shown). */
  lastCollisionStep(): { skinVerticesMoved: number; skinMaxMoveMm: number; wrapOutside: number; ms: number; backend: string } | null;
  /** Sets a code through the store and resolves with ms until its layers are in the buffers
   * ('drawn', the default), or until its readouts are shown as well ('readouts'). Rejects a
   * code equal to the current state (the store ignores it, so nothing would be decoded). */
  timeDecode(code: number[], until?: 'drawn' | 'readouts'): Promise<number>;
  meanCode(): number[];
  /** The weight dial (src/ui/weightDial.ts) set to `percent`; resolves with its outcome and the
   * ms from the call until the new body's layers are in the buffers (0 when the code did not
   * change, as at 0 %). `rebase` first makes the current body the dial's 0 %. */
  weight(percent: number, rebase?: boolean): Promise<{ outcome: WeightDialOutcome; drawnMs: number }>;
  /** The circumference whose tape line is drawn, with its hull point count. */
  tape(): { name: string; points: number } | null;
  /** Worker-side times of the last layers drawn: both decoder parts (skin here, wrap in its
   * worker, at once), and that plus the normals, until the layers were posted. */
  lastDecodeTimings(): { inferenceMs: number; workerMs: number; wrapInWorker: boolean } | null;
  /** Pauses drawing (geometry buffers are still updated) so decodes are timed apart from it. */
  pauseRendering(paused: boolean): void;
  info(): { sex: string; bytesFetched: number; threads: number; threadsNote: string; firstBodyMs: number | null; decodes: number; framesRendered: number };
  /** The Fit-a-scan panel, for the benchmark and end-to-end tests. */
  scan: ScanTestHook;
  /** The study results view and the life-size calibration. */
  results: ResultsTestHook;
}

/** What one fit took, from the panel's own flow ("Try an example", or a file chosen). */
export interface ScanFitReport {
  file: string;
  /** File bytes in hand → parsed, validated, in meters and aligned (scan worker). */
  importMs: number;
  /** Skin encoder + start steps + Adam steps + final decode (the model worker's scan session). */
  fit: FitSummary;
  /** File bytes in hand → the fitted person shown (includes its post-processing). */
  toPersonMs: number;
}

/** What one raw scan came to through the panel (`registerFile`): the person shown, or the refusal. */
export type RawScanRegisterReport =
  | {
    refused: false;
    /** File bytes in hand → the registered person shown, ms. */
    msToShown: number;
    /** Scan worker: reading, placing; model worker: registration's stages, then the fit of its skin. */
    stageMs: { reading: number; placing: number; indexing: number; poseAndShape: number; detail: number; distances: number; fitting: number };
    placement: RawScanPlacementReport;
    /** The registered skin, template topology, rest pose, metres (3N). */
    registeredRestSkin: number[];
    scanToModelMm: { median: number; p90: number };
    coverage: number;
    /** Skin MAE of the fit of the registered skin (Eq. 10), mm. */
    fitMaeMm: number;
    /** Points of the scan as placed (floor and strays removed). */
    scanPointCount: number;
  }
  | {
    refused: true; stage: 'reading' | 'placing' | 'registering'; reason: string; message: string;
    /** How the scan had been placed, when registration refused it. */
    placement?: RawScanPlacementReport;
  };

export interface RawScanPlacementReport {
  /** 3×3 row-major. */
  rotation: number[]; scale: number; mirrored: boolean; translation: number[];
  unit: string; up: string; facing: string; confident: boolean;
}

export interface ScanTestHook {
  /** Fits example `file` (public/examples) through the panel; rejects with the panel's message. */
  fitExample(file: string): Promise<ScanFitReport>;
  /** Fits the scan file `name` of `bytes` through the panel, as a file chosen or dropped there;
   * rejects with the panel's message. */
  fitFile(name: string, bytes: ArrayBuffer): Promise<ScanFitReport>;
  /** Registers the raw scan file `name` of `bytes` through the panel, as a file chosen or dropped
   * there, with the automatic placement; resolves when the registered person is shown, or with
   * the refusal. Rejects when the file was a registered scan (fitted as one) or the panel was busy. */
  registerFile(name: string, bytes: ArrayBuffer): Promise<RawScanRegisterReport>;
  /** The last fit's skeleton error against a body whose skeleton is known (src/fit/skeletonError.ts):
   * the fitted code decoded again in the bench's audit worker, against `truthWrap`, the body moved
   * onto the scan as fitted by its `truthSkin`; mm. Rejects when nothing was fitted. */
  skeletonErrorMm(truthSkin: Float32Array, truthWrap: Float32Array, vertices: Int32Array): Promise<number>;
  /** Post-processing of the person shown last: total and by step (worker ms). */
  lastPerson(): { postprocessMs: number; postprocessStepsMs: Record<string, number> } | null;
  /** Random codes of the current sex, seeded, as the Random button draws them: the latents of
   * `group` from N(mean, (spread σ)² R) with R the codes' correlation, the others those of
   * `base` (default: the mean code). */
  randomCodes(count: number, spread: number, seed: number, group?: LatentGroup, base?: number[]): number[][];
  /** Protrusions after post-processing (the bench's audit worker, src/fit/scanAudit.worker.ts): of model bodies of
   * `codes`, or of the last person when null; `racePushOut` > 0 also times the push-out. */
  audit(codes: number[][] | null, fixedLayer: FixedLayer, racePushOut?: number): Promise<{ bodies: AuditedBody[]; race: PushOutRace | null }>;
}

declare global {
  interface Window {
    __tailorme?: TailorMeTestHook;
  }
}

export function installTestHook(hook: TailorMeTestHook): void {
  window.__tailorme = hook;
}
