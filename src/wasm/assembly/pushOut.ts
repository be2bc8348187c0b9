// @ts-nocheck: AssemblyScript (i32, f64, unchecked), compiled by asc, not by tsc.
// Collision push-out between the two layers (Section 5.2), AssemblyScript build of
// src/postprocess/pushOut.ts (the TypeScript reference and test oracle): same algorithm, same
// order of floating-point operations, so both give the same result to rounding.
// Buffers live in this module's memory; JS writes the inputs and reads the output through
// views on `memory.buffer` (pointers from the *Ptr exports), so nothing is copied per call
// by bindings. Compiled by `npm run build:wasm` with -Ospeed --noAssert --enable simd --runtime stub.

// The RBF bone warp (Section 5.3) lives in the same module: one build, one asset.
export { rbfSetup, rbfPointsPtr, rbfOutputPtr, rbfCentersPtr, rbfAffinePtr, rbfWarp } from './rbfWarp';
// So does the closest-point search over raw scans and meshes, for registration.
export {
  cpSetup, cpPositionsPtr, cpFacesPtr, cpQueriesPtr, cpIndexPtr, cpDistancePtr, cpPointPtr, cpBarycentricPtr, cpNormalPtr,
  cpOrderPtr, cpNodesPtr, cpBoundsPtr, cpNodeCount, cpDepth, cpBuild, cpNearest, cpSurface,
} from './closestPoint';

const COLLISION_HOPS: i32 = 3;
const BAND_RINGS: i32 = 2;
const PROJECTION_PASSES: i32 = 8;
const ANCHOR_STEPS: i32 = 4;
const NEIGHBOR_PASSES: i32 = 4;
const MAX_CELLS: i32 = 1 << 21;
// The limits of src/postprocess/collisionInput.ts (MAX_GRID_CELLS, MAX_GRID_ENTRIES,
// MAX_AXIS_CELLS), which the JS side checks before every call: a grid sized past them here is a
// bug or a raw call that skipped the checks, and aborts (the JS side then discards this instance)
// rather than write past a buffer.
const MAX_GRID_CELLS: f64 = <f64>(1 << 22);
const MAX_GRID_ENTRIES: i64 = 1 << 22;
const MAX_AXIS_CELLS: f64 = <f64>(1 << 21);

let n: i32 = 0;
let faceCount: i32 = 0;
let free = new Float32Array(0);
let active = new Uint8Array(0);
let fixed = new Float32Array(0);
let output = new Float32Array(0);
let faces = new Uint32Array(0);
let solidFaces = new Uint32Array(0);
let solidCount: i32 = 0;
let offsets = new Int32Array(0);
let neighbors = new Int32Array(0);

let x = new Float64Array(0);
let target = new Float64Array(0);
let violating = new Uint8Array(0);
let depthOf = new Float64Array(0);
let wasViolating = new Uint8Array(0);
let weight = new Float64Array(0);
let hops = new Int32Array(0);
let inCollisionSet = new Uint8Array(0);
let diag = new Float64Array(0);
let scratch = new Float64Array(0);
let residual = new Float64Array(0);
let laplace = new Float64Array(0);
let direction = new Float64Array(0);
let product = new Float64Array(0);
let queue = new Int32Array(0);
let rows = new Int32Array(0);
let checkList = new Int32Array(0);
let seen = new Int32Array(0);
let ring = new Int32Array(0);

let normals = new Float64Array(0);
let cellStart = new Int32Array(0);
let cellFill = new Int32Array(0);
let cellTriangles = new Int32Array(0);
let range = new Int32Array(0);
let stamp = new Int32Array(0);
let triangleData = new Float64Array(0);
let trianglesPtr: usize = 0;
let queryCount: i32 = 0;
let originX: f64 = 0, originY: f64 = 0, originZ: f64 = 0, cellSize: f64 = 0;
let dimX: i32 = 1, dimY: i32 = 1, dimZ: i32 = 1;

// Results of the last closest-point query and of the push-out.
let qFound = false;
let qTriangle: i32 = -1;
let qPx: f64 = 0, qPy: f64 = 0, qPz: f64 = 0, qNx: f64 = 0, qNy: f64 = 0, qNz: f64 = 0, qDist: f64 = 0;
let wU: f64 = 0, wV: f64 = 0, wW: f64 = 0, wInside: f64 = 0;
const TRIANGLE_STRIDE: i32 = 15;
let statRounds: i32 = 0, statInitial: i32 = 0, statFinal: i32 = 0, statProjected: i32 = 0, statAnchored: i32 = 0, statOutside: i32 = 0, statMaxCollision: i32 = 0;

// Raw loads through a local base pointer: a typed-array access in a loop with stores would
// otherwise reload the array's data pointer every time.
function ldf(base: usize, i: i32): f64 { return load<f64>(base + (<usize>i << 3)); }
function stf(base: usize, i: i32, value: f64): void { store<f64>(base + (<usize>i << 3), value); }
function ldi(base: usize, i: i32): i32 { return load<i32>(base + (<usize>i << 2)); }
function sti(base: usize, i: i32, value: i32): void { store<i32>(base + (<usize>i << 2), value); }

/** Allocates every buffer for a mesh of `vertexCount` vertices, up to `triangles` faces of the
 * fixed surface and `adjacencyLength` CSR neighbour entries. Call once per topology. */
export function setup(vertexCount: i32, triangles: i32, adjacencyLength: i32): void {
  n = vertexCount;
  faceCount = triangles;
  free = new Float32Array(3 * n);
  active = new Uint8Array(n);
  fixed = new Float32Array(3 * n);
  output = new Float32Array(3 * n);
  faces = new Uint32Array(3 * triangles);
  solidFaces = new Uint32Array(3 * triangles);
  solidRange = new Int32Array(4 * triangles);
  offsets = new Int32Array(n + 1);
  neighbors = new Int32Array(adjacencyLength);
  x = new Float64Array(3 * n);
  target = new Float64Array(3 * n);
  violating = new Uint8Array(n);
  depthOf = new Float64Array(n);
  wasViolating = new Uint8Array(n);
  weight = new Float64Array(n);
  hops = new Int32Array(n);
  inCollisionSet = new Uint8Array(n);
  diag = new Float64Array(n);
  scratch = new Float64Array(3 * n);
  residual = new Float64Array(3 * n);
  laplace = new Float64Array(3 * n);
  direction = new Float64Array(3 * n);
  product = new Float64Array(3 * n);
  queue = new Int32Array(n);
  rows = new Int32Array(n);
  checkList = new Int32Array(n);
  seen = new Int32Array(n);
  ring = new Int32Array(n);
  normals = new Float64Array(3 * n);
  cellStart = new Int32Array(MAX_CELLS + 1);
  cellFill = new Int32Array(MAX_CELLS);
  cellTriangles = new Int32Array(8 * triangles);
  range = new Int32Array(6 * triangles);
  stamp = new Int32Array(triangles);
  triangleData = new Float64Array(TRIANGLE_STRIDE * triangles);
  trianglesPtr = triangleData.dataStart;
}

