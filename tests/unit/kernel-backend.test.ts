/** The one switch between the kernels' TypeScript references and their WebAssembly builds
 * (src/wasm/kernelBackend.ts): importing it loads nothing, without a built module to fetch it
 * falls back to the references, and the WebAssembly backend's kernels give the references'
 * results through the same interface the workers call. */
import { afterEach, describe, expect, it, vi } from 'vitest';
import { REFERENCE_CLOSEST_POINTS } from '../../src/geometry/closestPoint';
import { REFERENCE_POINT_WARP, type RbfSystem } from '../../src/geometry/rbf';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { REFERENCE_COLLISIONS } from '../../src/postprocess/postprocessLayers';
import { bump, icosphere, radialShape } from './meshFixtures';
import { compileWasm } from './wasmBuild';

afterEach(() => {
  vi.restoreAllMocks();
  vi.resetModules();
});

describe('kernel backend', () => {
  it('fetches and compiles nothing when imported', async () => {
    const fetched = vi.spyOn(globalThis, 'fetch');
    const compiled = vi.spyOn(WebAssembly, 'compile');
    const backend = await import('../../src/wasm/kernelBackend');
    expect(typeof backend.kernelBackend).toBe('function');
    expect(fetched).not.toHaveBeenCalled();
    expect(compiled).not.toHaveBeenCalled();
  });

  it('falls back to the TypeScript references when the module cannot be fetched, and keeps its choice', async () => {
    vi.spyOn(globalThis, 'fetch').mockRejectedValue(new Error('offline'));
    const { kernelBackend, TYPESCRIPT_KERNELS } = await import('../../src/wasm/kernelBackend');
    // The same module instances as the backend's (modules are reset between these tests).
    const references = { collisions: (await import('../../src/postprocess/postprocessLayers')).REFERENCE_COLLISIONS,
      pointWarp: (await import('../../src/geometry/rbf')).REFERENCE_POINT_WARP,
      closestPoints: (await import('../../src/geometry/closestPoint')).REFERENCE_CLOSEST_POINTS };
    const first = await kernelBackend();
    expect(first).toBe(TYPESCRIPT_KERNELS);
    expect(first.name).toBe('typescript');
    expect(first.collisions).toBe(references.collisions);
    expect(first.pointWarp).toBe(references.pointWarp);
    expect(first.closestPoints).toBe(references.closestPoints);
    expect(await kernelBackend()).toBe(first);
  });

  it('the WebAssembly kernels equal the references through the switch', async () => {
    const { wasmKernels } = await import('../../src/wasm/kernelBackend');
    const wasm = await wasmKernels(await WebAssembly.compile(compileWasm()));
    expect(wasm.name).toBe('wasm');
    const unit = icosphere(3);
    const adjacency = vertexAdjacency(unit.faces, unit.positions.length / 3);
    const input = { free: radialShape(unit, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z)), fixed: radialShape(unit, () => 0.15),
      faces: unit.faces, adjacency, side: 1 as const };
    const reference = REFERENCE_COLLISIONS.pushOut(input);
    const built = wasm.collisions.pushOut(input);
    expect(built.stats).toEqual(reference.stats);
    expect(Array.from(built.positions)).toEqual(Array.from(reference.positions));
    // A small warp: four centers, weights and an affine part.
    const system = { centerCount: 4, templateCenters: Float32Array.from([0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1]) } as RbfSystem;
    const coefficients = Float64Array.from({ length: 3 * 8 }, (_, i) => Math.sin(i + 1) * 0.01);
    const points = radialShape(unit, () => 0.2);
    const expected = REFERENCE_POINT_WARP.warp(system, coefficients, points, new Float32Array(points.length));
    expect(Array.from(wasm.pointWarp.warp(system, coefficients, points, new Float32Array(points.length)))).toEqual(Array.from(expected));
    // The closest points on the sphere's surface and among its vertices, from points around it.
    const queries = radialShape(unit, (x, y) => 0.2 + 0.05 * x * y).map((c, i) => c + 0.01 * Math.sin(7 * i));
    const [surface, surfaceReference] = await Promise.all([wasm.closestPoints, REFERENCE_CLOSEST_POINTS]
      .map((kernel) => kernel.buildTriangleIndex(input.fixed, unit.faces)));
    expect(surface.closestPointsOnSurface(queries)).toEqual(surfaceReference.closestPointsOnSurface(queries));
    const [cloud, cloudReference] = await Promise.all([wasm.closestPoints, REFERENCE_CLOSEST_POINTS]
      .map((kernel) => kernel.buildPointIndex(input.fixed)));
    expect(cloud.nearestPoints(queries, { maxDistance: 0.06 })).toEqual(cloudReference.nearestPoints(queries, { maxDistance: 0.06 }));
    await expect(wasm.closestPoints.buildPointIndex(new Float32Array(0))).rejects.toThrow(/there are none/);
    await expect(REFERENCE_CLOSEST_POINTS.buildPointIndex(new Float32Array(0))).rejects.toThrow(/there are none/);
  });
});
