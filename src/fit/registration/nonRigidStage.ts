/** The non-rigid stage of registration: per-vertex displacements D of the posed model skin X that
 * take it onto the scan where the model's shape space cannot (bodies outside its training range,
 * detail), by non-rigid ICP with annealed stiffness. On each iteration the deformed skin X + D is
 * paired with the scan (its vertices to the scan, and in the first iterations the scan's points to
 * it too, as settings say; with rejection), and D is moved toward
 *
 *   minimize Σ_v w_v |x_v + d_v − t_v|² + α Σ_edges |d_i − d_j|² + ε Σ_v |d_v|²
 *
 * by a few conjugate-gradient iterations from the last D (detailOffsets.ts solves this system).
 * α falls geometrically from stiff, where the skin moves almost as a whole and slides along the
 * scan coherently, to soft, where it follows the scan's detail; because the pairs are taken
 * again on the deformed skin, a vertex is no longer held where it already lies along the
 * surface, as the model's own closest-point targets hold it. Where the scan has a hole (w = 0)
 * the edge term carries the displacements of the rim smoothly across and ε keeps a part with no
 * targets at the model's shape. */
import { detailOffsets, type EdgeGraph } from './detailOffsets';
import type { VertexTargets } from './pairTargets';
import { vertexNormals } from '../../geometry/normals';

export interface NonRigidSettings {
  iterations: number;
  /** α per unit of target weight at the first and the last iteration (geometric in between). */
  startStiffness: number;
  endStiffness: number;
  /** Largest pair distance at the first and the last iteration (geometric in between), m. */
  startDistanceM: number;
  endDistanceM: number;
  /** Conjugate-gradient iterations per ICP iteration (warm-started). */
  solverIterations: number;
  /** ε per unit of target weight. */
  prior: number;
  /** Largest displacement of a vertex, m. */
  maxOffsetM: number;
  /** From this iteration on, a vertex follows only the part of its pull along its normal. */
  planeFrom: number;
  /** The weight of a held vertex's pairs, as a share of their own (see nonRigidFit's `held`). */
  heldWeight: number;
  /** From this iteration on, only the model's vertices are paired (model → scan). */
  oneWayFrom: number;
}

/** From α = 100 (the skin slides as a sheet) to 1 (it follows the scan's folds) in 12 pairings,
 * 25 warm-started CG iterations each, pairs from 3 cm down to 1.2 cm, only along the normals:
 * on the example body's scans (tests/unit/registration.test.ts) this took the scan to surface
 * median from 3.1 to 1.9 mm (cloud) and 2.5 to 1.9 mm (mesh), and the cloud's rest skin from
 * 35 to 32 mm median; eight pairings kept less of the cloud's gain (33.9 mm), and following
 * the tangential part of the pulls too, or ending stiffer (α = 10), left the mesh's rest skin
 * worse than the model's fit. Pulls along the normals need no scan → model pairs: with them on
 * every pairing the figures were the same within 0.1 mm and the stage took half as long again
 * (2.3 against 1.6 s on the mesh scan), as the model's triangles must be indexed anew each time. */
export const DEFAULT_NON_RIGID: NonRigidSettings = {
  iterations: 12,
  startStiffness: 100,
  endStiffness: 1,
  startDistanceM: 0.03,
  endDistanceM: 0.012,
  solverIterations: 25,
  prior: 1e-3,
  maxOffsetM: 0.08,
  planeFrom: 0,
  heldWeight: 0,
  oneWayFrom: 0,
};

export interface NonRigidResult {
  /** The deformed skin X + D (3 per vertex). */
  skin: Float32Array;
  /** D (3 per vertex). */
  displacements: Float32Array;
  iterations: number;
}

/** Pairs of a skin with the scan within `maxDistanceM`, as per-vertex targets in that skin's frame. */
export type PairSkin = (skin: Float32Array, maxDistanceM: number, bothWays: boolean) => Promise<VertexTargets>;

/** Each target moved to the point of its vertex's normal line nearest to it: the vertex is
 * pulled onto the scan's surface and no longer along it, where closest points on a smooth
 * surface tell little of where a vertex belongs. */
function alongNormals(skin: Float32Array, normals: Float32Array, targets: Float32Array): void {
  for (let v = 0; v < skin.length / 3; v++) {
    const o = 3 * v;
    const along = (targets[o] - skin[o]) * normals[o] + (targets[o + 1] - skin[o + 1]) * normals[o + 1]
      + (targets[o + 2] - skin[o + 2]) * normals[o + 2];
    targets[o] = skin[o] + along * normals[o];
    targets[o + 1] = skin[o + 1] + along * normals[o + 1];
    targets[o + 2] = skin[o + 2] + along * normals[o + 2];
  }
}

export async function nonRigidFit(skin: Float32Array, faces: Uint32Array, graph: EdgeGraph, pair: PairSkin,
  settings: NonRigidSettings = DEFAULT_NON_RIGID, held: Uint8Array | null = null,
  check: () => void = () => undefined, onIteration: (done: number) => void = () => undefined): Promise<NonRigidResult> {
  const n = skin.length;
  let displacements: Float32Array = new Float32Array(n);
  const deformed = skin.slice();
  let iteration = 0;
  for (; iteration < settings.iterations; iteration++) {
    check();
    const fraction = settings.iterations > 1 ? iteration / (settings.iterations - 1) : 1;
    const stiffness = settings.startStiffness * (settings.endStiffness / settings.startStiffness) ** fraction;
    const distance = settings.startDistanceM * (settings.endDistanceM / settings.startDistanceM) ** fraction;
    const { targets, weights } = await pair(deformed, distance, iteration < settings.oneWayFrom);
    if (held) for (let v = 0; v < weights.length; v++) if (held[v]) weights[v] *= settings.heldWeight;
    if (iteration >= settings.planeFrom) alongNormals(deformed, vertexNormals(deformed, faces), targets);
    // The targets are where the deformed skin's vertices should go; the unknown is the
    // displacement from the undeformed skin, so the system is written about X.
    displacements = detailOffsets(skin, graph, targets, weights, {
      smoothness: stiffness, maxOffsetM: settings.maxOffsetM, maxIterations: settings.solverIterations, tolerance: 1e-6,
      prior: settings.prior,
    }, null, displacements).offsets;
    for (let i = 0; i < n; i++) deformed[i] = skin[i] + displacements[i];
    onIteration(iteration + 1);
  }
  return { skin: deformed, displacements, iterations: iteration };
}
