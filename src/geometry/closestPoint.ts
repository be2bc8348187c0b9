/** Closest points on a raw scan or a mesh: a static bounding-box tree over a point set or over the
 * triangles of a mesh, and its queries (the nearest item to each query point, within an optional
 * largest distance). The TypeScript reference and test oracle of src/wasm/assembly/closestPoint.ts,
 * which does the same operations in the same order, so both give the same items and the same
 * distances to the last bit.
 *
 * One tree for both kinds. Each node splits its items at the median of their keys (a point, or a
 * triangle's centroid) along the longest axis of the keys' box, so for points the tree is a
 * balanced k-d tree; unlike a plain k-d tree every node also keeps the tight box of its items
 * (for triangles, of their corners, so a triangle that straddles the split is still bounded).
 * The tight boxes bound a node's items more closely than its split planes do where a scan has
 * holes or gaps (between the legs, under the arms), so more nodes are skipped, and they are what
 * a triangle tree needs anyway, so one build and one traversal serve both. Median splits bound
 * the depth by ⌈log2(n / ⌊(leaf + 1) / 2⌋)⌉ (21 at 4M items), build in O(n log n) (expected:
 * an in-place quickselect with a median-of-three pivot) with an explicit stack, no recursion,
 * and keep the node count known in advance, so every array is allocated once.
 *
 * Ties: of items at the same distance the lowest index wins (a duplicated scan vertex, a query
 * nearest to a corner that several triangles share), and a node is skipped only when its box is
 * strictly farther than the best so far, so the answer is brute force's and does not depend on
 * the tree. All arithmetic is float64 over the float32 coordinates. A triangle index keeps the
 * caller's vertex and face arrays (a point index its own copy, in leaf order): they must not
 * change while the index is in use. */
import { checkIndexedMesh, checkIndexedPoints, checkQueries, ClosestPointInputError } from './closestPointInput';

/** Items per leaf: points are cheap to test, triangles less so. */
export const POINT_LEAF_SIZE = 8;
export const TRIANGLE_LEAF_SIZE = 4;

/** Entries of the build's stack (node, first item, count, level). */
const BUILD_STACK_ENTRIES = 64;

export type IndexKind = 'points' | 'triangles';

/** The tree. Node n: `nodes[3n]` the first entry of `order` it holds, `nodes[3n + 1]` how many
 * (0 for an inner node), `nodes[3n + 2]` its first child (the second is the next node);
 * `bounds[6n..6n + 6]` the box of its items (min xyz, max xyz). */
export interface SpatialIndex {
  readonly kind: IndexKind;
  /** Points or triangles indexed. */
  readonly itemCount: number;
  /** The mesh's vertices (triangles), or the points in leaf order (points: `order[i]`'s xyz at 3i). */
  readonly positions: Float32Array;
  /** The mesh's corners, 3 per triangle; empty for points. */
  readonly faces: Uint32Array;
  /** Item indices, leaf by leaf. */
  readonly order: Int32Array;
  readonly nodeCount: number;
  readonly nodes: Int32Array;
  readonly bounds: Float32Array;
  /** Levels below the root: the traversal stack needs one entry more. */
  readonly depth: number;
}

/** Nearest indexed point of each query: −1 and Infinity where none is within the largest distance. */
export interface NearestPoints {
  index: Int32Array;
  distanceSquared: Float64Array;
}

/** Closest surface point of each query: its triangle (−1 where none is within the largest
 * distance, the other entries then NaN and the distance Infinity), the point, its barycentric
 * coordinates on the triangle's corners in face order, and the triangle's unit normal (by the
 * corners' order, counter-clockwise outward; 0 for a triangle of no area). */
export interface SurfacePoints {
  triangle: Int32Array;
  distanceSquared: Float64Array;
  point: Float32Array;
  barycentric: Float32Array;
  normal: Float32Array;
}

export interface QueryOptions {
  /** Items farther than this (metres, inclusive) are not found; default Infinity. */
  maxDistance?: number;
}

/** A built index, of either build: the reference's (`REFERENCE_CLOSEST_POINTS`) or the
 * WebAssembly one (src/wasm/closestPointWasm.ts); src/wasm/kernelBackend.ts picks. */
