/** What the post-processing kernels accept: the two collision steps (the push-out, pushOut.ts,
 * and the wrap clearance, wrapClearance.ts) and the bone warp (src/geometry/rbf.ts). Their
 * TypeScript oracles and their WebAssembly JS sides (src/wasm/) call the same checks before any
 * work, so both refuse the same input with the same words and both run on the rest; and the
 * WebAssembly module, which sizes its grids and buffers from the data, never sees an input it
 * could not size (a body decoded from an absurd code is thousands of kilometres across, or NaN;
 * a scan whose vertices are out of order has triangles across the whole body).
 *
 * The grid checks size the grids as surfaceQuery.ts (closest points) and containment.ts (the
 * inside test) do, to the cell, and src/wasm/assembly/pushOut.ts sizes them once more (`gridBudgetOk`)
 * for the skin that the wrap clearance moves between its rounds, where this file's
 * `checkMovedSkin` runs in the oracle: the three must stay in step, and the grid limits below
 * are written there too. */
import type { VertexAdjacency } from './meshTopology';
import type { PushOutInput, PushOutSettings } from './pushOutContract';

/** An input a post-processing kernel refuses; the message says what is wrong, for the user. */
export class CollisionInputError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'CollisionInputError';
  }
}

/** A body is about 2 m across: the limits leave room for any pose and any frame of a scan,
 * and keep each grid within a few tens of megabytes. */
export const MAX_EXTENT_M = 10;
export const MAX_DISTANCE_M = 100;
/** About 20 times the model's mesh (13,348 vertices, 26,692 triangles). */
export const MAX_VERTICES = 1 << 18;
export const MAX_TRIANGLES = 1 << 19;
export const MAX_ADJACENCY = 1 << 22;
/** Cells of one ray grid of the inside test: a 10 m body at the 5 mm cell needs 4.0 M. */
export const MAX_GRID_CELLS = 1 << 22;
/** Triangle-in-cell entries of any one grid: a body needs about 0.1 M per grid. */
export const MAX_GRID_ENTRIES = 1 << 22;
/** Cells along one axis of the closest-point grid before it coarsens: below this each count is
 * a 32-bit integer in both builds and their product is exact where it is compared. */
export const MAX_AXIS_CELLS = 1 << 21;
/** The closest-point grid's own cap (surfaceQuery.ts, buildSurfaceGrid). */
const SURFACE_GRID_CELLS = 1 << 21;
export const MAX_WARP_POINTS = 1 << 21;
export const MAX_WARP_CENTERS = 1 << 16;
const MAX_ROUNDS = 1000;

/** 13348 → "13,348"; past what an integer prints exactly, in powers of ten. */
export function formatCount(value: number): string {
  if (!(Math.abs(value) < 1e15)) return value.toExponential(1);
  return Math.round(value).toString().replace(/\B(?=(\d{3})+(?!\d))/g, ',');
}

/** 7199000 → "7,199 km", 12.3 → "12.3 m". */
export function formatLength(meters: number): string {
  if (meters >= 1000) return `${formatCount(meters / 1000)} km`;
  if (meters >= 1) return `${Number(meters.toFixed(1))} m`;
  return `${Number((1000 * meters).toFixed(1))} mm`;
}

/** The first index whose value is NaN or infinite, else −1. */
function firstNonFinite(values: ArrayLike<number>): number {
  for (let i = 0; i < values.length; i++) {
    const v = values[i];
    if (v - v !== 0) return i;
  }
  return -1;
}

function fail(message: string): never {
  throw new CollisionInputError(message);
}

type CollisionSettings = Pick<PushOutSettings, 'marginM' | 'toleranceM' | 'cellSizeM' | 'containmentCellM'>;