export function freePtr(): usize { return free.dataStart; }
export function activePtr(): usize { return active.dataStart; }
export function fixedPtr(): usize { return fixed.dataStart; }
export function outputPtr(): usize { return output.dataStart; }
export function facesPtr(): usize { return faces.dataStart; }
export function solidFacesPtr(): usize { return solidFaces.dataStart; }
export function offsetsPtr(): usize { return offsets.dataStart; }
export function neighborsPtr(): usize { return neighbors.dataStart; }
export function rounds(): i32 { return statRounds; }
export function initialViolations(): i32 { return statInitial; }
export function finalViolations(): i32 { return statFinal; }
export function projected(): i32 { return statProjected; }
export function anchored(): i32 { return statAnchored; }
export function outside(): i32 { return statOutside; }
export function maxCollisionSet(): i32 { return statMaxCollision; }

function computeNormals(): void {
  for (let i = 0; i < 3 * n; i++) unchecked(normals[i] = 0);
  for (let f = 0; f < 3 * faceCount; f += 3) {
    const a = 3 * <i32>unchecked(faces[f]), b = 3 * <i32>unchecked(faces[f + 1]), c = 3 * <i32>unchecked(faces[f + 2]);
    const ax = <f64>unchecked(fixed[a]), ay = <f64>unchecked(fixed[a + 1]), az = <f64>unchecked(fixed[a + 2]);
    const ux = <f64>unchecked(fixed[b]) - ax, uy = <f64>unchecked(fixed[b + 1]) - ay, uz = <f64>unchecked(fixed[b + 2]) - az;
    const vx = <f64>unchecked(fixed[c]) - ax, vy = <f64>unchecked(fixed[c + 1]) - ay, vz = <f64>unchecked(fixed[c + 2]) - az;
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    unchecked(normals[a] += nx); unchecked(normals[a + 1] += ny); unchecked(normals[a + 2] += nz);
    unchecked(normals[b] += nx); unchecked(normals[b + 1] += ny); unchecked(normals[b + 2] += nz);
    unchecked(normals[c] += nx); unchecked(normals[c + 1] += ny); unchecked(normals[c + 2] += nz);
  }
  for (let v = 0; v < 3 * n; v += 3) {
    const l = Math.sqrt(unchecked(normals[v]) * unchecked(normals[v]) + unchecked(normals[v + 1]) * unchecked(normals[v + 1])
      + unchecked(normals[v + 2]) * unchecked(normals[v + 2]));
    if (l > 0) {
      unchecked(normals[v] /= l); unchecked(normals[v + 1] /= l); unchecked(normals[v + 2] /= l);
    }
  }
}

function cellRange(value: f64, origin: f64, size: f64, dim: i32): i32 {
  return min<i32>(dim - 1, max<i32>(0, <i32>Math.floor((value - origin) / size)));
}

/** The closest-point grid over the fixed layer: its origin, cell counts and cell size (the
 * grid globals, the cell grown by 1.5× until the cells fit MAX_CELLS) and each triangle's cell
 * range (range). Returns the triangle-in-cell entries it would hold, or -1 when an axis alone
 * exceeds MAX_AXIS_CELLS at the first size. Counted in floating point, as surfaceQuery.ts
 * counts: exact below 2^53, no 64-bit wrap for the huge first tries a tiny cell size gives.
 * Shared by the build and by the budget check between wrap-clearance rounds. */
function measureGrid(size0: f64, margin: f64): f64 {
  let lx = Infinity, ly = Infinity, lz = Infinity, hx = -Infinity, hy = -Infinity, hz = -Infinity;
  for (let i = 0; i < 3 * n; i += 3) {
    const px = <f64>unchecked(fixed[i]), py = <f64>unchecked(fixed[i + 1]), pz = <f64>unchecked(fixed[i + 2]);
    if (px < lx) lx = px; if (px > hx) hx = px;
    if (py < ly) ly = py; if (py > hy) hy = py;
    if (pz < lz) lz = pz; if (pz > hz) hz = pz;
  }
  originX = lx - margin; originY = ly - margin; originZ = lz - margin;
  let size = size0;
  let sx = Math.max(1, Math.ceil((hx + margin - originX) / size));
  let sy = Math.max(1, Math.ceil((hy + margin - originY) / size));
  let sz = Math.max(1, Math.ceil((hz + margin - originZ) / size));
  if (!(sx <= MAX_AXIS_CELLS && sy <= MAX_AXIS_CELLS && sz <= MAX_AXIS_CELLS)) return -1;
  while (sx * sy * sz > <f64>MAX_CELLS) {
    size *= 1.5;
    sx = Math.max(1, Math.ceil((hx + margin - originX) / size));
    sy = Math.max(1, Math.ceil((hy + margin - originY) / size));
    sz = Math.max(1, Math.ceil((hz + margin - originZ) / size));
  }
  dimX = <i32>sx; dimY = <i32>sy; dimZ = <i32>sz;
  cellSize = size;
  let entries: f64 = 0;
  for (let t = 0; t < faceCount; t++) {
    const a = 3 * <i32>unchecked(faces[3 * t]), b = 3 * <i32>unchecked(faces[3 * t + 1]), c = 3 * <i32>unchecked(faces[3 * t + 2]);
    for (let k = 0; k < 3; k++) {
      const p = <f64>unchecked(fixed[a + k]), q = <f64>unchecked(fixed[b + k]), r = <f64>unchecked(fixed[c + k]);
      const lo = min<f64>(min<f64>(p, q), r), hi = max<f64>(max<f64>(p, q), r);
      const origin = k == 0 ? originX : k == 1 ? originY : originZ;
      const dim = k == 0 ? dimX : k == 1 ? dimY : dimZ;
      unchecked(range[6 * t + k] = cellRange(lo, origin, size, dim));
      unchecked(range[6 * t + 3 + k] = cellRange(hi, origin, size, dim));
    }
    entries += <f64>(unchecked(range[6 * t + 3]) - unchecked(range[6 * t]) + 1) * <f64>(unchecked(range[6 * t + 4]) - unchecked(range[6 * t + 1]) + 1)
      * <f64>(unchecked(range[6 * t + 5]) - unchecked(range[6 * t + 2]) + 1);
  }
  return entries;
}