export interface ClosestPointSearch {
  readonly kind: IndexKind;
  readonly itemCount: number;
  /** The nearest indexed point to each query (a point index). */
  nearestPoints(queries: Float32Array, options?: QueryOptions): NearestPoints;
  /** The closest point on the indexed surface to each query (a triangle index). */
  closestPointsOnSurface(queries: Float32Array, options?: QueryOptions): SurfacePoints;
}

/** Builds indexes; each build refuses bad input with a ClosestPointInputError. */
export interface ClosestPointKernel {
  buildPointIndex(positions: Float32Array): Promise<ClosestPointSearch>;
  buildTriangleIndex(positions: Float32Array, faces: Uint32Array): Promise<ClosestPointSearch>;
}

/** Nodes of a median-split tree over `count` items with leaves of at most `leafSize`: leaves
 * hold at least ⌊(leafSize + 1) / 2⌋ items, so there are at most count / that of them. */
export function nodeCapacity(count: number, leafSize: number): number {
  const leaves = Math.max(1, Math.floor(count / ((leafSize + 1) >> 1)));
  return 2 * leaves - 1;
}

/** Median of three, the quickselect's pivot. */
function median3(a: number, b: number, c: number): number {
  if (a < b) {
    if (b < c) return b;
    return a < c ? c : a;
  }
  if (a < c) return a;
  return b < c ? c : b;
}

/** Reorders entries lo..hi of `order` and of `keys` (3 per entry, moved with their item) so
 * that entry k holds the key that would be there sorted along `axis`, the lower keys before
 * it and the higher after. The keys move with the items so that every pass reads memory in
 * order. */