function checkSettings(settings: CollisionSettings & Partial<PushOutSettings>): void {
  const bad = (name: string, value: number, rule: string): never => fail(`the collision settings are out of range: ${name} is ${value}, ${rule}`);
  const positive = (name: string, value: number, max = Infinity): void => {
    if (!(value > 0 && value <= max)) bad(name, value, `not a length in (0, ${max}] m`);
  };
  const atLeastZero = (name: string, value: number | undefined): void => {
    if (value !== undefined && !(value >= 0 && value < Infinity)) bad(name, value, 'not a finite number ≥ 0');
  };
  const count = (name: string, value: number | undefined): void => {
    if (value !== undefined && !(Number.isInteger(value) && value >= 0 && value <= MAX_ROUNDS)) bad(name, value, `not a whole number in [0, ${MAX_ROUNDS}]`);
  };
  positive('marginM', settings.marginM, 1);
  positive('cellSizeM', settings.cellSizeM, MAX_EXTENT_M);
  positive('containmentCellM', settings.containmentCellM, MAX_EXTENT_M);
  atLeastZero('toleranceM', settings.toleranceM);
  atLeastZero('collisionWeight', settings.collisionWeight);
  atLeastZero('closeWeight', settings.closeWeight);
  atLeastZero('cgTolerance', settings.cgTolerance);
  count('maxRounds', settings.maxRounds);
  count('cgIterations', settings.cgIterations);
}

/** The cells of the closest-point grid that a triangle with coordinates p, q, r along one axis
 * spans (buildSurfaceGrid's range, clamped to the grid's `last` cell). */
function surfaceCells(p: number, q: number, r: number, origin: number, size: number, last: number): number {
  const min = p < q ? (p < r ? p : r) : (q < r ? q : r), max = p > q ? (p > r ? p : r) : (q > r ? q : r);
  const i0 = Math.floor((min - origin) / size), i1 = Math.floor((max - origin) / size);
  return (i1 < 0 ? 0 : i1 > last ? last : i1) - (i0 < 0 ? 0 : i0 > last ? last : i0) + 1;
}

/** The same for one axis of the inside test's ray grids (containment.ts, axisGrid's range). */
function rayCells(p: number, q: number, r: number, lo: number, cell: number, last: number): number {
  const min = p < q ? (p < r ? p : r) : (q < r ? q : r), max = p > q ? (p > r ? p : r) : (q > r ? q : r);
  const i1 = Math.floor((max - lo) / cell);
  const span = (i1 < last ? i1 : last) - Math.floor((min - lo) / cell) + 1;
  return span > 0 ? span : 0;
}

/** Why the grids of a layer (its closest-point grid over `faces`, its ray grids over
 * `solidFaces`) could not be built within the limits, or null when they can. The sizes are those
 * of buildSurfaceGrid and axisGrid to the integer, computed in a few passes (this runs before
 * every call). */
