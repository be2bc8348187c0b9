/** Types of bench-fit.mjs for the TypeScript tests that import it. */
export interface SampleBody {
  id: string;
  file: string;
  strata: Record<string, string>;
  python: { fit_skin_mae_mm: number; fit_skeleton_mae_mm: number; steps?: number; stop_reason?: string } | null;
  truthSkin: Float32Array;
  truthWrap: Float32Array;
  truthSkinBase64: string;
  truthWrapBase64: string;
}
export declare const SAMPLE_FORMAT: string;
export declare function sampleDirectory(dir: string, sex: string): string;
export declare function decodeFloat32(base64: string): Float32Array;
export declare function readSampleManifest(dir: string, sex: string): { seed: number | null; sex: string; wrapVerticesOutsideE: Int32Array; bodies: SampleBody[] };