function selectMedian(order: Int32Array, keys: Float32Array, axis: number, lo: number, hi: number, k: number): void {
  while (hi > lo) {
    const pivot = median3(keys[3 * lo + axis], keys[3 * (lo + ((hi - lo) >> 1)) + axis], keys[3 * hi + axis]);
    let i = lo, j = hi;
    while (i <= j) {
      while (keys[3 * i + axis] < pivot) i++;
      while (keys[3 * j + axis] > pivot) j--;
      if (i <= j) {
        const swap = order[i]; order[i] = order[j]; order[j] = swap;
        for (let c = 0; c < 3; c++) {
          const key = keys[3 * i + c]; keys[3 * i + c] = keys[3 * j + c]; keys[3 * j + c] = key;
        }
        i++; j--;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else return;
  }
}

/** The shared build: `keys` place each item for the splits (3 per item, reordered in place
 * into leaf order); the boxes are of the keys for points and of the corners for triangles. */
function buildTree(kind: IndexKind, count: number, keys: Float32Array, positions: Float32Array, faces: Uint32Array, leafSize: number): SpatialIndex {
  const order = new Int32Array(count);
  for (let i = 0; i < count; i++) order[i] = i;
  const capacity = nodeCapacity(count, leafSize);
  const nodes = new Int32Array(3 * capacity);
  const bounds = new Float32Array(6 * capacity);
  // An inner node pushes two entries and pops one: the stack never holds more than depth + 2,
  // and the depth is at most 21 for the most items the checks let through.
  const stack = new Int32Array(4 * BUILD_STACK_ENTRIES);
  stack[0] = 0; stack[1] = 0; stack[2] = count; stack[3] = 0;
  let top = 1;
  let nodeCount = 1;
  let depth = 0;
  while (top > 0) {
    top--;
    const node = stack[4 * top], first = stack[4 * top + 1], size = stack[4 * top + 2], level = stack[4 * top + 3];
    if (level > depth) depth = level;
    let minX = Infinity, minY = Infinity, minZ = Infinity, maxX = -Infinity, maxY = -Infinity, maxZ = -Infinity;
    let kMinX = Infinity, kMinY = Infinity, kMinZ = Infinity, kMaxX = -Infinity, kMaxY = -Infinity, kMaxZ = -Infinity;
    for (let e = first; e < first + size; e++) {
      const item = order[e];
      const kx = keys[3 * e], ky = keys[3 * e + 1], kz = keys[3 * e + 2];
      if (kx < kMinX) kMinX = kx; if (kx > kMaxX) kMaxX = kx;
      if (ky < kMinY) kMinY = ky; if (ky > kMaxY) kMaxY = ky;
      if (kz < kMinZ) kMinZ = kz; if (kz > kMaxZ) kMaxZ = kz;
      if (kind === 'triangles') {
        for (let c = 0; c < 3; c++) {
          const v = 3 * faces[3 * item + c];
          const x = positions[v], y = positions[v + 1], z = positions[v + 2];
          if (x < minX) minX = x; if (x > maxX) maxX = x;
          if (y < minY) minY = y; if (y > maxY) maxY = y;
          if (z < minZ) minZ = z; if (z > maxZ) maxZ = z;
        }
      }
    }
    if (kind === 'points') {
      minX = kMinX; minY = kMinY; minZ = kMinZ; maxX = kMaxX; maxY = kMaxY; maxZ = kMaxZ;
    }
    const b = 6 * node;
    bounds[b] = minX; bounds[b + 1] = minY; bounds[b + 2] = minZ;
    bounds[b + 3] = maxX; bounds[b + 4] = maxY; bounds[b + 5] = maxZ;
    if (size <= leafSize) {
      nodes[3 * node] = first; nodes[3 * node + 1] = size; nodes[3 * node + 2] = -1;
      continue;
    }
    const ex = kMaxX - kMinX, ey = kMaxY - kMinY, ez = kMaxZ - kMinZ;
    const axis = ex >= ey ? (ex >= ez ? 0 : 2) : (ey >= ez ? 1 : 2);
    const half = size >> 1;
    selectMedian(order, keys, axis, first, first + size - 1, first + half);
    const left = nodeCount;
    nodeCount += 2;
    nodes[3 * node] = first; nodes[3 * node + 1] = 0; nodes[3 * node + 2] = left;
    // The right child first, so the left is built next (and sits near its parent in memory).
    stack[4 * top] = left + 1; stack[4 * top + 1] = first + half; stack[4 * top + 2] = size - half; stack[4 * top + 3] = level + 1;
    stack[4 * top + 4] = left; stack[4 * top + 5] = first; stack[4 * top + 6] = half; stack[4 * top + 7] = level + 1;
    top += 2;
  }
  // For points the keys are now the points in leaf order, so a leaf's points lie together.
  return { kind, itemCount: count, positions: kind === 'points' ? keys : positions, faces, order, nodeCount, nodes, bounds, depth };
}

/** A k-d tree over a point set (xyz triples, e.g. a raw scan's vertices). */
export function buildPointIndex(positions: Float32Array): SpatialIndex {
  checkIndexedPoints(positions);
  return buildTree('points', positions.length / 3, positions.slice(), positions, new Uint32Array(0), POINT_LEAF_SIZE);
}

/** Triangle centroids in float32, the keys of the triangle tree's splits. */
export function triangleCentroids(positions: Float32Array, faces: Uint32Array): Float32Array {
  const count = faces.length / 3;
  const keys = new Float32Array(3 * count);
  for (let t = 0; t < count; t++) {
    const a = 3 * faces[3 * t], b = 3 * faces[3 * t + 1], c = 3 * faces[3 * t + 2];
    for (let k = 0; k < 3; k++) keys[3 * t + k] = (positions[a + k] + positions[b + k] + positions[c + k]) / 3;
  }
  return keys;
}

/** A bounding-box tree over the triangles of a mesh (`faces`: 3 vertex indices per triangle). */
export function buildTriangleIndex(positions: Float32Array, faces: Uint32Array): SpatialIndex {
  checkIndexedMesh(positions, faces);
  return buildTree('triangles', faces.length / 3, triangleCentroids(positions, faces), positions, faces, TRIANGLE_LEAF_SIZE);
}

/** Squared distance from a point to node n's box (0 inside). */
function boxDistanceSquared(bounds: Float32Array, node: number, qx: number, qy: number, qz: number): number {
  const b = 6 * node;
  let dx = 0, dy = 0, dz = 0;
  if (qx < bounds[b]) dx = bounds[b] - qx; else if (qx > bounds[b + 3]) dx = qx - bounds[b + 3];
  if (qy < bounds[b + 1]) dy = bounds[b + 1] - qy; else if (qy > bounds[b + 4]) dy = qy - bounds[b + 4];
  if (qz < bounds[b + 2]) dz = bounds[b + 2] - qz; else if (qz > bounds[b + 5]) dz = qz - bounds[b + 5];
  return dx * dx + dy * dy + dz * dz;
}

/** The closest point of one triangle, written as (x, y, z, u, v, w) into `out`. */
export function closestOnTriangle(
  qx: number, qy: number, qz: number,
  ax: number, ay: number, az: number, bx: number, by: number, bz: number, cx: number, cy: number, cz: number,
  out: Float64Array,
): void {
  const abx = bx - ax, aby = by - ay, abz = bz - az;
  const acx = cx - ax, acy = cy - ay, acz = cz - az;
  const nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
  if (nx === 0 && ny === 0 && nz === 0) {
    closestOnDegenerate(qx, qy, qz, ax, ay, az, bx, by, bz, cx, cy, cz, out);
    return;
  }
  // Voronoi regions of the corners, then of the edges, then the inside (the order of
  // Ericson, Real-Time Collision Detection, 5.1.5).
  const apx = qx - ax, apy = qy - ay, apz = qz - az;
  const d1 = abx * apx + aby * apy + abz * apz;
  const d2 = acx * apx + acy * apy + acz * apz;
  if (d1 <= 0 && d2 <= 0) { setResult(out, ax, ay, az, 1, 0, 0); return; }
  const bpx = qx - bx, bpy = qy - by, bpz = qz - bz;
  const d3 = abx * bpx + aby * bpy + abz * bpz;
  const d4 = acx * bpx + acy * bpy + acz * bpz;
  if (d3 >= 0 && d4 <= d3) { setResult(out, bx, by, bz, 0, 1, 0); return; }
  const vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const span = d1 - d3;
    const v = span > 0 ? d1 / span : 0;
    setResult(out, ax + v * abx, ay + v * aby, az + v * abz, 1 - v, v, 0);
    return;
  }
  const cpx = qx - cx, cpy = qy - cy, cpz = qz - cz;
  const d5 = abx * cpx + aby * cpy + abz * cpz;
  const d6 = acx * cpx + acy * cpy + acz * cpz;
  if (d6 >= 0 && d5 <= d6) { setResult(out, cx, cy, cz, 0, 0, 1); return; }
  const vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const span = d2 - d6;
    const w = span > 0 ? d2 / span : 0;
    setResult(out, ax + w * acx, ay + w * acy, az + w * acz, 1 - w, 0, w);
    return;
  }
  const va = d3 * d6 - d5 * d4;
  const e43 = d4 - d3, e56 = d5 - d6;
  if (va <= 0 && e43 >= 0 && e56 >= 0) {
    const span = e43 + e56;
    const w = span > 0 ? e43 / span : 0;
    setResult(out, bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz), 0, 1 - w, w);
    return;
  }
  const denom = va + vb + vc;
  if (!(denom > 0)) {
    // A sliver whose area rounds away: its edges are the surface.
    closestOnDegenerate(qx, qy, qz, ax, ay, az, bx, by, bz, cx, cy, cz, out);
    return;
  }
  const v = vb / denom, w = vc / denom;
  setResult(out, ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w, 1 - v - w, v, w);
}

