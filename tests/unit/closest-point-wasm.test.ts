/** The WebAssembly closest-point search (src/wasm/closestPointWasm.ts over the kernels module built
 * as `npm run build:wasm` builds it) against its TypeScript oracle: the same tree to the node,
 * the same items and the same distances, barycentric coordinates and normals to the bit, on
 * random clouds, triangle soups and the example body, across the chunks the queries go in;
 * the same refusals; and a trap that loses the index says so. */
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import {
  buildPointIndex, buildTriangleIndex, closestPointsOnSurface, nearestPoints, type SpatialIndex,
} from '../../src/geometry/closestPoint';
import { ClosestPointInputError } from '../../src/geometry/closestPointInput';
import { WasmKernelError } from '../../src/wasm/instantiate';
import { QUERY_CHUNK, WasmClosestPoint, type WasmSpatialIndex } from '../../src/wasm/closestPointWasm';
import { differences, exampleBody, queriesAround, randomCloud, randomQueries, triangleSoup, type CloudKind } from './closestPointCases';
import { compileWasm } from './wasmBuild';

let kernels: WasmClosestPoint;
beforeAll(async () => {
  kernels = await WasmClosestPoint.fromBytes(compileWasm());
}, 60_000);

function expectSameTree(built: WasmSpatialIndex, reference: SpatialIndex): void {
  const tree = built.tree();
  expect(tree.nodeCount).toBe(reference.nodeCount);
  expect(tree.depth).toBe(reference.depth);
  expect(differences('order', tree.order, reference.order)).toEqual([]);
  expect(differences('nodes', tree.nodes, reference.nodes.subarray(0, 3 * reference.nodeCount))).toEqual([]);
  expect(differences('bounds', tree.bounds, reference.bounds.subarray(0, 6 * reference.nodeCount))).toEqual([]);
}

describe('the WebAssembly search and the TypeScript one', () => {
  it('build the same point tree and find the same points', async () => {
    await fc.assert(fc.asyncProperty(
      fc.integer(), fc.integer({ min: 1, max: 3000 }), fc.constantFrom<CloudKind>('uniform', 'clustered', 'grid'),
      fc.constantFrom(Infinity, 0.05, 0),
      async (seed, count, kind, maxDistance) => {
        const points = randomCloud(seed, count, kind);
        const queries = randomQueries(seed + 1, 100, kind === 'grid' ? 4 : 1);
        const reference = buildPointIndex(points);
        const built = await kernels.buildPointIndex(points);
        expectSameTree(built, reference);
        const want = nearestPoints(reference, queries, { maxDistance });
        const found = built.nearestPoints(queries, { maxDistance });
        expect(differences('index', found.index, want.index)).toEqual([]);
        expect(differences('distance²', found.distanceSquared, want.distanceSquared)).toEqual([]);
      }), { seed: 5, numRuns: 30 });
  });

  it('build the same triangle tree and find the same surface points on triangle soups', async () => {
    await fc.assert(fc.asyncProperty(fc.integer(), fc.integer({ min: 1, max: 800 }), async (seed, count) => {
      const { positions, faces } = triangleSoup(seed, count);
      const queries = randomQueries(seed + 2, 80);
      const reference = buildTriangleIndex(positions, faces);
      const built = await kernels.buildTriangleIndex(positions, faces);
      expectSameTree(built, reference);
      const want = closestPointsOnSurface(reference, queries, { maxDistance: 0.2 });
      const found = built.closestPointsOnSurface(queries, { maxDistance: 0.2 });
      for (const key of ['triangle', 'distanceSquared', 'point', 'barycentric', 'normal'] as const) {
        expect(differences(key, found[key], want[key])).toEqual([]);
      }
    }), { seed: 9, numRuns: 30 });
  });

  it('agree on the example body for more queries than one chunk, both ways', async () => {
    const { positions, faces } = exampleBody();
    const queries = queriesAround(positions, 8, QUERY_CHUNK + 1234, 0.02);
    const surface = await kernels.buildTriangleIndex(positions, faces);
    const reference = buildTriangleIndex(positions, faces);
    expectSameTree(surface, reference);
    const want = closestPointsOnSurface(reference, queries);
    const found = surface.closestPointsOnSurface(queries);
    for (const key of ['triangle', 'distanceSquared', 'point', 'barycentric', 'normal'] as const) {
      expect(differences(key, found[key], want[key])).toEqual([]);
    }
    // The other direction: the body's vertices as a point cloud, the queries searching it.
    const cloud = await kernels.buildPointIndex(queries);
    const nearest = cloud.nearestPoints(positions, { maxDistance: 0.03 });
    const nearestWant = nearestPoints(buildPointIndex(queries), positions, { maxDistance: 0.03 });
    expect(differences('index', nearest.index, nearestWant.index)).toEqual([]);
    expect(differences('distance²', nearest.distanceSquared, nearestWant.distanceSquared)).toEqual([]);
  });

  it('hold two indexes at once, each in its own instance', async () => {
    const a = await kernels.buildPointIndex(randomCloud(1, 500, 'uniform'));
    const b = await kernels.buildPointIndex(randomCloud(2, 700, 'uniform'));
    const queries = randomQueries(3, 50);
    expect(a.nearestPoints(queries).index).toEqual(nearestPoints(buildPointIndex(randomCloud(1, 500, 'uniform')), queries).index);
    expect(b.nearestPoints(queries).index).toEqual(nearestPoints(buildPointIndex(randomCloud(2, 700, 'uniform')), queries).index);
  });

  it('refuse the same input with the same words', async () => {
    const cases: [() => Promise<unknown> | unknown, () => unknown][] = [
      [() => kernels.buildPointIndex(new Float32Array(0)), () => buildPointIndex(new Float32Array(0))],
      [() => kernels.buildPointIndex(Float32Array.from([0, NaN, 0])), () => buildPointIndex(Float32Array.from([0, NaN, 0]))],
      [() => kernels.buildTriangleIndex(new Float32Array(9), new Uint32Array(0)), () => buildTriangleIndex(new Float32Array(9), new Uint32Array(0))],
      [() => kernels.buildTriangleIndex(new Float32Array(9), Uint32Array.from([0, 1, 9])), () => buildTriangleIndex(new Float32Array(9), Uint32Array.from([0, 1, 9]))],
    ];
    for (const [built, reference] of cases) {
      let message = '';
      try { reference(); } catch (error) { message = (error as Error).message; }
      expect(message).not.toBe('');
      await expect(Promise.resolve().then(built)).rejects.toThrow(ClosestPointInputError);
      await expect(Promise.resolve().then(built)).rejects.toThrow(message);
    }
    const points = await kernels.buildPointIndex(new Float32Array(3));
    expect(() => points.nearestPoints(new Float32Array(3), { maxDistance: -2 })).toThrow(ClosestPointInputError);
    expect(() => points.closestPointsOnSurface(new Float32Array(3))).toThrow(/this index is over points/);
  });

  it('drop an index whose instance trapped, and say so at every later call', async () => {
    const index = await kernels.buildPointIndex(randomCloud(4, 100, 'uniform'));
    // A query count past the module's buffers, which only a raw call can ask for, runs off its memory.
    expect(() => index.callRaw((e) => e.cpNearest(1 << 30, Infinity))).toThrow(WasmKernelError);
    expect(() => index.nearestPoints(new Float32Array(3))).toThrow(/lost after an earlier failure; build it again/);
    const fresh = await kernels.buildPointIndex(randomCloud(4, 100, 'uniform'));
    expect(fresh.nearestPoints(new Float32Array(3)).index.length).toBe(1);
  });
});
