import { beforeAll, describe, expect, it } from 'vitest';
import { decodeFloat32 } from '../../src/io/base64';
import { luSolveInPlace, parseRbfSystem, rbfCoefficients, warpPoints, warpPointsReference, type RbfJson, type RbfSystem } from '../../src/geometry/rbf';
import { WasmRbfWarp } from '../../src/wasm/rbfWarpWasm';
import { compileWasm } from './wasmBuild';
import { hasBundleFile, readBundleJson, sexes } from './bundleFiles';

/** Oracle: dense LU with partial pivoting in scipy.linalg.lu_factor's layout. */
function luFactor(matrix: Float64Array, n: number): { lu: Float64Array; pivots: Int32Array } {
  const lu = matrix.slice();
  const pivots = new Int32Array(n);
  for (let k = 0; k < n; k++) {
    let p = k;
    for (let i = k + 1; i < n; i++) if (Math.abs(lu[i * n + k]) > Math.abs(lu[p * n + k])) p = i;
    pivots[k] = p;
    if (p !== k) for (let j = 0; j < n; j++) [lu[k * n + j], lu[p * n + j]] = [lu[p * n + j], lu[k * n + j]];
    for (let i = k + 1; i < n; i++) {
      lu[i * n + k] /= lu[k * n + k];
      for (let j = k + 1; j < n; j++) lu[i * n + j] -= lu[i * n + k] * lu[k * n + j];
    }
  }
  return { lu, pivots };
}

function seededRandom(seed: number): () => number {
  let state = seed >>> 0;
  return () => ((state = (state * 1664525 + 1013904223) >>> 0) / 2 ** 32);
}

/** A small triharmonic system over random centers (the wrap is the centers themselves). */
function syntheticSystem(k: number): { system: RbfSystem; matrix: Float64Array } {
  const random = seededRandom(7);
  const centers = new Float32Array(3 * k).map(() => random() - 0.5);
  const n = k + 4;
  const matrix = new Float64Array(n * n);
  for (let i = 0; i < k; i++) {
    for (let j = 0; j < k; j++) {
      const r = Math.hypot(centers[3 * i] - centers[3 * j], centers[3 * i + 1] - centers[3 * j + 1],
        centers[3 * i + 2] - centers[3 * j + 2]);
      matrix[i * n + j] = r ** 3;
    }
    const polynomial = [1, centers[3 * i], centers[3 * i + 1], centers[3 * i + 2]];
    polynomial.forEach((value, q) => {
      matrix[i * n + k + q] = value;
      matrix[(k + q) * n + i] = value;
    });
  }
  const { lu, pivots } = luFactor(matrix, n);
  return {
    matrix,
    system: { centerCount: k, centers: Int32Array.from({ length: k }, (_, i) => i), templateCenters: centers,
      lu: Float32Array.from(lu), pivots, templateWrap: null },
  };
}