function buildGrid(size0: f64, margin: f64): void {
  // The counts below are 32-bit: checked before they could wrap.
  const entries = measureGrid(size0, margin);
  if (entries < 0 || entries > <f64>MAX_GRID_ENTRIES) abort('collision grid too large');
  const cells = dimX * dimY * dimZ;
  for (let c = 0; c <= cells; c++) unchecked(cellStart[c] = 0);
  for (let t = 0; t < faceCount; t++) {
    for (let z = unchecked(range[6 * t + 2]); z <= unchecked(range[6 * t + 5]); z++)
      for (let y = unchecked(range[6 * t + 1]); y <= unchecked(range[6 * t + 4]); y++)
        for (let xx = unchecked(range[6 * t]); xx <= unchecked(range[6 * t + 3]); xx++) unchecked(cellStart[(z * dimY + y) * dimX + xx + 1]++);
  }
  for (let c = 0; c < cells; c++) unchecked(cellStart[c + 1] += cellStart[c]);
  const total = unchecked(cellStart[cells]);
  if (total > cellTriangles.length) cellTriangles = new Int32Array(total);
  for (let c = 0; c < cells; c++) unchecked(cellFill[c] = cellStart[c]);
  for (let t = 0; t < faceCount; t++) {
    for (let z = unchecked(range[6 * t + 2]); z <= unchecked(range[6 * t + 5]); z++)
      for (let y = unchecked(range[6 * t + 1]); y <= unchecked(range[6 * t + 4]); y++)
        for (let xx = unchecked(range[6 * t]); xx <= unchecked(range[6 * t + 3]); xx++) {
          const cell = (z * dimY + y) * dimX + xx;
          unchecked(cellTriangles[cellFill[cell]] = t);
          unchecked(cellFill[cell]++);
        }
  }
  for (let t = 0; t < faceCount; t++) {
    unchecked(stamp[t] = -1);
    const a = 3 * <i32>unchecked(faces[3 * t]), b = 3 * <i32>unchecked(faces[3 * t + 1]), c = 3 * <i32>unchecked(faces[3 * t + 2]);
    const ax = <f64>unchecked(fixed[a]), ay = <f64>unchecked(fixed[a + 1]), az = <f64>unchecked(fixed[a + 2]);
    const abx = <f64>unchecked(fixed[b]) - ax, aby = <f64>unchecked(fixed[b + 1]) - ay, abz = <f64>unchecked(fixed[b + 2]) - az;
    const acx = <f64>unchecked(fixed[c]) - ax, acy = <f64>unchecked(fixed[c + 1]) - ay, acz = <f64>unchecked(fixed[c + 2]) - az;
    const o = trianglesPtr + (<usize>(TRIANGLE_STRIDE * t) << 3);
    store<f64>(o, ax); store<f64>(o, ay, 8); store<f64>(o, az, 16);
    store<f64>(o, abx, 24); store<f64>(o, aby, 32); store<f64>(o, abz, 40);
    store<f64>(o, acx, 48); store<f64>(o, acy, 56); store<f64>(o, acz, 64);
    store<f64>(o, abx * abx + aby * aby + abz * abz, 72);
    store<f64>(o, abx * acx + aby * acy + abz * acz, 80);
    store<f64>(o, acx * acx + acy * acy + acz * acz, 88);
    const nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
    const length = Math.sqrt(nx * nx + ny * ny + nz * nz);
    const inv: f64 = length > 0 ? 1 / length : 0;
    store<f64>(o, nx * inv, 96); store<f64>(o, ny * inv, 104); store<f64>(o, nz * inv, 112);
  }
  queryCount = 0;
}

/** Closest point on triangle t to p (Ericson 5.1.5, edge dot products precomputed):
 * weights into wU, wV, wW; returns the squared distance. */
function closestOnTriangle(px: f64, py: f64, pz: f64, t: i32): f64 {
  const o = trianglesPtr + (<usize>(TRIANGLE_STRIDE * t) << 3);
  const apx = px - load<f64>(o), apy = py - load<f64>(o, 8), apz = pz - load<f64>(o, 16);
  const abx = load<f64>(o, 24), aby = load<f64>(o, 32), abz = load<f64>(o, 40);
  const acx = load<f64>(o, 48), acy = load<f64>(o, 56), acz = load<f64>(o, 64);
  const d1 = abx * apx + aby * apy + abz * apz;
  const d2 = acx * apx + acy * apy + acz * apz;
  let u: f64 = 1, v: f64 = 0, w: f64 = 0, inside: f64 = 0;
  if (d1 <= 0 && d2 <= 0) {
    u = 1; v = 0; w = 0;
  } else {
    const d3 = d1 - load<f64>(o, 72);
    const d4 = d2 - load<f64>(o, 80);
    const d5 = d1 - load<f64>(o, 80);
    const d6 = d2 - load<f64>(o, 88);
    const vc = d1 * d4 - d3 * d2;
    const vb = d5 * d2 - d1 * d6;
    const va = d3 * d6 - d5 * d4;
    if (d3 >= 0 && d4 <= d3) {
      u = 0; v = 1; w = 0;
    } else if (d6 >= 0 && d5 <= d6) {
      u = 0; v = 0; w = 1;
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      const k = d1 / (d1 - d3);
      u = 1 - k; v = k; w = 0;
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      const k = d2 / (d2 - d6);
      u = 1 - k; v = 0; w = k;
    } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
      const k = (d4 - d3) / (d4 - d3 + (d5 - d6));
      u = 0; v = 1 - k; w = k;
    } else {
      const denominator = 1 / (va + vb + vc);
      v = vb * denominator;
      w = vc * denominator;
      u = 1 - v - w;
      inside = 1;
    }
  }
  wU = u; wV = v; wW = w; wInside = inside;
  const qx = v * abx + w * acx - apx, qy = v * aby + w * acy - apy, qz = v * abz + w * acz - apz;
  return qx * qx + qy * qy + qz * qz;
}

