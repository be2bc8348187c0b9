/** The JS side of the WebAssembly RBF warp (src/wasm/assembly/rbfWarp.ts, in the kernels module):
 * writes the points and a per-center table of position and weights into wasm memory, runs the
 * f64x2 kernel and copies the warped points out. Same contract and same bits as
 * `warpPointsReference` (src/geometry/rbf.ts), and the same checks first (a CollisionInputError
 * for what the oracle refuses too). A call that traps or aborts all the same leaves the module
 * in no known state: the instance is replaced by a fresh one of the compiled module and a
 * WasmKernelError says so; the next call gives the oracle's result. */
import type { PointWarpKernel, RbfSystem } from '../geometry/rbf';
import { validateRbfWarpInput } from '../postprocess/collisionInput';
import { compileWasmModule, instantiateModule, instantiateModuleAsync, WasmKernelError } from './instantiate';

/** The module's raw exports for the warp. */
export interface RbfWarpExports {
  memory: WebAssembly.Memory;
  rbfSetup(points: number, centers: number): void;
  rbfPointsPtr(): number;
  rbfOutputPtr(): number;
  rbfCentersPtr(): number;
  rbfAffinePtr(): number;
  rbfWarp(count: number, centers: number): void;
}

const WHAT = 'RBF warp';

export class WasmRbfWarp implements PointWarpKernel {
  /** Null only while a replacement instance could not be made (tried again at the next call). */
  private exports: RbfWarpExports | null;

  private constructor(private readonly module: WebAssembly.Module, exports: RbfWarpExports) {
    this.exports = exports;
  }

  static async fromBytes(bytes: BufferSource): Promise<WasmRbfWarp> {
    return WasmRbfWarp.fromModule(await compileWasmModule(bytes));
  }

  /** An instance of the compiled kernels module (the push-out's JS side may hold another). */
  static async fromModule(module: WebAssembly.Module): Promise<WasmRbfWarp> {
    return new WasmRbfWarp(module, (await instantiateModuleAsync(module, WHAT)) as unknown as RbfWarpExports);
  }

  /** Runs `work` on the module's raw exports; if it throws (a trap, an abort), the instance is
   * replaced and a WasmKernelError is thrown instead. The warp runs through it; tests drive the
   * raw exports through it too. */
  callRaw<T>(work: (exports: RbfWarpExports) => T): T {
    try {
      this.exports ??= instantiateModule(this.module, WHAT) as unknown as RbfWarpExports;
      return work(this.exports);
    } catch (error) {
      this.exports = null;
      try {
        this.exports = instantiateModule(this.module, WHAT) as unknown as RbfWarpExports;
      } catch {
        // Left null: the next call tries again.
      }
      throw new WasmKernelError('the bone warp failed for this body; the next body is processed afresh', { cause: error });
    }
  }

  warp(system: RbfSystem, coefficients: Float64Array, points: Float32Array, out: Float32Array): Float32Array {
    validateRbfWarpInput(system, coefficients, points, out);
    return this.callRaw((e) => {
      const k = system.centerCount;
      const n = k + 4;
      const count = points.length / 3;
      e.rbfSetup(count, k);
      // Views after setup: it may have grown (and detached) the memory. Pointers are unsigned.
      const buffer = e.memory.buffer;
      const table = new Float64Array(buffer, e.rbfCentersPtr() >>> 0, 6 * k);
      const centers = system.templateCenters;
      for (let i = 0; i < k; i++) {
        table[6 * i] = centers[3 * i]; table[6 * i + 1] = centers[3 * i + 1]; table[6 * i + 2] = centers[3 * i + 2];
        table[6 * i + 3] = coefficients[i]; table[6 * i + 4] = coefficients[n + i]; table[6 * i + 5] = coefficients[2 * n + i];
      }
      const affine = new Float64Array(buffer, e.rbfAffinePtr() >>> 0, 12);
      for (let a = 0; a < 3; a++) for (let q = 0; q < 4; q++) affine[4 * a + q] = coefficients[a * n + k + q];
      new Float32Array(buffer, e.rbfPointsPtr() >>> 0, points.length).set(points);
      e.rbfWarp(count, k);
      out.set(new Float32Array(e.memory.buffer, e.rbfOutputPtr() >>> 0, points.length));
      return out;
    });
  }
}
