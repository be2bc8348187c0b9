/** The wrap side of a soft-tissue edit (Section 5.2 with the skeleton as ground truth): the
 * push-out tests skin vertices against the fixed wrap, but a wrap vertex can still pierce a
 * skin triangle between skin vertices, and wrap vertices outside the skin is what counts. So
 * after it, each active wrap vertex is tested against the skin (winding numbers for the side,
 * the closest point for the distance), and where one lies outside or within the margin, the
 * three vertices of the skin triangle closest to it are moved out along the closest-point
 * direction until it would lie `marginM` beneath (a skin vertex for which that direction
 * points inward, against its own normal, moves along its normal: where the skin folds); a
 * few rounds, since a moved skin tilts (six, and up to sixteen while a wrap vertex is still
 * outside rather than only too close). The wrap never moves. The TypeScript reference of the WebAssembly build (src/wasm/assembly/pushOut.ts,
 * `clearSkinOverWrap`), which the worker runs. */
import { measureClearance, newClearance } from './clearance';
import { checkMovedSkin, validateWrapClearanceInput } from './collisionInput';
import { solidContainment } from './containment';
import type { VertexAdjacency } from './meshTopology';
import type { PushOutSettings } from './pushOut';
import { buildSurfaceGrid, type SurfacePoint } from './surfaceQuery';

export interface WrapClearanceStats {
  /** Wrap vertices outside the skin or within the margin: before, and after the last round. */
  initialViolations: number;
  finalViolations: number;
  /** Of the final violators, the wrap vertices still outside the skin. */
  outside: number;
  rounds: number;
}

export const CLEARANCE_ROUNDS = 6;
/** Rounds allowed while a wrap vertex is still outside the skin (not only within the margin):
 * on 20 soft-tissue-only 2σ samples from the mean female code six rounds left 27 outside in 11
 * bodies, up to twelve 11 in 5 (a one-off). With the fold rule below, twelve rounds left 1
 * outside in 1 of 52 soft-tissue-only bodies (16 at 1σ, 10 at 2σ, each sex) of a bundle with
 * level-1 blendshapes, and 1 in 1 of 52 of the level-2 bundle; without it 85 in 5 and 52 in 8 (a one-off replay
 * of the bodies the app decoded). The bundle trained on the wide population pierces deeper:
 * twelve rounds left 1 and 2 outside in two of the three bodies of postprocess-bundle.test.ts
 * (1σ seed 703, 2σ seed 6), and both were clear at the thirteenth; sixteen leave room. */
export const CLEARANCE_ROUNDS_OUTSIDE = 16;
/** Rings of skin neighbours that follow a moved vertex; ring r moves by the smoothstep taper
 * w(r) = 1 − 3t² + 2t³, t = r / (SPREAD_RINGS + 1), of the seeds' move, so it falls smoothly
 * to 0 (a polynomial, so that the WebAssembly build computes the same bits). */
export const SPREAD_RINGS = 6;

/** w(r) / w(r − 1): the share of ring r − 1's mean move that ring r keeps. */
export function spreadFactor(r: number, rings: number): number {
  const w = (k: number): number => {
    const t = k / (rings + 1);
    return 1 - t * t * (3 - 2 * t);
  };
  return w(r) / w(r - 1);
}

/** Spreads the moves of the vertices with need > 0 over SPREAD_RINGS rings around them: each
 * vertex of ring r moves by spreadFactor(r) times the mean move of its neighbours in ring
 * r − 1, so that the skin moves as a sheet and not as spikes where the wrap is far outside it.
 * `ring` (scratch, n) marks the ring of each vertex (0: seed, −1: none). */
export function spreadMoves(need: Float64Array, move: Float64Array, adjacency: VertexAdjacency, ring: Int32Array): void {
  const n = need.length;
  for (let v = 0; v < n; v++) ring[v] = need[v] > 0 ? 0 : -1;
  for (let r = 1; r <= SPREAD_RINGS; r++) {
    const factor = spreadFactor(r, SPREAD_RINGS);
    for (let v = 0; v < n; v++) {
      if (ring[v] !== -1) continue;
      let count = 0, x = 0, y = 0, z = 0;
      for (let k = adjacency.offsets[v]; k < adjacency.offsets[v + 1]; k++) {
        const u = adjacency.neighbors[k];
        if (ring[u] !== r - 1) continue;
        count++;
        x += move[3 * u]; y += move[3 * u + 1]; z += move[3 * u + 2];
      }
      if (count === 0) continue;
      const f = factor / count;
      move[3 * v] = f * x; move[3 * v + 1] = f * y; move[3 * v + 2] = f * z;
      need[v] = Math.sqrt(move[3 * v] * move[3 * v] + move[3 * v + 1] * move[3 * v + 1] + move[3 * v + 2] * move[3 * v + 2]);
      ring[v] = r;
    }
  }
}

