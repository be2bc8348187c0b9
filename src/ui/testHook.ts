/** A small, read-mostly hook on window for end-to-end tests and the benchmark: reading the
 * vertices shown, the readouts, and timing decodes inside the page (apart from rendering). */
import type { BodyState } from './bodyState';
import type { BodyReadouts } from './readouts';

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
  /** Sets a code through the store and resolves with ms until its geometry is in the buffers. */
  timeDecode(code: number[]): Promise<number>;
  meanCode(): number[];
  /** The circumference whose tape line is drawn, with its hull point count. */
  tape(): { name: string; points: number } | null;
  /** Worker-side times of the last decode: ORT run, and run + normals + measurements. */
  lastDecodeTimings(): { inferenceMs: number; workerMs: number } | null;
  /** Pauses drawing (geometry buffers are still updated) so decodes are timed apart from it. */
  pauseRendering(paused: boolean): void;
  info(): { sex: string; bytesFetched: number; threads: number; firstBodyMs: number | null; decodes: number; framesRendered: number };
}

declare global {
  interface Window {
    __tailorme?: TailorMeTestHook;
  }
}

export function installTestHook(hook: TailorMeTestHook): void {
  window.__tailorme = hook;
}