export function gridProblem(positions: Float32Array, faces: Uint32Array, solidFaces: Uint32Array, settings: CollisionSettings): string | null {
  const cellSize = settings.cellSizeM, margin = settings.marginM, solidCell = settings.containmentCellM;
  const hint = ' (triangles that long come from vertices out of the model\'s order, or from a body far from human)';
  let lx = Infinity, ly = Infinity, lz = Infinity, hx = -Infinity, hy = -Infinity, hz = -Infinity;
  for (let i = 0; i < positions.length; i += 3) {
    const x = positions[i], y = positions[i + 1], z = positions[i + 2];
    if (x < lx) lx = x;
    if (x > hx) hx = x;
    if (y < ly) ly = y;
    if (y > hy) hy = y;
    if (z < lz) lz = z;
    if (z > hz) hz = z;
  }
  // The closest-point grid: the box grown by the margin, its cells coarsened until they fit.
  const ox = lx - margin, oy = ly - margin, oz = lz - margin;
  const dims = (size: number): [number, number, number] => [Math.max(1, Math.ceil((hx + margin - ox) / size)),
    Math.max(1, Math.ceil((hy + margin - oy) / size)), Math.max(1, Math.ceil((hz + margin - oz) / size))];
  const first = dims(cellSize);
  for (let a = 0; a < 3; a++) {
    if (first[a] > MAX_AXIS_CELLS) {
      return `the collision grid's ${formatLength(cellSize)} cells are too small for a body ${formatLength([hx - lx, hy - ly, hz - lz][a])} across`;
    }
  }
  let size = cellSize;
  let [dx, dy, dz] = first;
  while (dx * dy * dz > SURFACE_GRID_CELLS) {
    size *= 1.5;
    [dx, dy, dz] = dims(size);
  }
  const lastX = dx - 1, lastY = dy - 1, lastZ = dz - 1;
  let entries = 0;
  for (let f = 0; f < faces.length; f += 3) {
    const a = 3 * faces[f], b = 3 * faces[f + 1], c = 3 * faces[f + 2];
    entries += surfaceCells(positions[a], positions[b], positions[c], ox, size, lastX)
      * surfaceCells(positions[a + 1], positions[b + 1], positions[c + 1], oy, size, lastY)
      * surfaceCells(positions[a + 2], positions[b + 2], positions[c + 2], oz, size, lastZ);
  }
  if (entries > MAX_GRID_ENTRIES) {
    return `the body's triangles cross ${formatCount(entries)} cells of the collision grid, beyond the ${formatCount(MAX_GRID_ENTRIES)} it handles${hint}`;
  }
  // The three ray grids of the inside test: the grid across the ray along axis a spans the other
  // two coordinates, one cell more than the box.
  const extent = [Math.max(1, Math.ceil((hx - lx) / solidCell) + 1), Math.max(1, Math.ceil((hy - ly) / solidCell) + 1),
    Math.max(1, Math.ceil((hz - lz) / solidCell) + 1)];
  for (let axis = 0; axis < 3; axis++) {
    const count = extent[(axis + 1) % 3] * extent[(axis + 2) % 3];
    if (count > MAX_GRID_CELLS) {
      return `the inside test would need ${formatCount(count)} cells of ${formatLength(solidCell)} for this body, beyond the ${formatCount(MAX_GRID_CELLS)} it handles`;
    }
  }
  const [ex, ey, ez] = extent;
  const solidEntries = [0, 0, 0];
  for (let f = 0; f < solidFaces.length; f += 3) {
    const a = 3 * solidFaces[f], b = 3 * solidFaces[f + 1], c = 3 * solidFaces[f + 2];
    const sx = rayCells(positions[a], positions[b], positions[c], lx, solidCell, ex - 1);
    const sy = rayCells(positions[a + 1], positions[b + 1], positions[c + 1], ly, solidCell, ey - 1);
    const sz = rayCells(positions[a + 2], positions[b + 2], positions[c + 2], lz, solidCell, ez - 1);
    solidEntries[0] += sy * sz;
    solidEntries[1] += sz * sx;
    solidEntries[2] += sx * sy;
  }
  const most = Math.max(...solidEntries);
  if (most > MAX_GRID_ENTRIES) {
    return `the body's triangles cross ${formatCount(most)} cells of the inside test, beyond the ${formatCount(MAX_GRID_ENTRIES)} it handles${hint}`;
  }
  return null;
}

interface Layers {
  free: Float32Array;
  fixed: Float32Array;
  faces: Uint32Array;
  solidFaces: Uint32Array;
  adjacency: VertexAdjacency;
  active: Uint8Array | undefined;
  /** What the user calls each layer. */
  freeName: string;
  fixedName: string;
}

/** `item`: what one triangle of `faces` is called ("face", "solid face"). */
function checkFaces(faces: Uint32Array, n: number, item: string): void {
  if (faces.length % 3 !== 0) fail(`the ${item}s hold ${formatCount(faces.length)} vertex indices, not three per triangle`);
  if (faces.length / 3 > MAX_TRIANGLES) {
    fail(`the body has ${formatCount(faces.length / 3)} triangles, beyond the ${formatCount(MAX_TRIANGLES)} the collision step handles`);
  }
  for (let i = 0; i < faces.length; i++) {
    if (!(faces[i] < n)) fail(`${item} ${formatCount(Math.floor(i / 3))} names vertex ${formatCount(faces[i])} of ${formatCount(n)}`);
  }
}