function setResult(out: Float64Array, x: number, y: number, z: number, u: number, v: number, w: number): void {
  out[0] = x; out[1] = y; out[2] = z; out[3] = u; out[4] = v; out[5] = w;
}

/** A triangle of no area: the closest of its three edges (ab, bc, ca; the first on a tie). */
function closestOnDegenerate(
  qx: number, qy: number, qz: number,
  ax: number, ay: number, az: number, bx: number, by: number, bz: number, cx: number, cy: number, cz: number,
  out: Float64Array,
): void {
  let best = Infinity;
  for (let edge = 0; edge < 3; edge++) {
    const sx = edge === 0 ? ax : edge === 1 ? bx : cx, sy = edge === 0 ? ay : edge === 1 ? by : cy, sz = edge === 0 ? az : edge === 1 ? bz : cz;
    const tx = edge === 0 ? bx : edge === 1 ? cx : ax, ty = edge === 0 ? by : edge === 1 ? cy : ay, tz = edge === 0 ? bz : edge === 1 ? cz : az;
    const dx = tx - sx, dy = ty - sy, dz = tz - sz;
    const length2 = dx * dx + dy * dy + dz * dz;
    let s = 0;
    if (length2 > 0) {
      s = ((qx - sx) * dx + (qy - sy) * dy + (qz - sz) * dz) / length2;
      if (s < 0) s = 0; else if (s > 1) s = 1;
    }
    const px = sx + s * dx, py = sy + s * dy, pz = sz + s * dz;
    const ex = px - qx, ey = py - qy, ez = pz - qz;
    const d = ex * ex + ey * ey + ez * ez;
    if (d < best) {
      best = d;
      // Weight 1 − s on the edge's start, s on its end.
      const u = edge === 0 ? 1 - s : edge === 1 ? 0 : s;
      const v = edge === 0 ? s : edge === 1 ? 1 - s : 0;
      const w = edge === 0 ? 0 : edge === 1 ? s : 1 - s;
      setResult(out, px, py, pz, u, v, w);
    }
  }
}

