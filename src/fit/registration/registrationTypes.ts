/** The contract between registering a raw scan (src/fit/registration/registerScan.ts) and the
 * page that asks for it (the scan session in the model worker, the scan panel). A raw scan is a
 * surface or point cloud of its own topology, already placed in the model's frame (metres, z up,
 * +x the body's left, −y the front, feet at z = 0: src/scan/raw/placement.ts). Registration
 * finds the model's shape code, the pose and the placement that explain it, then a free-form
 * deformation and per-vertex detail, and returns a skin in the template's topology and rest pose: the page fits and edits
 * that skin as it does a registered scan. */
import type { JointPose, PoseTransforms, SkinningRig } from '../../geometry/skinning';
import type { ClosestPointKernel } from '../../geometry/closestPoint';
import type { FitModel } from '../fitModel';

/** The scan as placed: kept points in the model's frame and the triangles among them. */
export interface PlacedScan {
  /** 3 per point, metres. */
  points: Float32Array;
  /** 3 per triangle, numbered as `points`; null for a point cloud. */
  faces: Uint32Array | null;
}

/** What registration needs of the model beyond the fit's graphs. */
export interface RegistrationModel {
  fit: FitModel;
  /** The template's triangles (3 per triangle, counter-clockwise outward). */
  faces: Uint32Array;
  rig: SkinningRig;
  /** 1 for each template vertex in region E (head, hands, feet), else 0. */
  regionE: Uint8Array;
}

/** The stages the page names while registration runs. */
export type RegistrationStage = 'indexing' | 'pose-and-shape' | 'detail' | 'distances';

export interface RegistrationProgress {
  stage: RegistrationStage;
  /** 0 to 1 within the stage. */
  fraction: number;
  /** Median distance of the scan's points to the model surface so far, mm (NaN before known). */
  scanToModelMm: number;
}

export interface RegistrationControl {
  isCancelled?: () => boolean;
  onProgress?: (progress: RegistrationProgress) => void;
}

/** Why a scan was refused: not a standing human body, or too little of one. */
export type RegistrationRefusalReason = 'not-a-body' | 'too-partial' | 'cancelled';

/** The figure a refusal rests on, for the page to word in its own language: what was measured,
 * its value and the limit it missed, in `unit`. */
export interface RefusalFigure {
  measure: 'points' | 'height' | 'depth-to-height' | 'width-to-height' | 'median-distance' | 'coverage';
  value: number;
  limit: number;
  unit: 'count' | 'm' | 'ratio' | 'mm' | 'share';
}

export class RegistrationRefused extends Error {
  constructor(readonly reason: RegistrationRefusalReason, message: string, readonly figure?: RefusalFigure) {
    super(message);
    this.name = 'RegistrationRefused';
  }
}

export interface Registration {
  /** The registered skin in the template's topology and the rest pose, metres (3N): the model's
   * posed skin deformed onto the scan, taken back to the rest pose, plus the detail offsets;
   * holes are filled by the model. */
  restSkin: Float32Array;
  /** The same skin in the scan's pose and place (3N). */
  posedSkin: Float32Array;
  /** The fitted model code (before the non-rigid stage and detail). */
  code: Float32Array;
  /** The pose found, and its per-joint transforms (rest → scan), for posing any layer. */
  pose: JointPose;
  transforms: PoseTransforms;
  /** Per scan point its distance to the registered posed surface, mm (the heatmap on the scan). */
  scanToModelMm: Float32Array;
  /** Median and 90th percentile of scanToModelMm. */
  scanToModelMedianMm: number;
  scanToModelP90Mm: number;
  /** Share (0–1) of the template's vertices with a scan point near them (the rest is filled). */
  coverage: number;
  /** Iterations of pairing, pose and shape. */
  iterations: number;
  /** Milliseconds per stage, and in all. */
  stageMs: Record<RegistrationStage, number>;
  ms: number;
}

export type { ClosestPointKernel };
