// @ts-nocheck: AssemblyScript (i32, f64, unchecked), compiled by asc, not by tsc.
// Closest points on a raw scan or a mesh, AssemblyScript build of src/geometry/closestPoint.ts
// (the TypeScript reference and test oracle, whose docstring argues the tree): the same
// median-split bounding-box tree, built and walked with the same operations in the same order,
// so both find the same items at the same float64 distances.
// One index per instance: the JS side (src/wasm/closestPointWasm.ts) makes a fresh instance of
// the kernels module for each index, calls cpSetup once with the sizes, writes the vertices
// (and faces) through the pointers, builds, then queries in chunks of at most the chunk size
// given to cpSetup. The keys of the splits (points, or triangle centroids) move with their items,
// so that every pass of the build reads memory in order. Nothing is allocated after cpSetup, so the stub runtime, which never frees,
// holds each buffer once. Re-exported by pushOut.ts: one module, built by `npm run build:wasm`.

const POINT_LEAF_SIZE: i32 = 8;
const TRIANGLE_LEAF_SIZE: i32 = 4;
/** Entries of the build stack and the query stack: the depth of a median-split tree over 4M
 * items is at most 21, and either stack holds at most depth + 2 entries. */
const STACK_ENTRIES: i32 = 64;

let triangles = false;
let itemCount: i32 = 0;
let nodeCount: i32 = 0;
let treeDepth: i32 = 0;
let positions = new Float32Array(0);
let faces = new Uint32Array(0);
let keys = new Float32Array(0);
let order = new Int32Array(0);
let nodes = new Int32Array(0);
let bounds = new Float32Array(0);
let buildStack = new Int32Array(0);
let stackNode = new Int32Array(0);
let stackDistance = new Float64Array(0);

let queries = new Float32Array(0);
let outIndex = new Int32Array(0);
let outDistance = new Float64Array(0);
let outPoint = new Float32Array(0);
let outBarycentric = new Float32Array(0);
let outNormal = new Float32Array(0);

// The closest point of the last triangle tested: x, y, z, u, v, w.
let rX: f64 = 0, rY: f64 = 0, rZ: f64 = 0, rU: f64 = 0, rV: f64 = 0, rW: f64 = 0;

/** Nodes of a median-split tree over `count` items (as nodeCapacity in the TypeScript). */
function capacityOf(count: i32, leafSize: i32): i32 {
  let leaves = count / ((leafSize + 1) >> 1);
  if (leaves < 1) leaves = 1;
  return 2 * leaves - 1;
}

/** Buffers for `vertexCount` vertices (or points), `triangleCount` triangles (0 for a point
 * index) and queries in chunks of `chunk`. Call once per instance. */
export function cpSetup(vertexCount: i32, triangleCount: i32, chunk: i32): void {
  triangles = triangleCount > 0;
  itemCount = triangles ? triangleCount : vertexCount;
  const leafSize = triangles ? TRIANGLE_LEAF_SIZE : POINT_LEAF_SIZE;
  positions = new Float32Array(3 * vertexCount);
  faces = new Uint32Array(3 * triangleCount);
  // A point index's points are its keys, reordered in place by the build into leaf order.
  keys = triangles ? new Float32Array(3 * triangleCount) : positions;
  order = new Int32Array(itemCount);
  const capacity = capacityOf(itemCount, leafSize);
  nodes = new Int32Array(3 * capacity);
  bounds = new Float32Array(6 * capacity);
  buildStack = new Int32Array(4 * STACK_ENTRIES);
  stackNode = new Int32Array(STACK_ENTRIES);
  stackDistance = new Float64Array(STACK_ENTRIES);
  queries = new Float32Array(3 * chunk);
  outIndex = new Int32Array(chunk);
  outDistance = new Float64Array(chunk);
  outPoint = new Float32Array(triangles ? 3 * chunk : 0);
  outBarycentric = new Float32Array(triangles ? 3 * chunk : 0);
  outNormal = new Float32Array(triangles ? 3 * chunk : 0);
}

export function cpPositionsPtr(): usize { return positions.dataStart; }
export function cpFacesPtr(): usize { return faces.dataStart; }
export function cpQueriesPtr(): usize { return queries.dataStart; }
export function cpIndexPtr(): usize { return outIndex.dataStart; }
export function cpDistancePtr(): usize { return outDistance.dataStart; }
export function cpPointPtr(): usize { return outPoint.dataStart; }
export function cpBarycentricPtr(): usize { return outBarycentric.dataStart; }
export function cpNormalPtr(): usize { return outNormal.dataStart; }
export function cpOrderPtr(): usize { return order.dataStart; }
export function cpNodesPtr(): usize { return nodes.dataStart; }
export function cpBoundsPtr(): usize { return bounds.dataStart; }
export function cpNodeCount(): i32 { return nodeCount; }
export function cpDepth(): i32 { return treeDepth; }

