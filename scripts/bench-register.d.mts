/** Types of bench-register.mjs for the TypeScript tests that import it. */
export interface ScanToFile { rotation: number[]; scale: number; mirrored: boolean; translation: number[] }
export interface PagePlacement { rotation: number[]; scale: number; mirrored: boolean; translation: number[] }
export interface SampleScan {
  id: string;
  file: string;
  expect: 'body' | 'refuse';
  kind?: string | null;
  density?: string;
  toFile?: ScanToFile;
  truthSkin?: Float32Array;
  truthWrap?: Float32Array;
}
export declare const SCAN_SAMPLE_FORMAT: string;
export declare function readScanSample(dir: string, sex: string): { seed: number | null; sex: string; scans: SampleScan[] };
export declare function placementCheck(toFile: ScanToFile, placement: PagePlacement): {
  ok: boolean; scale: number; handedness: 'kept' | 'mirrored'; up_error_deg: number; facing_error_deg: number };
export declare function bestRigid(from: ArrayLike<number>, to: ArrayLike<number>): { rotation: number[]; translation: number[] };
export declare function restSkinDistancesMm(registered: ArrayLike<number>, truth: ArrayLike<number>, aligned?: boolean): Float64Array;