function closestSurfacePoint(px: f64, py: f64, pz: f64, radius: f64): void {
  const cs = cellStart.dataStart, ct = cellTriangles.dataStart, st = stamp.dataStart;
  const query = queryCount++;
  let best = radius * radius;
  let bestTriangle = -1;
  let bu: f64 = 0, bv: f64 = 0, bw: f64 = 0, bInside: f64 = 0;
  const cx = <i32>Math.floor((px - originX) / cellSize), cy = <i32>Math.floor((py - originY) / cellSize), cz = <i32>Math.floor((pz - originZ) / cellSize);
  const reach = max<i32>(max<i32>(max<i32>(cx, dimX - 1 - cx), max<i32>(cy, dimY - 1 - cy)), max<i32>(cz, dimZ - 1 - cz));
  const rings = <i32>Math.min(Math.ceil(radius / cellSize), <f64>max<i32>(0, reach));
  for (let ring = 0; ring <= rings; ring++) {
    const near = <f64>(ring - 1) * cellSize;
    if (ring > 1 && near * near >= best) break;
    const zEnd = min<i32>(dimZ - 1, cz + ring), yEnd = min<i32>(dimY - 1, cy + ring), xEnd = min<i32>(dimX - 1, cx + ring);
    for (let z = max<i32>(0, cz - ring); z <= zEnd; z++) {
      const dz = max<f64>(max<f64>(originZ + <f64>z * cellSize - pz, pz - (originZ + <f64>(z + 1) * cellSize)), 0);
      const zShell = z == cz - ring || z == cz + ring;
      for (let y = max<i32>(0, cy - ring); y <= yEnd; y++) {
        const dy = max<f64>(max<f64>(originY + <f64>y * cellSize - py, py - (originY + <f64>(y + 1) * cellSize)), 0);
        const step = zShell || y == cy - ring || y == cy + ring ? 1 : 2 * ring;
        for (let xx = step == 1 ? max<i32>(0, cx - ring) : cx - ring; xx <= xEnd; xx += step) {
          if (xx < 0) continue;
          const dx = max<f64>(max<f64>(originX + <f64>xx * cellSize - px, px - (originX + <f64>(xx + 1) * cellSize)), 0);
          if (dx * dx + dy * dy + dz * dz >= best) continue;
          const cell = (z * dimY + y) * dimX + xx;
          const end = ldi(cs, cell + 1);
          for (let k = ldi(cs, cell); k < end; k++) {
            const t = ldi(ct, k);
            if (ldi(st, t) == query) continue;
            sti(st, t, query);
            const d = closestOnTriangle(px, py, pz, t);
            if (d < best) {
              best = d;
              bestTriangle = t;
              bu = wU; bv = wV; bw = wW; bInside = wInside;
            }
          }
        }
      }
    }
  }
  qFound = bestTriangle >= 0;
  qTriangle = bestTriangle;
  if (!qFound) return;
  qDist = Math.sqrt(best);
  const a = 3 * <i32>unchecked(faces[3 * bestTriangle]), b = 3 * <i32>unchecked(faces[3 * bestTriangle + 1]), c = 3 * <i32>unchecked(faces[3 * bestTriangle + 2]);
  let nx = bu * unchecked(normals[a]) + bv * unchecked(normals[b]) + bw * unchecked(normals[c]);
  let ny = bu * unchecked(normals[a + 1]) + bv * unchecked(normals[b + 1]) + bw * unchecked(normals[c + 1]);
  let nz = bu * unchecked(normals[a + 2]) + bv * unchecked(normals[b + 2]) + bw * unchecked(normals[c + 2]);
  if (bInside != 0) {
    const o = trianglesPtr + (<usize>(TRIANGLE_STRIDE * bestTriangle) << 3);
    nx = load<f64>(o, 96); ny = load<f64>(o, 104); nz = load<f64>(o, 112);
  }
  let length = Math.sqrt(nx * nx + ny * ny + nz * nz);
  if (length == 0) length = 1;
  qNx = nx / length; qNy = ny / length; qNz = nz / length;
  qPx = bu * <f64>unchecked(fixed[a]) + bv * <f64>unchecked(fixed[b]) + bw * <f64>unchecked(fixed[c]);
  qPy = bu * <f64>unchecked(fixed[a + 1]) + bv * <f64>unchecked(fixed[b + 1]) + bw * <f64>unchecked(fixed[c + 1]);
  qPz = bu * <f64>unchecked(fixed[a + 2]) + bv * <f64>unchecked(fixed[b + 2]) + bw * <f64>unchecked(fixed[c + 2]);
}

// `radius`: how far the closest-point search reaches for a vertex on the required side; the
// JS side passes the margin (src/postprocess/clearance.ts does the same test in TypeScript).
function check(count: i32, side: f64, margin: f64, tolerance: f64, radius: f64): void {
  for (let k = 0; k < count; k++) {
    const i = unchecked(checkList[k]);
    unchecked(violating[i] = 0);
    if (!unchecked(active[i])) continue;
    const px = unchecked(x[3 * i]), py = unchecked(x[3 * i + 1]), pz = unchecked(x[3 * i + 2]);
    const wrongSide = isInside(px, py, pz) != (side > 0);
    closestSurfacePoint(px, py, pz, radius);
    if (!qFound) {
      if (!wrongSide) continue;
      closestSurfacePoint(px, py, pz, Infinity);
      if (!qFound) continue;
    }
    const depth = wrongSide ? -qDist : qDist;
    unchecked(depthOf[i] = depth);
    if (depth >= margin - tolerance) continue;
    unchecked(violating[i] = 1);
    let ux = -side * qNx, uy = -side * qNy, uz = -side * qNz;
    if (qDist > 1e-9) {
      const s = (wrongSide ? 1.0 : -1.0) / qDist;
      ux = s * (qPx - px); uy = s * (qPy - py); uz = s * (qPz - pz);
    }
    unchecked(target[3 * i] = qPx + margin * ux);
    unchecked(target[3 * i + 1] = qPy + margin * uy);
    unchecked(target[3 * i + 2] = qPz + margin * uz);
  }
}

// The inside test of src/postprocess/containment.ts: per ray axis a 2D grid (the plane across
// the ray) of the solid's triangles, winding numbers along three axis rays, a 2-of-3 vote.
const NUDGE_U: f64 = 3.1415926e-7;
const NUDGE_V: f64 = 2.7182818e-7;
let solidRange = new Int32Array(0);
const axisStart: Int32Array[] = [new Int32Array(0), new Int32Array(0), new Int32Array(0)];
const axisTriangles: Int32Array[] = [new Int32Array(0), new Int32Array(0), new Int32Array(0)];
const axisOriginU = new Float64Array(3), axisOriginV = new Float64Array(3);
const axisDimU = new Int32Array(3), axisDimV = new Int32Array(3);
let solidCell: f64 = 0.005;

/** The inside-test grid of `axis` over the fixed layer: its origin and cell counts (the
 * axisGrid* globals) and each solid triangle's cell range (solidRange). Returns the
 * triangle-in-cell entries it would hold, or -1 when its cells alone exceed MAX_GRID_CELLS;
 * counts are taken in f64 first, so a 32-bit count cannot wrap before it is checked. Shared by
 * the build and by the budget check between wrap-clearance rounds, so both size it alike. */
let axisGridLoU: f64 = 0, axisGridLoV: f64 = 0, axisGridDimU: i32 = 1, axisGridDimV: i32 = 1;
function measureAxisGrid(axis: i32): f64 {
  const u = (axis + 1) % 3, v = (axis + 2) % 3;
  let loU = Infinity, loV = Infinity, hiU = -Infinity, hiV = -Infinity;
  for (let i = 0; i < 3 * n; i += 3) {
    loU = Math.min(loU, <f64>unchecked(fixed[i + u])); hiU = Math.max(hiU, <f64>unchecked(fixed[i + u]));
    loV = Math.min(loV, <f64>unchecked(fixed[i + v])); hiV = Math.max(hiV, <f64>unchecked(fixed[i + v]));
  }
  const spanU = Math.max(1, Math.ceil((hiU - loU) / solidCell) + 1);
  const spanV = Math.max(1, Math.ceil((hiV - loV) / solidCell) + 1);
  if (!(spanU * spanV <= MAX_GRID_CELLS)) return -1;
  const dimU = <i32>spanU, dimV = <i32>spanV;
  axisGridLoU = loU; axisGridLoV = loV; axisGridDimU = dimU; axisGridDimV = dimV;
  let entries: f64 = 0;
  for (let t = 0; t < solidCount; t++) {
    let minU = Infinity, maxU = -Infinity, minV = Infinity, maxV = -Infinity;
    for (let k = 0; k < 3; k++) {
      const p = 3 * <i32>unchecked(solidFaces[3 * t + k]);
      minU = Math.min(minU, <f64>unchecked(fixed[p + u])); maxU = Math.max(maxU, <f64>unchecked(fixed[p + u]));
      minV = Math.min(minV, <f64>unchecked(fixed[p + v])); maxV = Math.max(maxV, <f64>unchecked(fixed[p + v]));
    }
    const r = 4 * t;
    unchecked(solidRange[r] = <i32>Math.floor((minU - loU) / solidCell));
    unchecked(solidRange[r + 1] = min<i32>(dimU - 1, <i32>Math.floor((maxU - loU) / solidCell)));
    unchecked(solidRange[r + 2] = <i32>Math.floor((minV - loV) / solidCell));
    unchecked(solidRange[r + 3] = min<i32>(dimV - 1, <i32>Math.floor((maxV - loV) / solidCell)));
    entries += <f64>max<i32>(0, unchecked(solidRange[r + 1]) - unchecked(solidRange[r]) + 1)
      * <f64>max<i32>(0, unchecked(solidRange[r + 3]) - unchecked(solidRange[r + 2]) + 1);
  }
  return entries;
}