export interface WrapClearanceResult {
  skin: Float32Array;
  stats: WrapClearanceStats;
}

/** Moves `skin` (a copy is returned) so that no active vertex of `wrap` is outside it or
 * within the margin; `faces` is the closed skin's triangulation. Throws a CollisionInputError
 * (collisionInput.ts) for an input it cannot run on, and for a skin moved beyond what its grids
 * handle, at the same round as the WebAssembly build. */
export function clearSkinOverWrap(skin: Float32Array, wrap: Float32Array, faces: Uint32Array, active: Uint8Array,
  adjacency: VertexAdjacency,
  settings: Pick<PushOutSettings, 'marginM' | 'toleranceM' | 'cellSizeM' | 'containmentCellM'>): WrapClearanceResult {
  validateWrapClearanceInput(skin, wrap, faces, active, adjacency, settings);
  const n = skin.length / 3;
  const out = skin.slice();
  const need = new Float64Array(n);
  const move = new Float64Array(3 * n);
  const ring = new Int32Array(n);
  const point: SurfacePoint = { found: false, point: new Float64Array(3), normal: new Float64Array(3), distance: 0 };
  const clearance = newClearance();
  const stats: WrapClearanceStats = { initialViolations: 0, finalViolations: 0, outside: 0, rounds: 0 };
  for (let round = 0; ; round++) {
    if (round > 0) checkMovedSkin(out, faces, settings, round);
    const solid = solidContainment(out, faces, settings.containmentCellM);
    const grid = buildSurfaceGrid(out, faces, settings.cellSizeM, settings.marginM);
    need.fill(0);
    let violators = 0, outside = 0;
    for (let j = 0; j < n; j++) {
      if (!active[j]) continue;
      const c = measureClearance(solid, grid, wrap[3 * j], wrap[3 * j + 1], wrap[3 * j + 2], 1, settings.marginM, point, clearance);
      if (!c.found) continue;
      const depth = c.depth;
      if (depth >= settings.marginM - settings.toleranceM) continue;
      violators++;
      if (depth < 0) outside++;
      // The skin moves outward: against the direction that leads the wrap vertex beneath it.
      const ux = -c.direction[0], uy = -c.direction[1], uz = -c.direction[2];
      const amount = settings.marginM - depth;
      const t = point.triangle ?? -1;
      if (t < 0) continue;
      for (let k = 0; k < 3; k++) {
        const v = faces[3 * t + k];
        if (amount <= need[v]) continue;
        need[v] = amount;
        const nx = grid.normals[3 * v], ny = grid.normals[3 * v + 1], nz = grid.normals[3 * v + 2];
        if (depth < 0 && ux * nx + uy * ny + uz * nz < 0) {
          // A fold: covering this outside wrap vertex along u would move the skin vertex
          // inward, against its own normal, and the next round finds a wrap vertex outside
          // on the other side of the same triangle. It moves out along its normal instead.
          move[3 * v] = amount * nx; move[3 * v + 1] = amount * ny; move[3 * v + 2] = amount * nz;
        } else {
          move[3 * v] = amount * ux; move[3 * v + 1] = amount * uy; move[3 * v + 2] = amount * uz;
        }
      }
    }
    if (round === 0) stats.initialViolations = violators;
    stats.finalViolations = violators;
    stats.outside = outside;
    if (violators === 0 || round === CLEARANCE_ROUNDS_OUTSIDE || (round >= CLEARANCE_ROUNDS && outside === 0)) break;
    stats.rounds = round + 1;
    spreadMoves(need, move, adjacency, ring);
    for (let v = 0; v < n; v++) {
      if (need[v] === 0) continue;
      out[3 * v] += move[3 * v]; out[3 * v + 1] += move[3 * v + 1]; out[3 * v + 2] += move[3 * v + 2];
    }
  }
  return { skin: out, stats };
}
