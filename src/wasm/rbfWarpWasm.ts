/** The JS side of the WebAssembly RBF warp (src/wasm/rbfWarp.ts, in the push-out module):
 * writes the points and a per-center table of position and weights into wasm memory, runs the
 * f64x2 kernel and copies the warped points out. Same contract and same bits as
 * `warpPointsReference` (src/geometry/rbf.ts). */
import type { PointWarpKernel, RbfSystem } from '../geometry/rbf';
import { fetchWasmBytes, instantiateWasm } from './instantiate';

interface RbfWarpExports {
  memory: WebAssembly.Memory;
  rbfSetup(points: number, centers: number): void;
  rbfPointsPtr(): number;
  rbfOutputPtr(): number;
  rbfCentersPtr(): number;
  rbfAffinePtr(): number;
  rbfWarp(count: number, centers: number): void;
}

export class WasmRbfWarp implements PointWarpKernel {
  private constructor(private readonly exports: RbfWarpExports) {}

  static async fromBytes(bytes: BufferSource): Promise<WasmRbfWarp> {
    return new WasmRbfWarp((await instantiateWasm(bytes, 'RBF warp')) as unknown as RbfWarpExports);
  }

  static async fromUrl(url: string): Promise<WasmRbfWarp> {
    return WasmRbfWarp.fromBytes(await fetchWasmBytes(url, 'RBF warp'));
  }

  warp(system: RbfSystem, coefficients: Float64Array, points: Float32Array, out: Float32Array): Float32Array {
    const e = this.exports;
    const k = system.centerCount;
    const n = k + 4;
    const count = points.length / 3;
    e.rbfSetup(count, k);
    // Views after setup: it may have grown (and detached) the memory.
    const buffer = e.memory.buffer;
    const table = new Float64Array(buffer, e.rbfCentersPtr(), 6 * k);
    const centers = system.templateCenters;
    for (let i = 0; i < k; i++) {
      table[6 * i] = centers[3 * i]; table[6 * i + 1] = centers[3 * i + 1]; table[6 * i + 2] = centers[3 * i + 2];
      table[6 * i + 3] = coefficients[i]; table[6 * i + 4] = coefficients[n + i]; table[6 * i + 5] = coefficients[2 * n + i];
    }
    const affine = new Float64Array(buffer, e.rbfAffinePtr(), 12);
    for (let a = 0; a < 3; a++) for (let q = 0; q < 4; q++) affine[4 * a + q] = coefficients[a * n + k + q];
    new Float32Array(buffer, e.rbfPointsPtr(), points.length).set(points);
    e.rbfWarp(count, k);
    out.set(new Float32Array(e.memory.buffer, e.rbfOutputPtr(), points.length));
    return out;
  }
}
