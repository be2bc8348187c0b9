/** The post-processing of Section 5 in the paper's order, each step switchable: face
 * symmetrization, one smoothing step on the skin, head stitching (only when editing a scan),
 * and the collision push-out (for a soft-tissue edit, with the wrap's own vertices tested
 * against the moved skin after it). The high-res bones are re-embedded afterwards by the model
 * worker's RBF warp of the wrap this returns. */
import { symmetrizePairs } from './faceSymmetry';
import { stitchHead, type HeadStitchRegion } from './headStitch';
import type { VertexAdjacency } from './meshTopology';
import type { PushOutInput, PushOutResult, PushOutStats } from './pushOut';
import { PUSH_OUT_DEFAULTS, pushOutReference } from './pushOut';
import { laplacianSmoothingStep } from './smoothing';
import { clearSkinOverWrap, type WrapClearanceResult, type WrapClearanceStats } from './wrapClearance';

export interface PostprocessSteps {
  symmetrize: boolean;
  smooth: boolean;
  stitchHead: boolean;
  pushOut: boolean;
}

export const ALL_STEPS: PostprocessSteps = { symmetrize: true, smooth: true, stitchHead: true, pushOut: true };

/** What the collision step needs: the triangulation and region E only. */
export interface CollisionTopology {
  faces: Uint32Array;
  adjacency: VertexAdjacency;
  /** Vertices tested for collisions: outside E (in E the wrap is the skin plus an offset). */
  collisionActive: Uint8Array;
  /** The wrap's triangles without an E vertex: the surface the skin is kept above. */
  wrapSurfaceFaces: Uint32Array;
}

export interface PostprocessTopology extends CollisionTopology {
  /** Mirror pairs inside the head (flat P×2). */
  facePairs: Int32Array;
  head: Uint8Array;
  headRegion: HeadStitchRegion;
}

/** Triangles with no vertex in `mask` (flat 3F). */
export function facesOutside(faces: Uint32Array, mask: Uint8Array): Uint32Array {
  const kept: number[] = [];
  for (let f = 0; f < faces.length; f += 3) {
    if (!mask[faces[f]] && !mask[faces[f + 1]] && !mask[faces[f + 2]]) kept.push(faces[f], faces[f + 1], faces[f + 2]);
  }
  return Uint32Array.from(kept);
}

/** The two collision steps: the push-out, and the wrap-side test after it on a soft-tissue edit.
 * In TypeScript (`REFERENCE_COLLISIONS`, the oracle) or WebAssembly (src/wasm/pushOutWasm.ts,
 * which the worker runs). */
export interface CollisionSteps {
  pushOut(input: PushOutInput): PushOutResult;
  /** `faces`: the closed skin's triangulation. */
  clearSkinOverWrap(skin: Float32Array, wrap: Float32Array, faces: Uint32Array, active: Uint8Array,
    adjacency: VertexAdjacency): WrapClearanceResult;
}

export const REFERENCE_COLLISIONS: CollisionSteps = {
  pushOut: (input) => pushOutReference(input),
  clearSkinOverWrap: (skin, wrap, faces, active, adjacency) => clearSkinOverWrap(skin, wrap, faces, active, adjacency, PUSH_OUT_DEFAULTS),
};

/** Which layer is ground truth and stays: the skin of a fitted scan, or the skeleton wrap
 * when only soft tissue was edited. */
export type FixedLayer = 'skin' | 'wrap';

export interface PostprocessResult {
  skin: Float32Array;
  wrap: Float32Array;
  pushOut: PushOutStats | null;
  /** Soft-tissue edits: the wrap-side test after the push-out (null when the skin was fixed). */
  clearance: WrapClearanceStats | null;
  ms: Record<keyof PostprocessSteps, number>;
}

/** The collision step alone (Section 5.2): the free layer pushed to the margin on its side of
 * the fixed one; when the wrap is fixed, the wrap's own vertices are then tested against the
 * moved skin. The model view runs only this on a decoded body (skeleton fixed); the scan flow
 * runs it last in `postprocessLayers`. */
export function resolveCollisions(skin: Float32Array, wrap: Float32Array, topology: CollisionTopology, fixedLayer: FixedLayer,
  collisions: CollisionSteps): Omit<PostprocessResult, 'ms'> {
  if (fixedLayer === 'skin') {
    const result = collisions.pushOut({ free: wrap, fixed: skin, faces: topology.faces, adjacency: topology.adjacency, side: 1,
      active: topology.collisionActive });
    return { skin, wrap: result.positions, pushOut: result.stats, clearance: null };
  }
  const result = collisions.pushOut({ free: skin, fixed: wrap, faces: topology.wrapSurfaceFaces, solidFaces: topology.faces,
    adjacency: topology.adjacency, side: -1, active: topology.collisionActive });
  // The push-out tested skin vertices; the wrap's own vertices are tested here.
  const cleared = collisions.clearSkinOverWrap(result.positions, wrap, topology.faces, topology.collisionActive, topology.adjacency);
  return { skin: cleared.skin, wrap, pushOut: result.stats, clearance: cleared.stats };
}

export function postprocessLayers(skin: Float32Array, wrap: Float32Array, topology: PostprocessTopology,
  steps: PostprocessSteps, fixedLayer: FixedLayer, collisions: CollisionSteps,
  scanSkin: Float32Array | null = null): PostprocessResult {
  const ms = { symmetrize: 0, smooth: 0, stitchHead: 0, pushOut: 0 };
  let t = performance.now();
  let s = skin;
  let w = wrap;
  const lap = (key: keyof PostprocessSteps): void => {
    const now = performance.now();
    ms[key] = now - t;
    t = now;
  };
  if (steps.symmetrize) s = symmetrizePairs(s, topology.facePairs);
  lap('symmetrize');
  if (steps.smooth) s = laplacianSmoothingStep(s, topology.adjacency);
  lap('smooth');
  if (steps.stitchHead && scanSkin) s = stitchHead(s, scanSkin, topology.adjacency, topology.headRegion);
  // The wrap's E rows (head, hands, feet) are the skin plus the template offset, not
  // skeleton: they follow what symmetrization, smoothing and stitching did to the skin.
  if (s !== skin) {
    w = w.slice();
    for (let v = 0; v < topology.collisionActive.length; v++) {
      if (topology.collisionActive[v]) continue;
      for (let a = 0; a < 3; a++) w[3 * v + a] += s[3 * v + a] - skin[3 * v + a];
    }
  }
  lap('stitchHead');
  let stats: PushOutStats | null = null;
  let clearance: WrapClearanceStats | null = null;
  if (steps.pushOut) {
    const resolved = resolveCollisions(s, w, topology, fixedLayer, collisions);
    s = resolved.skin;
    w = resolved.wrap;
    stats = resolved.pushOut;
    clearance = resolved.clearance;
  }
  lap('pushOut');
  return { skin: s, wrap: w, pushOut: stats, clearance, ms };
}
