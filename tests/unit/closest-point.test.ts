/** The closest-point search (src/geometry/closestPoint.ts) against brute force: random clouds of
 * several kinds, triangle soups with degenerate triangles, an icosphere and the example body; the
 * same items and the same distances to the bit, the lowest index on a tie, nothing beyond the
 * largest distance, and each bad input refused with a message that names it. */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  buildPointIndex, buildTriangleIndex, closestOnTriangle, closestPointsOnSurface, nearestPoints, nodeCapacity,
  POINT_LEAF_SIZE, TRIANGLE_LEAF_SIZE, type SpatialIndex,
} from '../../src/geometry/closestPoint';
import { ClosestPointInputError } from '../../src/geometry/closestPointInput';
import { seededUniform } from '../../src/model/latentSpace';
import {
  bruteNearest, bruteSurface, differences, exampleBody, queriesAround, randomCloud, randomQueries, triangleSoup, type CloudKind,
} from './closestPointCases';
import { icosphere } from './meshFixtures';

const RUNS = { seed: 7, numRuns: 40 };

/** The tree's shape: within the node budget and the median split's depth, every item in one leaf. */
function expectSoundTree(index: SpatialIndex, leafSize: number): void {
  expect(index.nodeCount).toBeLessThanOrEqual(nodeCapacity(index.itemCount, leafSize));
  const minLeaf = (leafSize + 1) >> 1;
  expect(index.depth).toBeLessThanOrEqual(Math.max(0, Math.ceil(Math.log2(index.itemCount / minLeaf))));
  const seen = new Uint8Array(index.itemCount);
  for (let n = 0; n < index.nodeCount; n++) {
    const size = index.nodes[3 * n + 1];
    for (let e = index.nodes[3 * n]; size > 0 && e < index.nodes[3 * n] + size; e++) seen[index.order[e]]++;
  }
  expect(seen.every((s) => s === 1)).toBe(true);
}

