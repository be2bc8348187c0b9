/** Inputs and brute-force answers for the closest-point tests: random clouds of several kinds
 * (uniform, clustered, on a grid with duplicates), random triangle soups with degenerate
 * triangles among them, the example body (public/examples/female-a.obj, 13,348 vertices) and
 * queries around it; brute force looks at every item, the lowest index winning a tie. */
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { closestOnTriangle } from '../../src/geometry/closestPoint';
import { seededUniform } from '../../src/model/latentSpace';
import { readRawScan } from '../../src/scan/raw/readRawScan';

export type CloudKind = 'uniform' | 'clustered' | 'grid';

/** `count` points of one kind, about `scale` metres across. */
export function randomCloud(seed: number, count: number, kind: CloudKind, scale = 1): Float32Array {
  const random = seededUniform(seed);
  const out = new Float32Array(3 * count);
  const centers = Array.from({ length: 5 }, () => [random(), random(), random()]);
  for (let i = 0; i < count; i++) {
    for (let k = 0; k < 3; k++) {
      if (kind === 'uniform') out[3 * i + k] = scale * random();
      // Integer coordinates on a 4-cell grid: many duplicates and exact ties.
      else if (kind === 'grid') out[3 * i + k] = Math.floor(4 * random());
      else out[3 * i + k] = scale * (centers[i % 5][k] + 0.01 * (random() - 0.5));
    }
  }
  return out;
}

/** Queries in and around the box [−0.2, 1.2]³ × scale. */
export function randomQueries(seed: number, count: number, scale = 1): Float32Array {
  const random = seededUniform(seed);
  return Float32Array.from({ length: 3 * count }, () => scale * (1.4 * random() - 0.2));
}

/** `count` random triangles in the unit cube; every seventh has no area (a repeated corner or
 * three corners on a line). */
export function triangleSoup(seed: number, count: number): { positions: Float32Array; faces: Uint32Array } {
  const random = seededUniform(seed);
  const positions = new Float32Array(9 * count);
  for (let t = 0; t < count; t++) {
    const o = 9 * t;
    const ax = random(), ay = random(), az = random();
    const size = 0.05 + 0.3 * random();
    positions.set([ax, ay, az, ax + size * (random() - 0.5), ay + size * (random() - 0.5), az + size * (random() - 0.5),
      ax + size * (random() - 0.5), ay + size * (random() - 0.5), az + size * (random() - 0.5)], o);
    if (t % 7 === 3) positions.set(positions.subarray(o, o + 3), o + 6);
    if (t % 7 === 5) for (let k = 0; k < 3; k++) positions[o + 6 + k] = 2 * positions[o + 3 + k] - positions[o + k];
  }
  return { positions, faces: Uint32Array.from({ length: 3 * count }, (_, i) => i) };
}

export interface Body {
  positions: Float32Array;
  faces: Uint32Array;
}

let body: Body | null = null;

/** The example body: a real mesh of the model's topology (metres, z up). */
export function exampleBody(): Body {
  if (!body) {
    const scan = readRawScan('female-a.obj', readFileSync(resolve(__dirname, '../../public/examples/female-a.obj')));
    if (!scan.faces) throw new Error('female-a.obj has no faces');
    body = { positions: scan.positions, faces: scan.faces };
  }
  return body;
}

/** Queries near a body: vertices moved up to `offset` metres in each axis, and points anywhere
 * in its box grown by 10 cm. */
export function queriesAround(positions: Float32Array, seed: number, count: number, offset: number): Float32Array {
  const random = seededUniform(seed);
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i++) {
    lo[i % 3] = Math.min(lo[i % 3], positions[i]);
    hi[i % 3] = Math.max(hi[i % 3], positions[i]);
  }
  const out = new Float32Array(3 * count);
  const vertexCount = positions.length / 3;
  for (let q = 0; q < count; q++) {
    if (q % 2 === 0) {
      const v = Math.floor(random() * vertexCount);
      for (let k = 0; k < 3; k++) out[3 * q + k] = positions[3 * v + k] + offset * (2 * random() - 1);
    } else {
      for (let k = 0; k < 3; k++) out[3 * q + k] = lo[k] - 0.1 + (hi[k] - lo[k] + 0.2) * random();
    }
  }
  return out;
}

export interface BruteNearest {
  index: Int32Array;
  distanceSquared: Float64Array;
}

/** Every point against every query. */
export function bruteNearest(positions: Float32Array, queries: Float32Array, maxDistance = Infinity): BruteNearest {
  const count = queries.length / 3;
  const result: BruteNearest = { index: new Int32Array(count), distanceSquared: new Float64Array(count) };
  for (let q = 0; q < count; q++) {
    const qx = queries[3 * q], qy = queries[3 * q + 1], qz = queries[3 * q + 2];
    let best = Infinity, bestItem = -1;
    for (let i = 0; i < positions.length / 3; i++) {
      const ex = positions[3 * i] - qx, ey = positions[3 * i + 1] - qy, ez = positions[3 * i + 2] - qz;
      const d = ex * ex + ey * ey + ez * ez;
      if (d < best) { best = d; bestItem = i; }
    }
    const within = best <= maxDistance * maxDistance;
    result.index[q] = within ? bestItem : -1;
    result.distanceSquared[q] = within ? best : Infinity;
  }
  return result;
}

export interface BruteSurface {
  triangle: Int32Array;
  distanceSquared: Float64Array;
}

/** Every triangle against every query. */
export function bruteSurface(positions: Float32Array, faces: Uint32Array, queries: Float32Array, maxDistance = Infinity): BruteSurface {
  const count = queries.length / 3;
  const result: BruteSurface = { triangle: new Int32Array(count), distanceSquared: new Float64Array(count) };
  const out = new Float64Array(6);
  const p = positions;
  for (let q = 0; q < count; q++) {
    const qx = queries[3 * q], qy = queries[3 * q + 1], qz = queries[3 * q + 2];
    let best = Infinity, bestItem = -1;
    for (let t = 0; t < faces.length / 3; t++) {
      const a = 3 * faces[3 * t], b = 3 * faces[3 * t + 1], c = 3 * faces[3 * t + 2];
      closestOnTriangle(qx, qy, qz, p[a], p[a + 1], p[a + 2], p[b], p[b + 1], p[b + 2], p[c], p[c + 1], p[c + 2], out);
      const ex = out[0] - qx, ey = out[1] - qy, ez = out[2] - qz;
      const d = ex * ex + ey * ey + ez * ez;
      if (d < best) { best = d; bestItem = t; }
    }
    const within = best <= maxDistance * maxDistance;
    result.triangle[q] = within ? bestItem : -1;
    result.distanceSquared[q] = within ? best : Infinity;
  }
  return result;
}

/** Entries where two integer arrays differ, as text (empty when equal). */
export function differences(name: string, got: ArrayLike<number>, want: ArrayLike<number>, limit = 5): string[] {
  const out: string[] = [];
  if (got.length !== want.length) return [`${name}: length ${got.length}, expected ${want.length}`];
  for (let i = 0; i < want.length && out.length < limit; i++) {
    if (!Object.is(got[i], want[i])) out.push(`${name}[${i}]: ${got[i]}, expected ${want[i]}`);
  }
  return out;
}