function buildAxisGrid(axis: i32): void {
  const entries = measureAxisGrid(axis);
  if (entries < 0 || entries > <f64>MAX_GRID_ENTRIES) abort('inside-test grid too large');
  const loU = axisGridLoU, loV = axisGridLoV, dimU = axisGridDimU, dimV = axisGridDimV;
  const cells = dimU * dimV;
  if (unchecked(axisStart[axis]).length < cells + 1) unchecked(axisStart[axis] = new Int32Array(cells + 1));
  const start = unchecked(axisStart[axis]);
  for (let c = 0; c <= cells; c++) unchecked(start[c] = 0);
  for (let t = 0; t < solidCount; t++) {
    const r = 4 * t;
    for (let b = unchecked(solidRange[r + 2]); b <= unchecked(solidRange[r + 3]); b++)
      for (let a = unchecked(solidRange[r]); a <= unchecked(solidRange[r + 1]); a++) unchecked(start[b * dimU + a + 1]++);
  }
  for (let c = 0; c < cells; c++) unchecked(start[c + 1] += start[c]);
  const total = unchecked(start[cells]);
  if (unchecked(axisTriangles[axis]).length < total) unchecked(axisTriangles[axis] = new Int32Array(total));
  const list = unchecked(axisTriangles[axis]);
  if (cellFill.length < cells) cellFill = new Int32Array(cells);
  for (let c = 0; c < cells; c++) unchecked(cellFill[c] = start[c]);
  for (let t = 0; t < solidCount; t++) {
    const r = 4 * t;
    for (let b = unchecked(solidRange[r + 2]); b <= unchecked(solidRange[r + 3]); b++)
      for (let a = unchecked(solidRange[r]); a <= unchecked(solidRange[r + 1]); a++) {
        const cell = b * dimU + a;
        unchecked(list[cellFill[cell]] = t);
        unchecked(cellFill[cell]++);
      }
  }
  unchecked(axisOriginU[axis] = loU); unchecked(axisOriginV[axis] = loV);
  unchecked(axisDimU[axis] = dimU); unchecked(axisDimV[axis] = dimV);
}

function winding(axis: i32, pu: f64, pv: f64, pa: f64): i32 {
  const u = (axis + 1) % 3, v = (axis + 2) % 3;
  const a = <i32>Math.floor((pu - unchecked(axisOriginU[axis])) / solidCell), b = <i32>Math.floor((pv - unchecked(axisOriginV[axis])) / solidCell);
  const dimU = unchecked(axisDimU[axis]);
  if (a < 0 || b < 0 || a >= dimU || b >= unchecked(axisDimV[axis])) return 0;
  const cell = b * dimU + a;
  const start = unchecked(axisStart[axis]), list = unchecked(axisTriangles[axis]);
  let count = 0;
  const end = unchecked(start[cell + 1]);
  for (let k = unchecked(start[cell]); k < end; k++) {
    const t = unchecked(list[k]);
    const i0 = 3 * <i32>unchecked(solidFaces[3 * t]), i1 = 3 * <i32>unchecked(solidFaces[3 * t + 1]), i2 = 3 * <i32>unchecked(solidFaces[3 * t + 2]);
    const u0 = <f64>unchecked(fixed[i0 + u]) - pu, v0 = <f64>unchecked(fixed[i0 + v]) - pv;
    const u1 = <f64>unchecked(fixed[i1 + u]) - pu, v1 = <f64>unchecked(fixed[i1 + v]) - pv;
    const u2 = <f64>unchecked(fixed[i2 + u]) - pu, v2 = <f64>unchecked(fixed[i2 + v]) - pv;
    const w0 = u1 * v2 - u2 * v1, w1 = u2 * v0 - u0 * v2, w2 = u0 * v1 - u1 * v0;
    const facing = w0 > 0 && w1 > 0 && w2 > 0 ? 1 : w0 < 0 && w1 < 0 && w2 < 0 ? -1 : 0;
    if (facing == 0) continue;
    const hit = (w0 * <f64>unchecked(fixed[i0 + axis]) + w1 * <f64>unchecked(fixed[i1 + axis]) + w2 * <f64>unchecked(fixed[i2 + axis])) / (w0 + w1 + w2);
    if (hit > pa) count += facing;
  }
  return count;
}

function isInside(px: f64, py: f64, pz: f64): bool {
  let votes = 0;
  if (winding(0, py + NUDGE_U, pz + NUDGE_V, px) != 0) votes++;
  if (winding(1, pz + NUDGE_U, px + NUDGE_V, py) != 0) votes++;
  if (votes == 0) return false;
  if (winding(2, px + NUDGE_U, py + NUDGE_V, pz) != 0) votes++;
  return votes >= 2;
}

/** 2 when vertex i is clear, 1 when it is at least on the required side, else 0. */
function score(i: i32): i32 {
  return unchecked(violating[i]) == 0 ? 2 : unchecked(depthOf[i]) > 0 ? 1 : 0;
}

/** Tries a position for vertex i; keeps it when it scores higher than the position now. */
function tryCandidate(i: i32, cx: f64, cy: f64, cz: f64, side: f64, margin: f64, tolerance: f64, radius: f64): void {
  const before = score(i);
  const px = unchecked(x[3 * i]), py = unchecked(x[3 * i + 1]), pz = unchecked(x[3 * i + 2]);
  unchecked(x[3 * i] = cx); unchecked(x[3 * i + 1] = cy); unchecked(x[3 * i + 2] = cz);
  unchecked(checkList[0] = i);
  check(1, side, margin, tolerance, radius);
  if (score(i) > before) return;
  unchecked(x[3 * i] = px); unchecked(x[3 * i + 1] = py); unchecked(x[3 * i + 2] = pz);
  check(1, side, margin, tolerance, radius);
}

/** (Lv)_i = v_i − mean of the neighbours, for the listed rows. */
function applyLaplacian(v: Float64Array, rowCount: i32, out: Float64Array): void {
  const vp = v.dataStart, op = out.dataStart, rp = rows.dataStart, offs = offsets.dataStart, nb = neighbors.dataStart;
  for (let k = 0; k < rowCount; k++) {
    const i = ldi(rp, k);
    const begin = ldi(offs, i), end = ldi(offs, i + 1);
    let sx: f64 = 0, sy: f64 = 0, sz: f64 = 0;
    for (let e = begin; e < end; e++) {
      const j = 3 * ldi(nb, e);
      sx += ldf(vp, j); sy += ldf(vp, j + 1); sz += ldf(vp, j + 2);
    }
    const inv: f64 = end > begin ? 1 / <f64>(end - begin) : 0;
    stf(op, 3 * i, ldf(vp, 3 * i) - sx * inv);
    stf(op, 3 * i + 1, ldf(vp, 3 * i + 1) - sy * inv);
    stf(op, 3 * i + 2, ldf(vp, 3 * i + 2) - sz * inv);
  }
}

