/** How a point stands against a closed layer, the test of both collision steps (the push-out,
 * pushOut.ts, and the wrap side of a soft-tissue edit, wrapClearance.ts): the side from
 * winding numbers (any depth, no normals), the distance from the closest surface point. The
 * closest point is searched only as far as the margin for a point on the required side (nothing
 * closer means clear, which is all the test decides) and without limit for one on the wrong
 * side. The WebAssembly push-out (src/wasm/assembly/pushOut.ts, `check`) does the same, operation for
 * operation. */
import { isInside, type SolidContainment } from './containment';
import { closestSurfacePoint, type SurfaceGrid, type SurfacePoint } from './surfaceQuery';

export interface Clearance {
  /** False when the point is on the required side and no surface lies within the margin. */
  found: boolean;
  wrongSide: boolean;
  /** Signed distance to the closest point: positive on the required side. */
  depth: number;
  /** Unit direction into the required side: along c − p for a point on the wrong side, along
   * p − c for one too close, the surface pseudonormal where the two coincide. */
  direction: Float64Array;
  /** Scratch of the closest-point search (barycentric weights). */
  weights: Float64Array<ArrayBuffer>;
}

export function newClearance(): Clearance {
  return { found: false, wrongSide: false, depth: 0, direction: new Float64Array(3), weights: new Float64Array(4) };
}

/** Fills `out` (and `point`, the closest point) for (px, py, pz); side +1 = the required side is
 * inside the solid, −1 = outside. */
export function measureClearance(solid: SolidContainment, grid: SurfaceGrid, px: number, py: number, pz: number,
  side: 1 | -1, marginM: number, point: SurfacePoint, out: Clearance): Clearance {
  out.wrongSide = isInside(solid, px, py, pz) !== (side > 0);
  closestSurfacePoint(grid, px, py, pz, marginM, point, out.weights);
  if (!point.found && out.wrongSide) closestSurfacePoint(grid, px, py, pz, Infinity, point, out.weights);
  out.found = point.found;
  if (!out.found) return out;
  out.depth = out.wrongSide ? -point.distance : point.distance;
  const u = out.direction;
  if (point.distance > 1e-9) {
    const s = (out.wrongSide ? 1 : -1) / point.distance;
    u[0] = s * (point.point[0] - px); u[1] = s * (point.point[1] - py); u[2] = s * (point.point[2] - pz);
  } else {
    u[0] = -side * point.normal[0]; u[1] = -side * point.normal[1]; u[2] = -side * point.normal[2];
  }
  return out;
}