describe('nearest points', () => {
  it('finds what brute force finds on random clouds, inside and outside their box', () => {
    fc.assert(fc.property(
      fc.integer(), fc.integer({ min: 1, max: 2500 }), fc.constantFrom<CloudKind>('uniform', 'clustered', 'grid'),
      fc.constantFrom(1, 1e-4, 300),
      (seed, count, kind, scale) => {
        const points = randomCloud(seed, count, kind, scale);
        const queries = randomQueries(seed + 1, 60, kind === 'grid' ? 4 : scale);
        const index = buildPointIndex(points);
        expectSoundTree(index, POINT_LEAF_SIZE);
        const found = nearestPoints(index, queries);
        const want = bruteNearest(points, queries);
        expect(differences('index', found.index, want.index)).toEqual([]);
        expect(differences('distance²', found.distanceSquared, want.distanceSquared)).toEqual([]);
      }), RUNS);
  });

  it('gives the lowest index of equally near points', () => {
    // A 3×3×3 grid twice over (the second copy duplicates the first) and queries at the
    // centres of its cells: each is equally near to 8 corners, 16 points in all.
    const grid: number[] = [];
    for (let copy = 0; copy < 2; copy++) for (let x = 0; x < 3; x++) for (let y = 0; y < 3; y++) for (let z = 0; z < 3; z++) grid.push(x, y, z);
    const points = Float32Array.from(grid);
    const queries = Float32Array.from([0.5, 0.5, 0.5, 1.5, 0.5, 1.5, 1.5, 1.5, 1.5, 2, 2, 2, 1, 1, 1]);
    const found = nearestPoints(buildPointIndex(points), queries);
    // Corner (x, y, z) of the first copy is entry 9x + 3y + z.
    expect(Array.from(found.index)).toEqual([0, 9 + 1, 9 + 3 + 1, 26, 13]);
    expect(Array.from(found.distanceSquared)).toEqual([0.75, 0.75, 0.75, 0, 0]);
    expect(found.index).toEqual(bruteNearest(points, queries).index);
  });

  it('returns none beyond the largest distance, and the same as brute force within it', () => {
    fc.assert(fc.property(fc.integer(), fc.double({ min: 0, max: 0.3, noNaN: true }), (seed, maxDistance) => {
      const points = randomCloud(seed, 400, 'clustered');
      const queries = randomQueries(seed + 2, 80);
      const found = nearestPoints(buildPointIndex(points), queries, { maxDistance });
      const want = bruteNearest(points, queries, maxDistance);
      expect(differences('index', found.index, want.index)).toEqual([]);
      expect(differences('distance²', found.distanceSquared, want.distanceSquared)).toEqual([]);
      for (let q = 0; q < found.index.length; q++) {
        if (found.index[q] < 0) expect(found.distanceSquared[q]).toBe(Infinity);
        else expect(found.distanceSquared[q]).toBeLessThanOrEqual(maxDistance * maxDistance);
      }
    }), { seed: 11, numRuns: 30 });
  });

  it('counts a point exactly at the largest distance, and only exact hits at 0', () => {
    const points = Float32Array.from([0, 0, 0, 3, 0, 0]);
    const queries = Float32Array.from([0, 4, 0, 3, 0, 0, 1, 0, 0]);
    expect(Array.from(nearestPoints(buildPointIndex(points), queries, { maxDistance: 4 }).index)).toEqual([0, 1, 0]);
    expect(Array.from(nearestPoints(buildPointIndex(points), queries, { maxDistance: 0 }).index)).toEqual([-1, 1, -1]);
    expect(Array.from(nearestPoints(buildPointIndex(points), queries, { maxDistance: 0.5 }).index)).toEqual([-1, 1, -1]);
  });

  it('builds on a million points in one place and on points along a line, and stays shallow', () => {
    const same = new Float32Array(3 * 1_000_000).fill(0.25);
    const index = buildPointIndex(same);
    expectSoundTree(index, POINT_LEAF_SIZE);
    expect(index.depth).toBeLessThanOrEqual(18);
    const found = nearestPoints(index, Float32Array.from([0, 0, 0, 0.25, 0.25, 0.25]));
    expect(Array.from(found.index)).toEqual([0, 0]);
    const line = Float32Array.from({ length: 3 * 100_000 }, (_, i) => (i % 3 === 0 ? Math.floor(i / 3) * 1e-3 : 0));
    const queries = randomQueries(5, 200, 100);
    const onLine = nearestPoints(buildPointIndex(line), queries);
    expect(differences('index', onLine.index, bruteNearest(line, queries).index)).toEqual([]);
  });
});