describe('RBF warp', () => {
  it('LU back-substitution solves the system it factorized', () => {
    const { system, matrix } = syntheticSystem(20);
    const n = 24;
    const x = Float64Array.from({ length: n }, (_, i) => Math.sin(i));
    const b = new Float64Array(n);
    for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) b[i] += matrix[i * n + j] * x[j];
    const solved = luSolveInPlace(system.lu, system.pivots, b);
    for (let i = 0; i < n; i++) expect(solved[i]).toBeCloseTo(x[i], 3);
  });

  it('interpolates the centers and reproduces an affine motion everywhere', () => {
    const { system } = syntheticSystem(30);
    const affine = (x: number, y: number, z: number): [number, number, number] =>
      [1.02 * x + 0.01 * y + 0.03, y - 0.02 * z, 0.98 * z + 0.05 * x - 0.01];
    const wrap = new Float32Array(system.templateCenters.length);
    for (let i = 0; i < wrap.length; i += 3) {
      wrap.set(affine(system.templateCenters[i], system.templateCenters[i + 1], system.templateCenters[i + 2]), i);
    }
    const coefficients = rbfCoefficients(system, wrap);
    const warpedCenters = warpPoints(system, coefficients, system.templateCenters);
    for (let i = 0; i < wrap.length; i++) expect(Math.abs(warpedCenters[i] - wrap[i])).toBeLessThan(1e-4);
    const probe = new Float32Array([0.1, 0.2, -0.3, -0.4, 0.0, 0.25]);
    const warpedProbe = warpPoints(system, coefficients, probe);
    for (let p = 0; p < probe.length; p += 3) {
      const expected = affine(probe[p], probe[p + 1], probe[p + 2]);
      for (let c = 0; c < 3; c++) expect(Math.abs(warpedProbe[p + c] - expected[c])).toBeLessThan(1e-4);
    }
  });

  describe.each(sexes)('%s bundle rbf.json', (sex) => {
    const file = `${sex}/rbf.json`;
    it.skipIf(!hasBundleFile(file))('reproduces its test vector to 0.01 mm', () => {
      const json = readBundleJson<RbfJson>(file);
      expect(json.test, 'rbf.json has a test vector').toBeDefined();
      const test = json.test!;
      const system = parseRbfSystem(json);
      expect(system.lu.length).toBe(json.system_size ** 2);
      const skeleton = readBundleJson<{ vertices_f32_base64: string }>(`${sex}/skeleton.json`);
      const bones = decodeFloat32(skeleton.vertices_f32_base64);
      const picked = new Float32Array(test.bone_indices.length * 3);
      test.bone_indices.forEach((v, i) => picked.set(bones.subarray(3 * v, 3 * v + 3), 3 * i));
      const coefficients = rbfCoefficients(system, decodeFloat32(test.wrap_f32_base64));
      const warped = warpPoints(system, coefficients, picked);
      const expected = decodeFloat32(test.expected_f32_base64);
      let worst = 0;
      for (let i = 0; i < expected.length; i++) worst = Math.max(worst, Math.abs(warped[i] - expected[i]));
      console.log(`${sex} RBF test vector: worst ${(worst * 1000).toFixed(5)} mm over ${test.bone_indices.length} bones`);
      expect(worst).toBeLessThan(1e-5);
    });
  });

  describe('WebAssembly kernel', () => {
    let kernel: WasmRbfWarp;
    beforeAll(async () => {
      kernel = await WasmRbfWarp.fromBytes(compileWasm());
    }, 60_000);
    const worst = (a: Float32Array, b: Float32Array): number => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);

    it('equals the TypeScript warp on a synthetic system, any point count (SIMD tail)', () => {
      const { system } = syntheticSystem(30);
      const wrap = system.templateCenters.map((v, i) => v + 0.01 * Math.sin(7 * i));
      const coefficients = rbfCoefficients(system, wrap);
      for (const count of [1, 3, 4, 5, 37]) {
        const points = Float32Array.from({ length: 3 * count }, (_, i) => 0.6 * Math.cos(1.7 * i + 0.3));
        expect(worst(kernel.warp(system, coefficients, points, new Float32Array(points.length)),
          warpPointsReference(system, coefficients, points))).toBeLessThan(1e-6);
      }
    });

    it.each(sexes)('equals the TypeScript warp on every bone of the %s bundle (to 1e-6 m)', (sex) => {
      if (!hasBundleFile(`${sex}/rbf.json`)) return;
      const json = readBundleJson<RbfJson>(`${sex}/rbf.json`);
      const system = parseRbfSystem(json);
      const bones = decodeFloat32(readBundleJson<{ vertices_f32_base64: string }>(`${sex}/skeleton.json`).vertices_f32_base64);
      const coefficients = rbfCoefficients(system, decodeFloat32(json.test!.wrap_f32_base64));
      const reference = warpPointsReference(system, coefficients, bones);
      const t = performance.now();
      const built = kernel.warp(system, coefficients, bones, new Float32Array(bones.length));
      const wasmMs = performance.now() - t;
      const t2 = performance.now();
      warpPointsReference(system, coefficients, bones);
      console.log(`${sex} RBF warp of ${bones.length / 3} bone vertices: wasm ${wasmMs.toFixed(1)} ms, TypeScript ${(performance.now() - t2).toFixed(1)} ms`);
      expect(worst(built, reference)).toBeLessThan(1e-6);
    });
  });
});