function key(entry: i32, axis: i32): f64 { return <f64>unchecked(keys[3 * entry + axis]); }

function median3(a: f64, b: f64, c: f64): f64 {
  if (a < b) {
    if (b < c) return b;
    return a < c ? c : a;
  }
  if (a < c) return a;
  return b < c ? c : b;
}

function selectMedian(axis: i32, lo0: i32, hi0: i32, k: i32): void {
  let lo = lo0, hi = hi0;
  while (hi > lo) {
    const pivot = median3(key(lo, axis), key(lo + ((hi - lo) >> 1), axis), key(hi, axis));
    let i = lo, j = hi;
    while (i <= j) {
      while (key(i, axis) < pivot) i++;
      while (key(j, axis) > pivot) j--;
      if (i <= j) {
        const swap = unchecked(order[i]);
        unchecked(order[i] = unchecked(order[j]));
        unchecked(order[j] = swap);
        for (let c = 0; c < 3; c++) {
          const moved = unchecked(keys[3 * i + c]);
          unchecked(keys[3 * i + c] = unchecked(keys[3 * j + c]));
          unchecked(keys[3 * j + c] = moved);
        }
        i++; j--;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else return;
  }
}

/** Builds the tree over the vertices (and faces) written since cpSetup. */
export function cpBuild(): void {
  const count = itemCount;
  const leafSize = triangles ? TRIANGLE_LEAF_SIZE : POINT_LEAF_SIZE;
  if (triangles) {
    for (let t = 0; t < count; t++) {
      const a = 3 * <i32>unchecked(faces[3 * t]), b = 3 * <i32>unchecked(faces[3 * t + 1]), c = 3 * <i32>unchecked(faces[3 * t + 2]);
      for (let k = 0; k < 3; k++) {
        unchecked(keys[3 * t + k] = <f32>((<f64>unchecked(positions[a + k]) + <f64>unchecked(positions[b + k]) + <f64>unchecked(positions[c + k])) / 3));
      }
    }
  }
  for (let i = 0; i < count; i++) unchecked(order[i] = i);
  unchecked(buildStack[0] = 0); unchecked(buildStack[1] = 0); unchecked(buildStack[2] = count); unchecked(buildStack[3] = 0);
  let top = 1;
  nodeCount = 1;
  treeDepth = 0;
  while (top > 0) {
    top--;
    const node = unchecked(buildStack[4 * top]), first = unchecked(buildStack[4 * top + 1]);
    const size = unchecked(buildStack[4 * top + 2]), level = unchecked(buildStack[4 * top + 3]);
    if (level > treeDepth) treeDepth = level;
    let minX = Infinity, minY = Infinity, minZ = Infinity, maxX = -Infinity, maxY = -Infinity, maxZ = -Infinity;
    let kMinX = Infinity, kMinY = Infinity, kMinZ = Infinity, kMaxX = -Infinity, kMaxY = -Infinity, kMaxZ = -Infinity;
    for (let e = first; e < first + size; e++) {
      const item = unchecked(order[e]);
      const kx = key(e, 0), ky = key(e, 1), kz = key(e, 2);
      if (kx < kMinX) kMinX = kx; if (kx > kMaxX) kMaxX = kx;
      if (ky < kMinY) kMinY = ky; if (ky > kMaxY) kMaxY = ky;
      if (kz < kMinZ) kMinZ = kz; if (kz > kMaxZ) kMaxZ = kz;
      if (triangles) {
        for (let c = 0; c < 3; c++) {
          const v = 3 * <i32>unchecked(faces[3 * item + c]);
          const x = <f64>unchecked(positions[v]), y = <f64>unchecked(positions[v + 1]), z = <f64>unchecked(positions[v + 2]);
          if (x < minX) minX = x; if (x > maxX) maxX = x;
          if (y < minY) minY = y; if (y > maxY) maxY = y;
          if (z < minZ) minZ = z; if (z > maxZ) maxZ = z;
        }
      }
    }
    if (!triangles) {
      minX = kMinX; minY = kMinY; minZ = kMinZ; maxX = kMaxX; maxY = kMaxY; maxZ = kMaxZ;
    }
    const b = 6 * node;
    unchecked(bounds[b] = <f32>minX); unchecked(bounds[b + 1] = <f32>minY); unchecked(bounds[b + 2] = <f32>minZ);
    unchecked(bounds[b + 3] = <f32>maxX); unchecked(bounds[b + 4] = <f32>maxY); unchecked(bounds[b + 5] = <f32>maxZ);
    if (size <= leafSize) {
      unchecked(nodes[3 * node] = first); unchecked(nodes[3 * node + 1] = size); unchecked(nodes[3 * node + 2] = -1);
      continue;
    }
    const ex = kMaxX - kMinX, ey = kMaxY - kMinY, ez = kMaxZ - kMinZ;
    const axis: i32 = ex >= ey ? (ex >= ez ? 0 : 2) : (ey >= ez ? 1 : 2);
    const half = size >> 1;
    selectMedian(axis, first, first + size - 1, first + half);
    const left = nodeCount;
    nodeCount += 2;
    unchecked(nodes[3 * node] = first); unchecked(nodes[3 * node + 1] = 0); unchecked(nodes[3 * node + 2] = left);
    const s = 4 * top;
    unchecked(buildStack[s] = left + 1); unchecked(buildStack[s + 1] = first + half);
    unchecked(buildStack[s + 2] = size - half); unchecked(buildStack[s + 3] = level + 1);
    unchecked(buildStack[s + 4] = left); unchecked(buildStack[s + 5] = first);
    unchecked(buildStack[s + 6] = half); unchecked(buildStack[s + 7] = level + 1);
    top += 2;
  }
}

function boxDistanceSquared(node: i32, qx: f64, qy: f64, qz: f64): f64 {
  const b = 6 * node;
  let dx: f64 = 0, dy: f64 = 0, dz: f64 = 0;
  const x0 = <f64>unchecked(bounds[b]), y0 = <f64>unchecked(bounds[b + 1]), z0 = <f64>unchecked(bounds[b + 2]);
  const x1 = <f64>unchecked(bounds[b + 3]), y1 = <f64>unchecked(bounds[b + 4]), z1 = <f64>unchecked(bounds[b + 5]);
  if (qx < x0) dx = x0 - qx; else if (qx > x1) dx = qx - x1;
  if (qy < y0) dy = y0 - qy; else if (qy > y1) dy = qy - y1;
  if (qz < z0) dz = z0 - qz; else if (qz > z1) dz = qz - z1;
  return dx * dx + dy * dy + dz * dz;
}

function pushChildren(left: i32, qx: f64, qy: f64, qz: f64, best: f64, top: i32): i32 {
  const right = left + 1;
  const dl = boxDistanceSquared(left, qx, qy, qz);
  const dr = boxDistanceSquared(right, qx, qy, qz);
  const leftFirst = dl <= dr;
  const near = leftFirst ? left : right, far = leftFirst ? right : left;
  const dNear = leftFirst ? dl : dr, dFar = leftFirst ? dr : dl;
  let t = top;
  if (dFar <= best) { unchecked(stackNode[t] = far); unchecked(stackDistance[t] = dFar); t++; }
  if (dNear <= best) { unchecked(stackNode[t] = near); unchecked(stackDistance[t] = dNear); t++; }
  return t;
}

/** The nearest point to each of the first `count` queries, within sqrt(limit). */
export function cpNearest(count: i32, limit: f64): void {
  for (let q = 0; q < count; q++) {
    const qx = <f64>unchecked(queries[3 * q]), qy = <f64>unchecked(queries[3 * q + 1]), qz = <f64>unchecked(queries[3 * q + 2]);
    let best = limit;
    let bestItem: i32 = -1;
    let top = 0;
    const rootDistance = boxDistanceSquared(0, qx, qy, qz);
    if (rootDistance <= best) { unchecked(stackNode[0] = 0); unchecked(stackDistance[0] = rootDistance); top = 1; }
    while (top > 0) {
      top--;
      if (unchecked(stackDistance[top]) > best) continue;
      const node = unchecked(stackNode[top]);
      const size = unchecked(nodes[3 * node + 1]);
      if (size > 0) {
        const first = unchecked(nodes[3 * node]);
        for (let e = first; e < first + size; e++) {
          const ex = <f64>unchecked(positions[3 * e]) - qx, ey = <f64>unchecked(positions[3 * e + 1]) - qy, ez = <f64>unchecked(positions[3 * e + 2]) - qz;
          const d = ex * ex + ey * ey + ez * ez;
          const item = unchecked(order[e]);
          if (d < best || (d == best && (bestItem < 0 || item < bestItem))) { best = d; bestItem = item; }
        }
        continue;
      }
      top = pushChildren(unchecked(nodes[3 * node + 2]), qx, qy, qz, best, top);
    }
    unchecked(outIndex[q] = bestItem);
    unchecked(outDistance[q] = bestItem < 0 ? Infinity : best);
  }
}

function closestOnDegenerate(qx: f64, qy: f64, qz: f64, ax: f64, ay: f64, az: f64, bx: f64, by: f64, bz: f64, cx: f64, cy: f64, cz: f64): void {
  let best = Infinity;
  for (let edge = 0; edge < 3; edge++) {
    const sx = edge == 0 ? ax : edge == 1 ? bx : cx, sy = edge == 0 ? ay : edge == 1 ? by : cy, sz = edge == 0 ? az : edge == 1 ? bz : cz;
    const tx = edge == 0 ? bx : edge == 1 ? cx : ax, ty = edge == 0 ? by : edge == 1 ? cy : ay, tz = edge == 0 ? bz : edge == 1 ? cz : az;
    const dx = tx - sx, dy = ty - sy, dz = tz - sz;
    const length2 = dx * dx + dy * dy + dz * dz;
    let s: f64 = 0;
    if (length2 > 0) {
      s = ((qx - sx) * dx + (qy - sy) * dy + (qz - sz) * dz) / length2;
      if (s < 0) s = 0; else if (s > 1) s = 1;
    }
    const px = sx + s * dx, py = sy + s * dy, pz = sz + s * dz;
    const ex = px - qx, ey = py - qy, ez = pz - qz;
    const d = ex * ex + ey * ey + ez * ez;
    if (d < best) {
      best = d;
      rX = px; rY = py; rZ = pz;
      rU = edge == 0 ? 1 - s : edge == 1 ? 0 : s;
      rV = edge == 0 ? s : edge == 1 ? 1 - s : 0;
      rW = edge == 0 ? 0 : edge == 1 ? s : 1 - s;
    }
  }
}

function setResult(x: f64, y: f64, z: f64, u: f64, v: f64, w: f64): void {
  rX = x; rY = y; rZ = z; rU = u; rV = v; rW = w;
}

function closestOnTriangle(qx: f64, qy: f64, qz: f64, ax: f64, ay: f64, az: f64, bx: f64, by: f64, bz: f64, cx: f64, cy: f64, cz: f64): void {
  const abx = bx - ax, aby = by - ay, abz = bz - az;
  const acx = cx - ax, acy = cy - ay, acz = cz - az;
  const nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
  if (nx == 0 && ny == 0 && nz == 0) { closestOnDegenerate(qx, qy, qz, ax, ay, az, bx, by, bz, cx, cy, cz); return; }
  const apx = qx - ax, apy = qy - ay, apz = qz - az;
  const d1 = abx * apx + aby * apy + abz * apz;
  const d2 = acx * apx + acy * apy + acz * apz;
  if (d1 <= 0 && d2 <= 0) { setResult(ax, ay, az, 1, 0, 0); return; }
  const bpx = qx - bx, bpy = qy - by, bpz = qz - bz;
  const d3 = abx * bpx + aby * bpy + abz * bpz;
  const d4 = acx * bpx + acy * bpy + acz * bpz;
  if (d3 >= 0 && d4 <= d3) { setResult(bx, by, bz, 0, 1, 0); return; }
  const vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const span = d1 - d3;
    const v = span > 0 ? d1 / span : 0;
    setResult(ax + v * abx, ay + v * aby, az + v * abz, 1 - v, v, 0);
    return;
  }
  const cpx = qx - cx, cpy = qy - cy, cpz = qz - cz;
  const d5 = abx * cpx + aby * cpy + abz * cpz;
  const d6 = acx * cpx + acy * cpy + acz * cpz;
  if (d6 >= 0 && d5 <= d6) { setResult(cx, cy, cz, 0, 0, 1); return; }
  const vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const span = d2 - d6;
    const w = span > 0 ? d2 / span : 0;
    setResult(ax + w * acx, ay + w * acy, az + w * acz, 1 - w, 0, w);
    return;
  }
  const va = d3 * d6 - d5 * d4;
  const e43 = d4 - d3, e56 = d5 - d6;
  if (va <= 0 && e43 >= 0 && e56 >= 0) {
    const span = e43 + e56;
    const w = span > 0 ? e43 / span : 0;
    setResult(bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz), 0, 1 - w, w);
    return;
  }
  const denom = va + vb + vc;
  if (!(denom > 0)) { closestOnDegenerate(qx, qy, qz, ax, ay, az, bx, by, bz, cx, cy, cz); return; }
  const v = vb / denom, w = vc / denom;
  setResult(ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w, 1 - v - w, v, w);
}