describe('closest points on a surface', () => {
  it('finds the closest triangle of brute force on triangle soups with degenerate triangles', () => {
    fc.assert(fc.property(fc.integer(), fc.integer({ min: 1, max: 600 }), (seed, count) => {
      const { positions, faces } = triangleSoup(seed, count);
      const queries = randomQueries(seed + 3, 50);
      const index = buildTriangleIndex(positions, faces);
      expectSoundTree(index, TRIANGLE_LEAF_SIZE);
      const found = closestPointsOnSurface(index, queries);
      const want = bruteSurface(positions, faces, queries);
      expect(differences('triangle', found.triangle, want.triangle)).toEqual([]);
      expect(differences('distance²', found.distanceSquared, want.distanceSquared)).toEqual([]);
    }), RUNS);
  });

  it('finds brute force\'s triangle on the example body, for queries near it and in its box', () => {
    const { positions, faces } = exampleBody();
    const queries = queriesAround(positions, 21, 400, 0.03);
    const found = closestPointsOnSurface(buildTriangleIndex(positions, faces), queries);
    const want = bruteSurface(positions, faces, queries);
    expect(differences('triangle', found.triangle, want.triangle)).toEqual([]);
    expect(differences('distance²', found.distanceSquared, want.distanceSquared)).toEqual([]);
    // Each answer is on its triangle: barycentric coordinates in [0, 1] summing to 1, the point
    // their combination of the corners, the normal a unit vector across both edges.
    for (let q = 0; q < found.triangle.length; q++) {
      const t = found.triangle[q];
      const corners = [0, 1, 2].map((c) => Array.from(positions.subarray(3 * faces[3 * t + c], 3 * faces[3 * t + c] + 3)));
      const w = Array.from(found.barycentric.subarray(3 * q, 3 * q + 3));
      expect(Math.min(...w)).toBeGreaterThanOrEqual(-1e-6);
      expect(w[0] + w[1] + w[2]).toBeCloseTo(1, 6);
      const n = Array.from(found.normal.subarray(3 * q, 3 * q + 3));
      expect(Math.hypot(n[0], n[1], n[2])).toBeCloseTo(1, 5);
      for (let k = 0; k < 3; k++) {
        expect(found.point[3 * q + k]).toBeCloseTo(w[0] * corners[0][k] + w[1] * corners[1][k] + w[2] * corners[2][k], 6);
      }
      for (const [from, to] of [[0, 1], [0, 2]]) {
        const edge = [0, 1, 2].map((k) => corners[to][k] - corners[from][k]);
        expect(Math.abs(edge[0] * n[0] + edge[1] * n[1] + edge[2] * n[2]) / Math.hypot(...edge)).toBeLessThan(1e-5);
      }
      const ex = found.point[3 * q] - queries[3 * q], ey = found.point[3 * q + 1] - queries[3 * q + 1], ez = found.point[3 * q + 2] - queries[3 * q + 2];
      expect(Math.sqrt(ex * ex + ey * ey + ez * ez)).toBeCloseTo(Math.sqrt(found.distanceSquared[q]), 6);
    }
  });

  it('gives the lowest triangle of those sharing the nearest corner, and outward normals on a sphere', () => {
    const sphere = icosphere(2);
    const index = buildTriangleIndex(sphere.positions, sphere.faces);
    // Each vertex pushed straight out: its corner is the closest point of every triangle around it.
    const queries = sphere.positions.map((c) => 1.2 * c);
    const found = closestPointsOnSurface(index, queries);
    const want = bruteSurface(sphere.positions, sphere.faces, queries);
    expect(differences('triangle', found.triangle, want.triangle)).toEqual([]);
    for (let v = 0; v < queries.length / 3; v++) {
      let lowest = -1;
      for (let t = 0; t < sphere.faces.length / 3 && lowest < 0; t++) {
        if (sphere.faces[3 * t] === v || sphere.faces[3 * t + 1] === v || sphere.faces[3 * t + 2] === v) lowest = t;
      }
      expect(found.triangle[v]).toBe(lowest);
      for (let k = 0; k < 3; k++) expect(found.point[3 * v + k]).toBe(sphere.positions[3 * v + k]);
      const outward = found.normal[3 * v] * queries[3 * v] + found.normal[3 * v + 1] * queries[3 * v + 1] + found.normal[3 * v + 2] * queries[3 * v + 2];
      expect(outward).toBeGreaterThan(0);
    }
  });

  it('returns none beyond the largest distance, like brute force', () => {
    const { positions, faces } = exampleBody();
    const queries = queriesAround(positions, 4, 200, 0.05);
    const index = buildTriangleIndex(positions, faces);
    for (const maxDistance of [0, 0.01, 0.04]) {
      const found = closestPointsOnSurface(index, queries, { maxDistance });
      const want = bruteSurface(positions, faces, queries, maxDistance);
      expect(differences('triangle', found.triangle, want.triangle)).toEqual([]);
      for (let q = 0; q < found.triangle.length; q++) {
        if (found.triangle[q] >= 0) continue;
        expect(found.distanceSquared[q]).toBe(Infinity);
        expect(Number.isNaN(found.point[3 * q]) && Number.isNaN(found.normal[3 * q]) && Number.isNaN(found.barycentric[3 * q])).toBe(true);
      }
    }
  });
});

