/** A sparse voxel grid over a point set: which voxel each point falls in, each occupied
 * voxel's centroid (a sample of the surface that does not depend on how densely the scanner
 * sampled it), and the connected pieces of occupied voxels (26-neighbours, and for a mesh
 * also across its edges), which is how the body is told from stray points and fragments. */

export interface VoxelGrid {
  size: number;
  /** Voxel of each point listed (−1 for points not listed). */
  voxelOf: Int32Array;
  /** Integer cell coordinates of each voxel, three per voxel. */
  cells: Int32Array;
  /** Centroid of each voxel's points, three per voxel. */
  centroids: Float64Array;
  /** Points in each voxel. */
  counts: Uint32Array;
}

/** 2^17 cells per axis keep a key within 2^51 (an exact double); points farther out than
 * that (far strays) share the last cell and form a piece of their own. */
const CELLS = 131072;
const key = (x: number, y: number, z: number): number => (x * CELLS + y) * CELLS + z;
const cell = (value: number): number => Math.min(CELLS - 2, Math.max(0, value));

/** Cells are counted from the points' lower corner, so keys stay exact integers. */
export function voxelize(points: Float32Array, keep: Uint8Array | null, size: number): VoxelGrid {
  const count = points.length / 3;
  const lo = [Infinity, Infinity, Infinity];
  for (let i = 0; i < count; i++) {
    if (keep && !keep[i]) continue;
    for (let k = 0; k < 3; k++) if (points[3 * i + k] < lo[k]) lo[k] = points[3 * i + k];
  }
  const ids = new Map<number, number>();
  const voxelOf = new Int32Array(count).fill(-1);
  const cells: number[] = [];
  const sums: number[] = [];
  const counts: number[] = [];
  for (let i = 0; i < count; i++) {
    if (keep && !keep[i]) continue;
    const x = cell(Math.floor((points[3 * i] - lo[0]) / size));
    const y = cell(Math.floor((points[3 * i + 1] - lo[1]) / size));
    const z = cell(Math.floor((points[3 * i + 2] - lo[2]) / size));
    const k = key(x, y, z);
    let id = ids.get(k);
    if (id === undefined) {
      id = counts.length;
      ids.set(k, id);
      cells.push(x, y, z);
      sums.push(0, 0, 0);
      counts.push(0);
    }
    voxelOf[i] = id;
    sums[3 * id] += points[3 * i];
    sums[3 * id + 1] += points[3 * i + 1];
    sums[3 * id + 2] += points[3 * i + 2];
    counts[id]++;
  }
  const centroids = Float64Array.from(sums);
  for (let v = 0; v < counts.length; v++) for (let k = 0; k < 3; k++) centroids[3 * v + k] /= counts[v];
  return { size, voxelOf, cells: Int32Array.from(cells), centroids, counts: Uint32Array.from(counts) };
}

class UnionFind {
  private readonly parent: Int32Array;
  constructor(n: number) {
    this.parent = Int32Array.from({ length: n }, (_, i) => i);
  }
  find(a: number): number {
    const parent = this.parent;
    while (parent[a] !== a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  }
  union(a: number, b: number): void {
    const ra = this.find(a), rb = this.find(b);
    if (ra !== rb) this.parent[Math.max(ra, rb)] = Math.min(ra, rb);
  }
}

/** The piece of each voxel, numbered 0, 1, … by decreasing point count. */
export function voxelPieces(grid: VoxelGrid, faces: Uint32Array | null): { pieceOf: Int32Array; pointCounts: number[] } {
  const voxels = grid.counts.length;
  const ids = new Map<number, number>();
  for (let v = 0; v < voxels; v++) ids.set(key(grid.cells[3 * v], grid.cells[3 * v + 1], grid.cells[3 * v + 2]), v);
  const sets = new UnionFind(voxels);
  for (let v = 0; v < voxels; v++) {
    const x = grid.cells[3 * v], y = grid.cells[3 * v + 1], z = grid.cells[3 * v + 2];
    for (let dx = -1; dx <= 1; dx++) for (let dy = -1; dy <= 1; dy++) for (let dz = -1; dz <= 1; dz++) {
      if (dx === 0 && dy === 0 && dz === 0) continue;
      const other = ids.get(key(x + dx, y + dy, z + dz));
      if (other !== undefined) sets.union(v, other);
    }
  }
  if (faces) {
    for (let f = 0; f < faces.length; f += 3) {
      const a = grid.voxelOf[faces[f]], b = grid.voxelOf[faces[f + 1]], c = grid.voxelOf[faces[f + 2]];
      if (a >= 0 && b >= 0) sets.union(a, b);
      if (a >= 0 && c >= 0) sets.union(a, c);
    }
  }
  const rootCounts = new Map<number, number>();
  for (let v = 0; v < voxels; v++) {
    const root = sets.find(v);
    rootCounts.set(root, (rootCounts.get(root) ?? 0) + grid.counts[v]);
  }
  const roots = [...rootCounts.entries()].sort((a, b) => b[1] - a[1]);
  const number = new Map(roots.map(([root], i) => [root, i]));
  const pieceOf = new Int32Array(voxels);
  for (let v = 0; v < voxels; v++) pieceOf[v] = number.get(sets.find(v)) ?? 0;
  return { pieceOf, pointCounts: roots.map(([, n]) => n) };
}