/** (Lᵀr)_j = r_j − Σ_{i∈N(j)} r_i / deg_i, for the unknowns. */
function applyTranspose(r: Float64Array, count: i32, out: Float64Array): void {
  const rp2 = r.dataStart, op = out.dataStart, rp = rows.dataStart, offs = offsets.dataStart, nb = neighbors.dataStart;
  for (let k = 0; k < count; k++) {
    const j = ldi(rp, k);
    let sx: f64 = 0, sy: f64 = 0, sz: f64 = 0;
    const end = ldi(offs, j + 1);
    for (let e = ldi(offs, j); e < end; e++) {
      const i = ldi(nb, e);
      const inv = 1 / <f64>(ldi(offs, i + 1) - ldi(offs, i));
      sx += ldf(rp2, 3 * i) * inv; sy += ldf(rp2, 3 * i + 1) * inv; sz += ldf(rp2, 3 * i + 2) * inv;
    }
    stf(op, 3 * j, ldf(rp2, 3 * j) - sx);
    stf(op, 3 * j + 1, ldf(rp2, 3 * j + 1) - sy);
    stf(op, 3 * j + 2, ldf(rp2, 3 * j + 2) - sz);
  }
}

/** Appends v's unvisited neighbours to the queue, one hop further; returns the queue's length. */
function enqueueNeighbours(v: i32, count: i32): i32 {
  const hop = unchecked(hops[v]);
  const end = unchecked(offsets[v + 1]);
  for (let e = unchecked(offsets[v]); e < end; e++) {
    const u = unchecked(neighbors[e]);
    if (unchecked(hops[u]) < 0) {
      unchecked(hops[u] = hop + 1);
      unchecked(queue[count++] = u);
    }
  }
  return count;
}

/** Moves `free` off `fixed` (see src/postprocess/pushOut.ts); result in `output`. The fixed
 * surface is the first `triangleCount` triangles written at facesPtr. */