function checkLayers(layers: Layers, settings: CollisionSettings): void {
  const { free, fixed, adjacency, active, freeName, fixedName } = layers;
  if (free.length % 3 !== 0) fail(`the ${freeName} holds ${formatCount(free.length)} coordinates, not three per vertex`);
  if (fixed.length % 3 !== 0) fail(`the ${fixedName} holds ${formatCount(fixed.length)} coordinates, not three per vertex`);
  const n = free.length / 3;
  if (fixed.length !== free.length) {
    fail(`the ${freeName} has ${formatCount(n)} vertices and the ${fixedName} ${formatCount(fixed.length / 3)}: the two layers must match`);
  }
  if (n === 0) fail('the body has no vertices');
  if (n > MAX_VERTICES) fail(`the body has ${formatCount(n)} vertices, beyond the ${formatCount(MAX_VERTICES)} the collision step handles`);
  if (active && active.length !== n) fail(`the mask of tested vertices has ${formatCount(active.length)} entries for ${formatCount(n)} vertices`);
  checkFaces(layers.faces, n, 'face');
  if (layers.solidFaces !== layers.faces) checkFaces(layers.solidFaces, n, 'solid face');
  const { offsets, neighbors } = adjacency;
  if (adjacency.vertexCount !== n) fail(`the vertex adjacency is for ${formatCount(adjacency.vertexCount)} vertices, the body has ${formatCount(n)}`);
  if (offsets.length !== n + 1) fail(`the vertex adjacency has ${formatCount(offsets.length)} offsets for ${formatCount(n)} vertices (one more than the vertices)`);
  if (neighbors.length > MAX_ADJACENCY) {
    fail(`the vertex adjacency has ${formatCount(neighbors.length)} entries, beyond the ${formatCount(MAX_ADJACENCY)} the collision step handles`);
  }
  if (offsets[0] !== 0) fail(`the vertex adjacency starts at offset ${formatCount(offsets[0])}, not 0`);
  for (let v = 0; v < n; v++) {
    if (!(offsets[v + 1] >= offsets[v])) fail(`the vertex adjacency's offsets decrease at vertex ${formatCount(v)}`);
  }
  if (offsets[n] !== neighbors.length) {
    fail(`the vertex adjacency's offsets end at ${formatCount(offsets[n])}, but it has ${formatCount(neighbors.length)} entries`);
  }
  for (let e = 0; e < neighbors.length; e++) {
    if (!(neighbors[e] >= 0 && neighbors[e] < n)) fail(`entry ${formatCount(e)} of the vertex adjacency names vertex ${formatCount(neighbors[e])} of ${formatCount(n)}`);
  }
  for (const [layer, name] of [[fixed, fixedName], [free, freeName]] as const) {
    const bad = firstNonFinite(layer);
    if (bad >= 0) fail(`the body has non-finite coordinates (vertex ${formatCount(Math.floor(bad / 3))} of the ${name})`);
  }
  let extent = 0, distance = 0;
  for (let a = 0; a < 3; a++) {
    let lo = Infinity, hi = -Infinity;
    for (const layer of [fixed, free]) {
      for (let i = a; i < layer.length; i += 3) {
        if (layer[i] < lo) lo = layer[i];
        if (layer[i] > hi) hi = layer[i];
      }
    }
    extent = Math.max(extent, hi - lo);
    distance = Math.max(distance, -lo, hi);
  }
  if (extent > MAX_EXTENT_M) fail(`the body is ${formatLength(extent)} across, beyond the ${MAX_EXTENT_M} m the collision step handles`);
  if (distance > MAX_DISTANCE_M) fail(`the body lies ${formatLength(distance)} from the origin, beyond the ${MAX_DISTANCE_M} m the collision step handles`);
  const problem = gridProblem(fixed, layers.faces, layers.solidFaces, settings);
  if (problem) fail(problem);
}