function maxDistanceSquared(options: QueryOptions | undefined): number {
  const maxDistance = options?.maxDistance ?? Infinity;
  return maxDistance * maxDistance;
}

function requireKind(index: SpatialIndex, kind: IndexKind): void {
  if (index.kind !== kind) {
    throw new ClosestPointInputError(kind === 'points'
      ? 'this index is over triangles: ask it for the closest points on its surface'
      : 'this index is over points: ask it for the nearest points');
  }
}

/** The nearest indexed point to each query (3 coordinates each). */
export function nearestPoints(index: SpatialIndex, queries: Float32Array, options?: QueryOptions): NearestPoints {
  requireKind(index, 'points');
  checkQueries(queries, options?.maxDistance ?? Infinity);
  const limit = maxDistanceSquared(options);
  const count = queries.length / 3;
  const result: NearestPoints = { index: new Int32Array(count), distanceSquared: new Float64Array(count) };
  const { nodes, bounds, order, positions } = index;
  const stackNode = new Int32Array(index.depth + 2);
  const stackDistance = new Float64Array(index.depth + 2);
  for (let q = 0; q < count; q++) {
    const qx = queries[3 * q], qy = queries[3 * q + 1], qz = queries[3 * q + 2];
    let best = limit, bestItem = -1;
    let top = 0;
    const rootDistance = boxDistanceSquared(bounds, 0, qx, qy, qz);
    if (rootDistance <= best) { stackNode[0] = 0; stackDistance[0] = rootDistance; top = 1; }
    while (top > 0) {
      top--;
      if (stackDistance[top] > best) continue;
      const node = stackNode[top];
      const size = nodes[3 * node + 1];
      if (size > 0) {
        const first = nodes[3 * node];
        for (let e = first; e < first + size; e++) {
          const ex = positions[3 * e] - qx, ey = positions[3 * e + 1] - qy, ez = positions[3 * e + 2] - qz;
          const d = ex * ex + ey * ey + ez * ez;
          if (d < best || (d === best && (bestItem < 0 || order[e] < bestItem))) { best = d; bestItem = order[e]; }
        }
        continue;
      }
      top = pushChildren(nodes[3 * node + 2], bounds, qx, qy, qz, best, stackNode, stackDistance, top);
    }
    result.index[q] = bestItem;
    result.distanceSquared[q] = bestItem < 0 ? Infinity : best;
  }
  return result;
}

/** Pushes the children of an inner node that are within `best`, the nearer last (visited first). */
function pushChildren(
  left: number, bounds: Float32Array, qx: number, qy: number, qz: number, best: number,
  stackNode: Int32Array, stackDistance: Float64Array, top: number,
): number {
  const right = left + 1;
  const dl = boxDistanceSquared(bounds, left, qx, qy, qz);
  const dr = boxDistanceSquared(bounds, right, qx, qy, qz);
  const near = dl <= dr ? left : right, far = dl <= dr ? right : left;
  const dNear = dl <= dr ? dl : dr, dFar = dl <= dr ? dr : dl;
  if (dFar <= best) { stackNode[top] = far; stackDistance[top] = dFar; top++; }
  if (dNear <= best) { stackNode[top] = near; stackDistance[top] = dNear; top++; }
  return top;
}