/** The closest surface point to each of the first `count` queries, within sqrt(limit). */
export function cpSurface(count: i32, limit: f64): void {
  for (let q = 0; q < count; q++) {
    const qx = <f64>unchecked(queries[3 * q]), qy = <f64>unchecked(queries[3 * q + 1]), qz = <f64>unchecked(queries[3 * q + 2]);
    let best = limit;
    let bestItem: i32 = -1;
    let kX: f64 = 0, kY: f64 = 0, kZ: f64 = 0, kU: f64 = 0, kV: f64 = 0, kW: f64 = 0;
    let top = 0;
    const rootDistance = boxDistanceSquared(0, qx, qy, qz);
    if (rootDistance <= best) { unchecked(stackNode[0] = 0); unchecked(stackDistance[0] = rootDistance); top = 1; }
    while (top > 0) {
      top--;
      if (unchecked(stackDistance[top]) > best) continue;
      const node = unchecked(stackNode[top]);
      const size = unchecked(nodes[3 * node + 1]);
      if (size > 0) {
        const first = unchecked(nodes[3 * node]);
        for (let e = first; e < first + size; e++) {
          const t = unchecked(order[e]);
          const a = 3 * <i32>unchecked(faces[3 * t]), b = 3 * <i32>unchecked(faces[3 * t + 1]), c = 3 * <i32>unchecked(faces[3 * t + 2]);
          closestOnTriangle(qx, qy, qz,
            <f64>unchecked(positions[a]), <f64>unchecked(positions[a + 1]), <f64>unchecked(positions[a + 2]),
            <f64>unchecked(positions[b]), <f64>unchecked(positions[b + 1]), <f64>unchecked(positions[b + 2]),
            <f64>unchecked(positions[c]), <f64>unchecked(positions[c + 1]), <f64>unchecked(positions[c + 2]));
          const ex = rX - qx, ey = rY - qy, ez = rZ - qz;
          const d = ex * ex + ey * ey + ez * ez;
          if (d < best || (d == best && (bestItem < 0 || t < bestItem))) {
            best = d; bestItem = t;
            kX = rX; kY = rY; kZ = rZ; kU = rU; kV = rV; kW = rW;
          }
        }
        continue;
      }
      top = pushChildren(unchecked(nodes[3 * node + 2]), qx, qy, qz, best, top);
    }
    unchecked(outIndex[q] = bestItem);
    const o = 3 * q;
    if (bestItem < 0) {
      unchecked(outDistance[q] = Infinity);
      for (let k = 0; k < 3; k++) {
        unchecked(outPoint[o + k] = NaN); unchecked(outBarycentric[o + k] = NaN); unchecked(outNormal[o + k] = NaN);
      }
      continue;
    }
    unchecked(outDistance[q] = best);
    unchecked(outPoint[o] = <f32>kX); unchecked(outPoint[o + 1] = <f32>kY); unchecked(outPoint[o + 2] = <f32>kZ);
    unchecked(outBarycentric[o] = <f32>kU); unchecked(outBarycentric[o + 1] = <f32>kV); unchecked(outBarycentric[o + 2] = <f32>kW);
    const a = 3 * <i32>unchecked(faces[3 * bestItem]), b = 3 * <i32>unchecked(faces[3 * bestItem + 1]), c = 3 * <i32>unchecked(faces[3 * bestItem + 2]);
    const ax = <f64>unchecked(positions[a]), ay = <f64>unchecked(positions[a + 1]), az = <f64>unchecked(positions[a + 2]);
    const abx = <f64>unchecked(positions[b]) - ax, aby = <f64>unchecked(positions[b + 1]) - ay, abz = <f64>unchecked(positions[b + 2]) - az;
    const acx = <f64>unchecked(positions[c]) - ax, acy = <f64>unchecked(positions[c + 1]) - ay, acz = <f64>unchecked(positions[c + 2]) - az;
    const nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
    const length = Math.sqrt(nx * nx + ny * ny + nz * nz);
    const scale = length > 0 ? 1 / length : 0;
    unchecked(outNormal[o] = <f32>(nx * scale)); unchecked(outNormal[o + 1] = <f32>(ny * scale)); unchecked(outNormal[o + 2] = <f32>(nz * scale));
  }
}