/** Throws a CollisionInputError when the push-out cannot run on `input` with `settings`. */
export function validatePushOutInput(input: PushOutInput, settings: PushOutSettings): void {
  checkSettings(settings);
  if (input.side !== 1 && input.side !== -1) fail(`the push-out's side is ${String(input.side)}, not +1 (beneath) or −1 (above)`);
  // Side +1 pushes the wrap beneath the skin, −1 the skin above the wrap (resolveCollisions).
  const [freeName, fixedName] = input.side === 1 ? ['wrap', 'skin'] : ['skin', 'wrap'];
  checkLayers({ free: input.free, fixed: input.fixed, faces: input.faces, solidFaces: input.solidFaces ?? input.faces,
    adjacency: input.adjacency, active: input.active, freeName, fixedName }, settings);
}

/** Throws a CollisionInputError when the wrap clearance cannot run on these layers. */
export function validateWrapClearanceInput(skin: Float32Array, wrap: Float32Array, faces: Uint32Array, active: Uint8Array,
  adjacency: VertexAdjacency, settings: CollisionSettings): void {
  checkSettings(settings);
  if (!active) fail('the wrap clearance needs the mask of tested vertices');
  checkLayers({ free: wrap, fixed: skin, faces, solidFaces: faces, adjacency, active, freeName: 'wrap', fixedName: 'skin' }, settings);
}

/** The words for a skin that the wrap clearance moved out of what its grids handle. */
export function movedSkinMessage(round: number): string {
  return `the collision step stopped: moving the skin out over the wrap took it beyond what the collision step handles (round ${round})`;
}

/** Between the wrap clearance's rounds: throws when the moved skin is no longer finite or its
 * grids would outgrow the limits (the WebAssembly build stops at the same round). */
export function checkMovedSkin(skin: Float32Array, faces: Uint32Array, settings: CollisionSettings, round: number): void {
  if (firstNonFinite(skin) >= 0 || gridProblem(skin, faces, faces, settings) !== null) fail(movedSkinMessage(round));
}

/** What the bone warp needs of its system (rbf.ts, RbfSystem). */
interface WarpSystem {
  centerCount: number;
  templateCenters: Float32Array;
}

/** Throws a CollisionInputError when the bone warp cannot run on these arrays. */
export function validateRbfWarpInput(system: WarpSystem, coefficients: Float64Array, points: Float32Array, out: Float32Array): void {
  const k = system.centerCount;
  if (!(Number.isInteger(k) && k >= 0)) fail(`the bone warp has ${String(k)} centers, not a count`);
  if (k > MAX_WARP_CENTERS) fail(`the bone warp has ${formatCount(k)} centers, beyond the ${formatCount(MAX_WARP_CENTERS)} it handles`);
  if (system.templateCenters.length !== 3 * k) {
    fail(`the bone warp has ${formatCount(k)} centers but ${formatCount(system.templateCenters.length)} center coordinates (${formatCount(3 * k)} needed)`);
  }
  if (coefficients.length !== 3 * (k + 4)) {
    fail(`the bone warp has ${formatCount(coefficients.length)} coefficients, not 3 × (${formatCount(k)} centers + 4) = ${formatCount(3 * (k + 4))}`);
  }
  if (points.length % 3 !== 0) fail(`the bone warp's points hold ${formatCount(points.length)} coordinates, not three per point`);
  if (points.length / 3 > MAX_WARP_POINTS) {
    fail(`the bone warp has ${formatCount(points.length / 3)} points, beyond the ${formatCount(MAX_WARP_POINTS)} it handles`);
  }
  if (out.length !== points.length) fail(`the bone warp's output holds ${formatCount(out.length)} coordinates for ${formatCount(points.length)}`);
  let bad = firstNonFinite(coefficients);
  if (bad >= 0) fail(`the bone warp has non-finite coefficients (coefficient ${formatCount(bad)})`);
  bad = firstNonFinite(system.templateCenters);
  if (bad >= 0) fail(`the bone warp has non-finite centers (center ${formatCount(Math.floor(bad / 3))})`);
  bad = firstNonFinite(points);
  if (bad >= 0) fail(`the bone warp has non-finite points (point ${formatCount(Math.floor(bad / 3))})`);
}