export function pushOut(side: f64, margin: f64, tolerance: f64, collisionWeight: f64, closeWeight: f64, maxRounds: i32,
  radius: f64, cellSize0: f64, cgIterations: i32, cgTolerance: f64, triangleCount: i32, solidTriangleCount: i32, containmentCell: f64,
  reuseFixed: i32): void {
  faceCount = triangleCount;
  solidCount = solidTriangleCount;
  solidCell = containmentCell;
  // The fixed layer's normals and grids depend on it alone: kept when the caller wrote the
  // same layer as last time (a fixed wrap across soft-tissue edits).
  if (!reuseFixed) {
    computeNormals();
    buildGrid(cellSize0, radius);
    buildAxisGrid(0); buildAxisGrid(1); buildAxisGrid(2);
  }
  for (let i = 0; i < 3 * n; i++) {
    unchecked(x[i] = <f64>free[i]);
    unchecked(scratch[i] = 0);
    unchecked(direction[i] = 0);
  }
  for (let i = 0; i < n; i++) {
    unchecked(violating[i] = 0);
    unchecked(wasViolating[i] = 0);
    unchecked(weight[i] = 1);
    unchecked(hops[i] = -1);
    unchecked(inCollisionSet[i] = 0);
    unchecked(checkList[i] = i);
  }
  let checkCount = n;
  statRounds = 0; statInitial = 0; statFinal = 0; statProjected = 0; statAnchored = 0; statOutside = 0; statMaxCollision = 0;
  for (let round = 0; ; round++) {
    check(checkCount, side, margin, tolerance, radius);
    let violators = 0;
    for (let i = 0; i < n; i++) if (unchecked(violating[i])) unchecked(queue[violators++] = i);
    if (round == 0) statInitial = violators;
    statFinal = violators;
    if (violators == 0) break;
    if (round == maxRounds) {
      let left = violators;
      for (let pass = 0; pass < PROJECTION_PASSES && left > 0; pass++) {
        for (let k = 0; k < left; k++) {
          const i = 3 * unchecked(queue[k]);
          unchecked(x[i] = target[i]); unchecked(x[i + 1] = target[i + 1]); unchecked(x[i + 2] = target[i + 2]);
        }
        statProjected += left;
        for (let k = 0; k < left; k++) unchecked(checkList[k] = queue[k]);
        check(left, side, margin, tolerance, radius);
        const count = left;
        left = 0;
        for (let k = 0; k < count; k++) {
          const i = unchecked(checkList[k]);
          if (unchecked(violating[i])) unchecked(queue[left++] = i);
        }
      }
      // Last resort (see pushOut.ts): the partner vertex on the fixed layer a few margins into
      // the required side, the mean of the clear neighbours, the nearest clear vertex.
      for (let k = 0; k < left; k++) {
        const i = unchecked(queue[k]);
        const nx = unchecked(normals[3 * i]), ny = unchecked(normals[3 * i + 1]), nz = unchecked(normals[3 * i + 2]);
        if (nx == 0 && ny == 0 && nz == 0) continue;
        for (let step = 0; step < ANCHOR_STEPS && score(i) < 2; step++) {
          const m = -side * margin * <f64>(1 << step);
          tryCandidate(i, <f64>unchecked(fixed[3 * i]) + m * nx, <f64>unchecked(fixed[3 * i + 1]) + m * ny,
            <f64>unchecked(fixed[3 * i + 2]) + m * nz, side, margin, tolerance, radius);
        }
      }
      for (let pass = 0; pass < NEIGHBOR_PASSES; pass++) {
        let kept = 0;
        for (let k = 0; k < left; k++) {
          const i = unchecked(queue[k]);
          if (score(i) < 2) {
            let sx: f64 = 0, sy: f64 = 0, sz: f64 = 0, count = 0;
            const end = unchecked(offsets[i + 1]);
            for (let e = unchecked(offsets[i]); e < end; e++) {
              const j = unchecked(neighbors[e]);
              if (!unchecked(active[j]) || unchecked(violating[j])) continue;
              sx += unchecked(x[3 * j]); sy += unchecked(x[3 * j + 1]); sz += unchecked(x[3 * j + 2]);
              count++;
            }
            if (count > 0) tryCandidate(i, sx / <f64>count, sy / <f64>count, sz / <f64>count, side, margin, tolerance, radius);
          }
          if (score(i) == 2) statAnchored++;
          else unchecked(queue[kept++] = i);
        }
        left = kept;
      }
      if (left > 0) {
        for (let v = 0; v < n; v++) unchecked(seen[v] = -1);
        let kept = 0;
        for (let k = 0; k < left; k++) {
          const i = unchecked(queue[k]);
          let found = -1;
          let size = 1;
          unchecked(ring[0] = i);
          unchecked(seen[i] = k);
          for (let head = 0; head < size && found < 0; head++) {
            const v = unchecked(ring[head]);
            const end = unchecked(offsets[v + 1]);
            for (let e = unchecked(offsets[v]); e < end; e++) {
              const j = unchecked(neighbors[e]);
              if (unchecked(seen[j]) == k) continue;
              unchecked(seen[j] = k);
              if (unchecked(active[j]) && !unchecked(violating[j])) {
                found = j;
                break;
              }
              unchecked(ring[size++] = j);
            }
          }
          if (found >= 0) tryCandidate(i, unchecked(x[3 * found]), unchecked(x[3 * found + 1]), unchecked(x[3 * found + 2]),
            side, margin, tolerance, radius);
          if (score(i) == 2) statAnchored++;
          else unchecked(queue[kept++] = i);
        }
        left = kept;
      }
      statFinal = left;
      for (let k = 0; k < left; k++) if (unchecked(depthOf[queue[k]]) < 0) statOutside++;
      break;
    }
    statRounds = round + 1;
    for (let k = 0; k < violators; k++) {
      const i = unchecked(queue[k]);
      if (unchecked(wasViolating[i])) unchecked(weight[i] += 1);
    }
    for (let i = 0; i < n; i++) unchecked(wasViolating[i] = violating[i]);

    // The violators' rings up to COLLISION_HOPS join the collision set, which only grows; then
    // the band of BAND_RINGS rings around it and one more ring of Laplacian rows.
    let count = violators;
    for (let k = 0; k < count; k++) unchecked(hops[queue[k]] = 0);
    for (let head = 0; head < count; head++) {
      const v = unchecked(queue[head]);
      unchecked(inCollisionSet[v] = 1);
      if (unchecked(hops[v]) < COLLISION_HOPS) count = enqueueNeighbours(v, count);
    }
    for (let k = 0; k < count; k++) unchecked(hops[queue[k]] = -1);
    count = 0;
    for (let i = 0; i < n; i++) {
      if (!unchecked(inCollisionSet[i])) continue;
      unchecked(hops[i] = 0);
      unchecked(queue[count++] = i);
    }
    const collisionCount = count;
    let unknownCount = 0;
    for (let head = 0; head < count; head++) {
      const v = unchecked(queue[head]);
      if (unchecked(hops[v]) > BAND_RINGS) continue;
      unknownCount = head + 1;
      count = enqueueNeighbours(v, count);
    }
    const rowCount = count;
    statMaxCollision = max<i32>(statMaxCollision, collisionCount);
    for (let k = 0; k < rowCount; k++) unchecked(rows[k] = queue[k]);

    let rr0: f64 = 0, rr1: f64 = 0, rr2: f64 = 0;
    for (let k = 0; k < unknownCount; k++) {
      const i = unchecked(rows[k]);
      let d: f64 = 0;
      let tx = unchecked(x[3 * i]), ty = unchecked(x[3 * i + 1]), tz = unchecked(x[3 * i + 2]);
      if (unchecked(violating[i])) {
        d = collisionWeight * unchecked(weight[i]);
        tx = unchecked(target[3 * i]); ty = unchecked(target[3 * i + 1]); tz = unchecked(target[3 * i + 2]);
      } else if (!unchecked(inCollisionSet[i])) {
        d = closeWeight;
        tx = <f64>unchecked(free[3 * i]); ty = <f64>unchecked(free[3 * i + 1]); tz = <f64>unchecked(free[3 * i + 2]);
      }
      unchecked(diag[i] = d);
      const r0 = d * (tx - unchecked(x[3 * i])), r1 = d * (ty - unchecked(x[3 * i + 1])), r2 = d * (tz - unchecked(x[3 * i + 2]));
      unchecked(residual[3 * i] = r0); unchecked(residual[3 * i + 1] = r1); unchecked(residual[3 * i + 2] = r2);
      unchecked(direction[3 * i] = r0); unchecked(direction[3 * i + 1] = r1); unchecked(direction[3 * i + 2] = r2);
      rr0 += r0 * r0; rr1 += r1 * r1; rr2 += r2 * r2;
    }
    const bb0 = rr0, bb1 = rr1, bb2 = rr2;
    for (let iteration = 0; iteration < cgIterations; iteration++) {
      if (rr0 <= cgTolerance * bb0 && rr1 <= cgTolerance * bb1 && rr2 <= cgTolerance * bb2) break;
      applyLaplacian(direction, rowCount, laplace);
      applyTranspose(laplace, unknownCount, product);
      let pap0: f64 = 0, pap1: f64 = 0, pap2: f64 = 0;
      for (let k = 0; k < unknownCount; k++) {
        const i = unchecked(rows[k]);
        const d = unchecked(diag[i]);
        unchecked(product[3 * i] += d * direction[3 * i]);
        pap0 += unchecked(direction[3 * i]) * unchecked(product[3 * i]);
        unchecked(product[3 * i + 1] += d * direction[3 * i + 1]);
        pap1 += unchecked(direction[3 * i + 1]) * unchecked(product[3 * i + 1]);
        unchecked(product[3 * i + 2] += d * direction[3 * i + 2]);
        pap2 += unchecked(direction[3 * i + 2]) * unchecked(product[3 * i + 2]);
      }
      for (let a = 0; a < 3; a++) {
        const rr = a == 0 ? rr0 : a == 1 ? rr1 : rr2;
        const pap = a == 0 ? pap0 : a == 1 ? pap1 : pap2;
        const alpha: f64 = pap > 0 ? rr / pap : 0;
        let next: f64 = 0;
        const sp = scratch.dataStart, dp = direction.dataStart, rsp = residual.dataStart, pp = product.dataStart, rp = rows.dataStart;
        for (let k = 0; k < unknownCount; k++) {
          const i = 3 * ldi(rp, k) + a;
          stf(sp, i, ldf(sp, i) + alpha * ldf(dp, i));
          const ri = ldf(rsp, i) - alpha * ldf(pp, i);
          stf(rsp, i, ri);
          next += ri * ri;
        }
        const beta: f64 = rr > 0 ? next / rr : 0;
        for (let k = 0; k < unknownCount; k++) {
          const i = 3 * ldi(rp, k) + a;
          stf(dp, i, ldf(rsp, i) + beta * ldf(dp, i));
        }
        if (a == 0) rr0 = next; else if (a == 1) rr1 = next; else rr2 = next;
      }
    }
    for (let k = 0; k < unknownCount; k++) {
      const i = 3 * unchecked(rows[k]);
      unchecked(x[i] += scratch[i]); unchecked(x[i + 1] += scratch[i + 1]); unchecked(x[i + 2] += scratch[i + 2]);
    }
    for (let k = 0; k < rowCount; k++) {
      const i = unchecked(rows[k]);
      unchecked(hops[i] = -1);
      for (let a = 0; a < 3; a++) {
        unchecked(scratch[3 * i + a] = 0);
        unchecked(direction[3 * i + a] = 0);
      }
    }
    for (let k = 0; k < unknownCount; k++) unchecked(checkList[k] = rows[k]);
    checkCount = unknownCount;
  }
  for (let i = 0; i < 3 * n; i++) unchecked(output[i] = <f32>x[i]);
}