describe('the closest point of one triangle', () => {
  it('is on the triangle and no farther than any sampled point of it', () => {
    const out = new Float64Array(6);
    fc.assert(fc.property(fc.integer(), fc.constantFrom('any', 'sliver', 'point', 'line'), (seed, shape) => {
      const random = seededUniform(seed);
      const c = Array.from({ length: 9 }, () => random() - 0.5);
      if (shape === 'sliver') for (let k = 0; k < 3; k++) c[6 + k] = (c[k] + c[3 + k]) / 2 + 1e-7 * random();
      if (shape === 'point') for (let k = 0; k < 6; k++) c[3 + k] = c[k % 3];
      if (shape === 'line') for (let k = 0; k < 3; k++) c[6 + k] = c[k] + 0.3 * (c[3 + k] - c[k]);
      const q = [2 * random() - 1, 2 * random() - 1, 2 * random() - 1];
      closestOnTriangle(q[0], q[1], q[2], c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], out);
      const [u, v, w] = [out[3], out[4], out[5]];
      expect(Math.min(u, v, w)).toBeGreaterThanOrEqual(-1e-9);
      expect(u + v + w).toBeCloseTo(1, 9);
      for (let k = 0; k < 3; k++) expect(out[k]).toBeCloseTo(u * c[k] + v * c[3 + k] + w * c[6 + k], 6);
      const found = Math.hypot(out[0] - q[0], out[1] - q[1], out[2] - q[2]);
      for (let i = 0; i <= 40; i++) {
        for (let j = 0; i + j <= 40; j++) {
          const a = i / 40, b = j / 40, g = 1 - a - b;
          const p = [0, 1, 2].map((k) => a * c[k] + b * c[3 + k] + g * c[6 + k]);
          expect(found).toBeLessThanOrEqual(Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) + 1e-9);
        }
      }
    }), { seed: 3, numRuns: 200 });
  });
});

describe('bad input', () => {
  const refused = (run: () => unknown, message: RegExp): void => {
    expect(run).toThrow(ClosestPointInputError);
    expect(run).toThrow(message);
  };

  it('refuses an empty point set or mesh, with the reason', () => {
    refused(() => buildPointIndex(new Float32Array(0)), /points to search: there are none/);
    refused(() => buildTriangleIndex(new Float32Array(9), new Uint32Array(0)), /mesh to search: it has no triangles/);
    refused(() => buildTriangleIndex(new Float32Array(0), Uint32Array.from([0, 0, 0])), /mesh to search: it has no vertices/);
  });

  it('names the entry that is wrong', () => {
    refused(() => buildPointIndex(Float32Array.from([0, 0, 0, 1, NaN, 0])), /point 1 has a coordinate that is not a finite number/);
    refused(() => buildPointIndex(Float32Array.from([0, 0, 0, 1])), /4 coordinates is not a whole number of points/);
    refused(() => buildTriangleIndex(new Float32Array(9), Uint32Array.from([0, 1, 2, 0, 1, 3])), /triangle 1 names vertex 3, but there are only 3 vertices/);
    refused(() => buildTriangleIndex(new Float32Array(9), Uint32Array.from([0, 1])), /2 corner indices is not a whole number of triangles/);
    const index = buildPointIndex(new Float32Array(3));
    refused(() => nearestPoints(index, Float32Array.from([0, Infinity, 0])), /query points: point 0 has a coordinate that is not a finite number/);
    refused(() => nearestPoints(index, new Float32Array(3), { maxDistance: -1 }), /maximum distance must be a distance of 0 m or more/);
    refused(() => nearestPoints(index, new Float32Array(3), { maxDistance: NaN }), /maximum distance/);
    refused(() => closestPointsOnSurface(index, new Float32Array(3)), /this index is over points/);
  });

  it('answers no queries with empty results', () => {
    const found = nearestPoints(buildPointIndex(new Float32Array(3)), new Float32Array(0));
    expect(found.index.length).toBe(0);
  });
});
