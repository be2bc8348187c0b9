/** Is a point inside the closed skin? An independent check of the collision push-out
 * (Section 5.2): the push-out decides sides from closest points and normals; this counts
 * crossings of axis-parallel rays with the surface, which needs no normals and no search
 * radius, so a protrusion of any depth is seen. The skin is a closed manifold mesh (no
 * boundary edges), so a point is inside when a ray from it crosses the surface an odd number
 * of times; the three axis rays vote, which outweighs a ray that grazes a fold where anny's
 * skin touches itself (groin, under the breasts).
 * Each axis has a 2D grid (the plane across the ray) of the triangles' projected boxes, so a
 * query tests only the triangles of one cell. Query points are nudged by a fixed irrational
 * sub-micrometre offset in the plane, so a ray never runs exactly through an edge or vertex
 * of float32 geometry (the count stays watertight). */

export interface AxisGrid {
  /** The ray's axis (0 x, 1 y, 2 z) and the plane's two axes. */
  axis: number;
  u: number;
  v: number;
  originU: number;
  originV: number;
  cellSize: number;
  dimU: number;
  dimV: number;
  cellStart: Int32Array;
  cellTriangles: Int32Array;
}

export interface SolidContainment {
  positions: Float32Array;
  faces: Uint32Array;
  grids: AxisGrid[];
}

const NUDGE_U = 3.1415926e-7;
const NUDGE_V = 2.7182818e-7;

function axisGrid(positions: Float32Array, faces: Uint32Array, axis: number, cellSize: number): AxisGrid {
  const u = (axis + 1) % 3, v = (axis + 2) % 3;
  let loU = Infinity, loV = Infinity, hiU = -Infinity, hiV = -Infinity;
  for (let i = 0; i < positions.length; i += 3) {
    loU = Math.min(loU, positions[i + u]); hiU = Math.max(hiU, positions[i + u]);
    loV = Math.min(loV, positions[i + v]); hiV = Math.max(hiV, positions[i + v]);
  }
  const dimU = Math.max(1, Math.ceil((hiU - loU) / cellSize) + 1);
  const dimV = Math.max(1, Math.ceil((hiV - loV) / cellSize) + 1);
  const triangleCount = faces.length / 3;
  const range = new Int32Array(4 * triangleCount);
  const cellStart = new Int32Array(dimU * dimV + 1);
  for (let t = 0; t < triangleCount; t++) {
    let minU = Infinity, maxU = -Infinity, minV = Infinity, maxV = -Infinity;
    for (let k = 0; k < 3; k++) {
      const p = 3 * faces[3 * t + k];
      minU = Math.min(minU, positions[p + u]); maxU = Math.max(maxU, positions[p + u]);
      minV = Math.min(minV, positions[p + v]); maxV = Math.max(maxV, positions[p + v]);
    }
    const r = 4 * t;
    range[r] = Math.floor((minU - loU) / cellSize); range[r + 1] = Math.min(dimU - 1, Math.floor((maxU - loU) / cellSize));
    range[r + 2] = Math.floor((minV - loV) / cellSize); range[r + 3] = Math.min(dimV - 1, Math.floor((maxV - loV) / cellSize));
    for (let b = range[r + 2]; b <= range[r + 3]; b++) for (let a = range[r]; a <= range[r + 1]; a++) cellStart[b * dimU + a + 1]++;
  }
  for (let c = 0; c < dimU * dimV; c++) cellStart[c + 1] += cellStart[c];
  const fill = cellStart.slice(0, dimU * dimV);
  const cellTriangles = new Int32Array(cellStart[dimU * dimV]);
  for (let t = 0; t < triangleCount; t++) {
    const r = 4 * t;
    for (let b = range[r + 2]; b <= range[r + 3]; b++) for (let a = range[r]; a <= range[r + 1]; a++) cellTriangles[fill[b * dimU + a]++] = t;
  }
  return { axis, u, v, originU: loU, originV: loV, cellSize, dimU, dimV, cellStart, cellTriangles };
}

/** The three ray grids of a closed triangle mesh; `cellSize` in the mesh's units (meters). */
export function solidContainment(positions: Float32Array, faces: Uint32Array, cellSize = 0.005): SolidContainment {
  return { positions, faces, grids: [0, 1, 2].map((axis) => axisGrid(positions, faces, axis, cellSize)) };
}

/** Winding number of the surface around p, counted along the ray from p in +axis: each
 * crossing adds the sign of the triangle's facing (its projected orientation). */
function winding(solid: SolidContainment, grid: AxisGrid, pu: number, pv: number, pa: number): number {
  const { positions, faces } = solid;
  const a = Math.floor((pu - grid.originU) / grid.cellSize), b = Math.floor((pv - grid.originV) / grid.cellSize);
  if (a < 0 || b < 0 || a >= grid.dimU || b >= grid.dimV) return 0;
  const cell = b * grid.dimU + a;
  const { u, v, axis } = grid;
  let count = 0;
  for (let k = grid.cellStart[cell]; k < grid.cellStart[cell + 1]; k++) {
    const t = grid.cellTriangles[k];
    const i0 = 3 * faces[3 * t], i1 = 3 * faces[3 * t + 1], i2 = 3 * faces[3 * t + 2];
    const u0 = positions[i0 + u] - pu, v0 = positions[i0 + v] - pv;
    const u1 = positions[i1 + u] - pu, v1 = positions[i1 + v] - pv;
    const u2 = positions[i2 + u] - pu, v2 = positions[i2 + v] - pv;
    // Signed areas of the point against each projected edge: inside when all share a sign.
    const w0 = u1 * v2 - u2 * v1, w1 = u2 * v0 - u0 * v2, w2 = u0 * v1 - u1 * v0;
    const facing = w0 > 0 && w1 > 0 && w2 > 0 ? 1 : w0 < 0 && w1 < 0 && w2 < 0 ? -1 : 0;
    if (facing === 0) continue;
    const hit = (w0 * positions[i0 + axis] + w1 * positions[i1 + axis] + w2 * positions[i2 + axis]) / (w0 + w1 + w2);
    if (hit > pa) count += facing;
  }
  return count;
}

/** True when for at least two of the three axis rays from p the surface winds around p
 * (a nonzero winding number, not parity: where the skin overlaps itself, e.g. thighs pressed
 * together, a point inside both parts is still inside). */
export function isInside(solid: SolidContainment, px: number, py: number, pz: number): boolean {
  let votes = 0;
  const [gx, gy, gz] = solid.grids;
  if (winding(solid, gx, py + NUDGE_U, pz + NUDGE_V, px) !== 0) votes++;
  if (winding(solid, gy, pz + NUDGE_U, px + NUDGE_V, py) !== 0) votes++;
  if (votes === 0) return false;
  if (winding(solid, gz, px + NUDGE_U, py + NUDGE_V, pz) !== 0) votes++;
  return votes >= 2;
}

/** Points (flat 3P) that lie outside the solid, optionally only where `mask` is set. */
export function pointsOutside(solid: SolidContainment, points: Float32Array, mask?: Uint8Array): Int32Array {
  const out: number[] = [];
  for (let i = 0; i < points.length / 3; i++) {
    if (mask && !mask[i]) continue;
    if (!isInside(solid, points[3 * i], points[3 * i + 1], points[3 * i + 2])) out.push(i);
  }
  return Int32Array.from(out);
}