/** The smoothstep taper w(k) of `spreadFactor` in src/postprocess/wrapClearance.ts. */
function spreadWeight(k: i32, rings: i32): f64 {
  const t = <f64>k / <f64>(rings + 1);
  return 1 - t * t * (3 - 2 * t);
}

/** `spreadMoves` of src/postprocess/wrapClearance.ts over diag (how far each skin vertex must
 * move) and scratch (its move), with `ring` marking each vertex's ring (0: seed, −1: none). */
function spreadMoves(rings: i32): void {
  for (let v = 0; v < n; v++) unchecked(ring[v] = unchecked(diag[v]) > 0 ? 0 : -1);
  for (let r = 1; r <= rings; r++) {
    const factor = spreadWeight(r, rings) / spreadWeight(r - 1, rings);
    for (let v = 0; v < n; v++) {
      if (unchecked(ring[v]) != -1) continue;
      let count = 0;
      let sx: f64 = 0, sy: f64 = 0, sz: f64 = 0;
      for (let k = unchecked(offsets[v]); k < unchecked(offsets[v + 1]); k++) {
        const u = unchecked(neighbors[k]);
        if (unchecked(ring[u]) != r - 1) continue;
        count++;
        sx += unchecked(scratch[3 * u]); sy += unchecked(scratch[3 * u + 1]); sz += unchecked(scratch[3 * u + 2]);
      }
      if (count == 0) continue;
      const f = factor / <f64>count;
      const mx = f * sx, my = f * sy, mz = f * sz;
      unchecked(scratch[3 * v] = mx); unchecked(scratch[3 * v + 1] = my); unchecked(scratch[3 * v + 2] = mz);
      unchecked(diag[v] = Math.sqrt(mx * mx + my * my + mz * mz));
      unchecked(ring[v] = r);
    }
  }
}

/** `checkMovedSkin` of src/postprocess/collisionInput.ts (finite coordinates, and its
 * `gridProblem`: the grids sized as buildGrid and buildAxisGrid size them, to the cell) on the
 * layer at fixedPtr: true when its grids fit the limits. The JS side runs those checks before a
 * call; the wrap clearance runs this one on the skin it moved, where the oracle runs its own. */
function gridBudgetOk(cellSize0: f64, margin: f64): bool {
  for (let i = 0; i < 3 * n; i++) {
    const value = <f64>unchecked(fixed[i]);
    if (value - value != 0) return false;
  }
  const entries = measureGrid(cellSize0, margin);
  if (entries < 0 || entries > <f64>MAX_GRID_ENTRIES) return false;
  for (let axis = 0; axis < 3; axis++) {
    const entries = measureAxisGrid(axis);
    if (entries < 0 || entries > <f64>MAX_GRID_ENTRIES) return false;
  }
  return true;
}

/** The wrap side of a soft-tissue edit, the build of src/postprocess/wrapClearance.ts (its
 * oracle): the skin, written at fixedPtr over the closed triangulation at facesPtr (and the
 * same at solidFacesPtr), moves until no active wrap vertex (at freePtr) lies outside it or
 * within the margin; the wrap stays. The skin's grids are rebuilt each round, since it moves.
 * Result in `output`; rounds() and the violation counts as for the push-out. Returns 0, or the
 * round at which the moved skin outgrew its grids' limits (`gridBudgetOk`; the oracle throws
 * there), with `output` left unwritten. */
export function clearSkinOverWrap(margin: f64, tolerance: f64, cellSize0: f64, triangleCount: i32, containmentCell: f64,
  marginRounds: i32, outsideRounds: i32, spreadRings: i32): i32 {
  faceCount = triangleCount;
  solidCount = triangleCount;
  solidCell = containmentCell;
  statRounds = 0; statInitial = 0; statFinal = 0; statProjected = 0; statAnchored = 0; statOutside = 0; statMaxCollision = 0;
  // diag holds how far each skin vertex must move, scratch its move.
  for (let round = 0; ; round++) {
    if (round > 0 && !gridBudgetOk(cellSize0, margin)) return round;
    computeNormals();
    buildGrid(cellSize0, margin);
    buildAxisGrid(0); buildAxisGrid(1); buildAxisGrid(2);
    for (let v = 0; v < n; v++) unchecked(diag[v] = 0);
    let violators = 0, outside = 0;
    for (let j = 0; j < n; j++) {
      if (!unchecked(active[j])) continue;
      const px = <f64>unchecked(free[3 * j]), py = <f64>unchecked(free[3 * j + 1]), pz = <f64>unchecked(free[3 * j + 2]);
      const wrongSide = !isInside(px, py, pz);
      closestSurfacePoint(px, py, pz, margin);
      if (!qFound && wrongSide) closestSurfacePoint(px, py, pz, Infinity);
      if (!qFound) continue;
      const depth = wrongSide ? -qDist : qDist;
      if (depth >= margin - tolerance) continue;
      violators++;
      if (depth < 0) outside++;
      // u leads the wrap vertex beneath the skin; the skin moves against it.
      let ux = -qNx, uy = -qNy, uz = -qNz;
      if (qDist > 1e-9) {
        const s = (wrongSide ? 1.0 : -1.0) / qDist;
        ux = s * (qPx - px); uy = s * (qPy - py); uz = s * (qPz - pz);
      }
      const mx = -ux, my = -uy, mz = -uz;
      const amount = margin - depth;
      for (let k = 0; k < 3; k++) {
        const v = <i32>unchecked(faces[3 * qTriangle + k]);
        if (amount <= unchecked(diag[v])) continue;
        unchecked(diag[v] = amount);
        const nx = unchecked(normals[3 * v]), ny = unchecked(normals[3 * v + 1]), nz = unchecked(normals[3 * v + 2]);
        if (depth < 0 && mx * nx + my * ny + mz * nz < 0) {
          // A fold: the skin vertex moves out along its own normal (as in the oracle).
          unchecked(scratch[3 * v] = amount * nx); unchecked(scratch[3 * v + 1] = amount * ny); unchecked(scratch[3 * v + 2] = amount * nz);
        } else {
          unchecked(scratch[3 * v] = amount * mx); unchecked(scratch[3 * v + 1] = amount * my); unchecked(scratch[3 * v + 2] = amount * mz);
        }
      }
    }
    if (round == 0) statInitial = violators;
    statFinal = violators;
    statOutside = outside;
    if (violators == 0 || round == outsideRounds || (round >= marginRounds && outside == 0)) break;
    statRounds = round + 1;
    spreadMoves(spreadRings);
    for (let v = 0; v < n; v++) {
      if (unchecked(diag[v]) == 0) continue;
      for (let a = 0; a < 3; a++) unchecked(fixed[3 * v + a] = <f32>(<f64>unchecked(fixed[3 * v + a]) + unchecked(scratch[3 * v + a])));
    }
  }
  for (let i = 0; i < 3 * n; i++) unchecked(output[i] = fixed[i]);
  return 0;
}
