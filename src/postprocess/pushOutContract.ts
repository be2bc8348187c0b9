/** What the push-out takes and gives, shared by its TypeScript reference (pushOut.ts), its
 * WebAssembly build (src/wasm/pushOutWasm.ts) and the input checks both run first
 * (collisionInput.ts). */
import type { VertexAdjacency } from './meshTopology';

export interface PushOutSettings {
  marginM: number;
  /** Violations shallower than this below the margin are accepted (stops chasing rounding). */
  toleranceM: number;
  collisionWeight: number;
  closeWeight: number;
  maxRounds: number;
  cellSizeM: number;
  cgIterations: number;
  cgTolerance: number;
  /** Cell of the ray grids of the inside test (containment.ts). */
  containmentCellM: number;
}

export const PUSH_OUT_DEFAULTS: PushOutSettings = {
  marginM: 0.0025, toleranceM: 0.0001, collisionWeight: 50, closeWeight: 1, maxRounds: 5,
  cellSizeM: 0.01, cgIterations: 60, cgTolerance: 1e-8, containmentCellM: 0.005,
};

export interface PushOutInput {
  free: Float32Array;
  fixed: Float32Array;
  /** Triangles of the fixed surface (the free layer's neighbourhoods come from `adjacency`). */
  faces: Uint32Array;
  /** The closed surface whose inside is tested (default `faces`): the whole wrap when only
   * part of it (outside E) is the surface to keep the skin above. */
  solidFaces?: Uint32Array;
  adjacency: VertexAdjacency;
  /** +1: free layer beneath the fixed one (wrap under skin); −1: above it. */
  side: 1 | -1;
  /** 1 where a free vertex is tested (default all). The wrap's E rows (head, hands, feet)
   * are the skin plus a template offset, not skeleton, and are left out of the test. */
  active?: Uint8Array;
}

export interface PushOutStats {
  rounds: number;
  initialViolations: number;
  finalViolations: number;
  /** Violators set onto their target after the last round (summed over the passes). */
  projected: number;
  /** Violators that projection left and that were then set under (or over) their partner
   * vertex on the fixed layer, or onto the mean of their clear neighbours, where the winding
   * test accepted it. */
  anchored: number;
  /** Of the final violators, those on the wrong side of the fixed layer (should be 0). */
  outside: number;
  maxCollisionSet: number;
}

export interface PushOutResult {
  positions: Float32Array;
  stats: PushOutStats;
}