/** The closest point on the indexed surface to each query (3 coordinates each). */
export function closestPointsOnSurface(index: SpatialIndex, queries: Float32Array, options?: QueryOptions): SurfacePoints {
  requireKind(index, 'triangles');
  checkQueries(queries, options?.maxDistance ?? Infinity);
  const limit = maxDistanceSquared(options);
  const count = queries.length / 3;
  const result: SurfacePoints = {
    triangle: new Int32Array(count), distanceSquared: new Float64Array(count),
    point: new Float32Array(3 * count), barycentric: new Float32Array(3 * count), normal: new Float32Array(3 * count),
  };
  const { nodes, bounds, order, positions, faces } = index;
  const stackNode = new Int32Array(index.depth + 2);
  const stackDistance = new Float64Array(index.depth + 2);
  const candidate = new Float64Array(6);
  const kept = new Float64Array(6);
  for (let q = 0; q < count; q++) {
    const qx = queries[3 * q], qy = queries[3 * q + 1], qz = queries[3 * q + 2];
    let best = limit, bestItem = -1;
    let top = 0;
    const rootDistance = boxDistanceSquared(bounds, 0, qx, qy, qz);
    if (rootDistance <= best) { stackNode[0] = 0; stackDistance[0] = rootDistance; top = 1; }
    while (top > 0) {
      top--;
      if (stackDistance[top] > best) continue;
      const node = stackNode[top];
      const size = nodes[3 * node + 1];
      if (size > 0) {
        const first = nodes[3 * node];
        for (let e = first; e < first + size; e++) {
          const t = order[e];
          const a = 3 * faces[3 * t], b = 3 * faces[3 * t + 1], c = 3 * faces[3 * t + 2];
          closestOnTriangle(qx, qy, qz,
            positions[a], positions[a + 1], positions[a + 2], positions[b], positions[b + 1], positions[b + 2],
            positions[c], positions[c + 1], positions[c + 2], candidate);
          const ex = candidate[0] - qx, ey = candidate[1] - qy, ez = candidate[2] - qz;
          const d = ex * ex + ey * ey + ez * ez;
          if (d < best || (d === best && (bestItem < 0 || t < bestItem))) { best = d; bestItem = t; kept.set(candidate); }
        }
        continue;
      }
      top = pushChildren(nodes[3 * node + 2], bounds, qx, qy, qz, best, stackNode, stackDistance, top);
    }
    result.triangle[q] = bestItem;
    if (bestItem < 0) {
      result.distanceSquared[q] = Infinity;
      result.point.fill(NaN, 3 * q, 3 * q + 3); result.barycentric.fill(NaN, 3 * q, 3 * q + 3); result.normal.fill(NaN, 3 * q, 3 * q + 3);
      continue;
    }
    result.distanceSquared[q] = best;
    for (let k = 0; k < 3; k++) { result.point[3 * q + k] = kept[k]; result.barycentric[3 * q + k] = kept[3 + k]; }
    writeTriangleNormal(positions, faces, bestItem, result.normal, 3 * q);
  }
  return result;
}

/** Triangle t's unit normal (cross product of its edges from the first corner), 0 if it has no area. */
export function writeTriangleNormal(positions: Float32Array, faces: Uint32Array, t: number, out: Float32Array, at: number): void {
  const a = 3 * faces[3 * t], b = 3 * faces[3 * t + 1], c = 3 * faces[3 * t + 2];
  const abx = positions[b] - positions[a], aby = positions[b + 1] - positions[a + 1], abz = positions[b + 2] - positions[a + 2];
  const acx = positions[c] - positions[a], acy = positions[c + 1] - positions[a + 1], acz = positions[c + 2] - positions[a + 2];
  const nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
  const length = Math.sqrt(nx * nx + ny * ny + nz * nz);
  const scale = length > 0 ? 1 / length : 0;
  out[at] = nx * scale; out[at + 1] = ny * scale; out[at + 2] = nz * scale;
}

function referenceSearch(index: SpatialIndex): ClosestPointSearch {
  return {
    kind: index.kind,
    itemCount: index.itemCount,
    nearestPoints: (queries, options) => nearestPoints(index, queries, options),
    closestPointsOnSurface: (queries, options) => closestPointsOnSurface(index, queries, options),
  };
}

/** The TypeScript build behind the kernels' switch. */
export const REFERENCE_CLOSEST_POINTS: ClosestPointKernel = {
  buildPointIndex: async (positions) => referenceSearch(buildPointIndex(positions)),
  buildTriangleIndex: async (positions, faces) => referenceSearch(buildTriangleIndex(positions, faces)),
};
