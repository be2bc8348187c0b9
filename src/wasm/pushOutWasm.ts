/** The JS side of the WebAssembly push-out: instantiates the module, copies the topology in
 * once, then per call writes the two layers into wasm memory through typed-array views and
 * reads the result back. Same contracts as `pushOutReference` (src/postprocess/pushOut.ts) and
 * `clearSkinOverWrap` (src/postprocess/wrapClearance.ts), their TypeScript oracles: the same
 * checks first (collisionInput.ts), so both refuse the same input with the same
 * CollisionInputError. A call that traps or aborts all the same (a bug, or memory the browser
 * would not grow) leaves the module's allocator and buffers in no known state: the instance is
 * replaced by a fresh one of the compiled module and a WasmKernelError says so; the topology is
 * copied in again at the next call, which gives the oracle's result. */
import { CollisionInputError, movedSkinMessage, validatePushOutInput, validateWrapClearanceInput } from '../postprocess/collisionInput';
import type { PushOutInput, PushOutResult, PushOutSettings } from '../postprocess/pushOut';
import { PUSH_OUT_DEFAULTS } from '../postprocess/pushOut';
import { CLEARANCE_ROUNDS, CLEARANCE_ROUNDS_OUTSIDE, SPREAD_RINGS, type WrapClearanceResult } from '../postprocess/wrapClearance';
import { compileWasmModule, instantiateModule, instantiateModuleAsync, WasmKernelError } from './instantiate';

/** The module's raw exports for the push-out and the wrap clearance. */
export interface PushOutExports {
  memory: WebAssembly.Memory;
  setup(vertexCount: number, triangles: number, adjacencyLength: number): void;
  freePtr(): number;
  activePtr(): number;
  fixedPtr(): number;
  outputPtr(): number;
  facesPtr(): number;
  solidFacesPtr(): number;
  offsetsPtr(): number;
  neighborsPtr(): number;
  rounds(): number;
  initialViolations(): number;
  finalViolations(): number;
  projected(): number;
  anchored(): number;
  outside(): number;
  maxCollisionSet(): number;
  pushOut(side: number, margin: number, tolerance: number, collisionWeight: number, closeWeight: number,
    maxRounds: number, radius: number, cellSize: number, cgIterations: number, cgTolerance: number, triangleCount: number,
    solidTriangleCount: number, containmentCell: number, reuseFixed: number): void;
  /** 0, or the round at which the moved skin outgrew the grids' limits. */
  clearSkinOverWrap(margin: number, tolerance: number, cellSize: number, triangleCount: number, containmentCell: number,
    marginRounds: number, outsideRounds: number, spreadRings: number): number;
}

const WHAT = 'push-out';

export class WasmPushOut {
  private topology: { faces: Uint32Array | null; solidFaces: Uint32Array | null; offsets: Int32Array; neighbors: Int32Array;
    capacity: number } | null = null;
  /** The fixed layer and settings of the last call, whose normals and grids the module keeps. */
  private lastFixed: { fixed: Float32Array; settings: PushOutSettings } | null = null;
  /** Null only while a replacement instance could not be made (tried again at the next call). */
  private exports: PushOutExports | null;
  /** Whether `exports` has had buffers set up: the module's allocator never frees, so another
   * topology gets a fresh instance rather than a second set of buffers. */
  private setUp = false;

  private constructor(private readonly module: WebAssembly.Module, exports: PushOutExports) {
    this.exports = exports;
  }

  static async fromBytes(bytes: BufferSource): Promise<WasmPushOut> {
    return WasmPushOut.fromModule(await compileWasmModule(bytes));
  }

  /** An instance of the compiled kernels module (the RBF warp's JS side may hold another). */
  static async fromModule(module: WebAssembly.Module): Promise<WasmPushOut> {
    return new WasmPushOut(module, (await instantiateModuleAsync(module, WHAT)) as unknown as PushOutExports);
  }

  /** Runs `work` on the module's raw exports, for tests that drive them directly, under the
   * steps' own fault handling; what it leaves in the instance is not trusted afterwards. */
  callRaw<T>(work: (exports: PushOutExports) => T): T {
    return this.guarded((e) => {
      this.topology = null;
      this.lastFixed = null;
      this.setUp = true;
      return work(e);
    });
  }

  /** Runs `work` on the exports; if it throws (a trap, an abort), the instance is replaced,
   * nothing it held is trusted, and a WasmKernelError is thrown instead. */
  private guarded<T>(work: (exports: PushOutExports) => T): T {
    try {
      this.exports ??= instantiateModule(this.module, WHAT) as unknown as PushOutExports;
      return work(this.exports);
    } catch (error) {
      this.topology = null;
      this.lastFixed = null;
      this.exports = null;
      this.setUp = false;
      try {
        this.exports = instantiateModule(this.module, WHAT) as unknown as PushOutExports;
      } catch {
        // Left null: the next call tries again.
      }
      throw new WasmKernelError('the collision step failed for this body; the next body is processed afresh', { cause: error });
    }
  }

  /** A view on the module's memory; its pointers are unsigned (`>>> 0`: one past 2 GiB would
   * read as negative). */
  private view<T extends Float32Array | Uint32Array | Int32Array | Uint8Array>(e: PushOutExports,
    Kind: new (buffer: ArrayBuffer, offset: number, length: number) => T, pointer: number, length: number): T {
    return new Kind(e.memory.buffer, pointer >>> 0, length);
  }

  /** Buffers for this topology (re-made only for another mesh or more triangles, in a fresh
   * instance), then the fixed surface's triangles when they differ from the last call's.
   * Returns the exports to use. */
  private ensureTopology(input: PushOutInput): PushOutExports {
    const { faces, adjacency } = input;
    const solidFaces = input.solidFaces ?? faces;
    const capacity = Math.max(faces.length, solidFaces.length);
    if (this.topology?.offsets !== adjacency.offsets || this.topology.neighbors !== adjacency.neighbors || capacity > this.topology.capacity) {
      this.topology = null;
      this.lastFixed = null;
      if (this.setUp) {
        this.exports = null;
        this.setUp = false;
        this.exports = instantiateModule(this.module, WHAT) as unknown as PushOutExports;
      }
      const e = this.exports!;
      this.setUp = true;
      e.setup(adjacency.vertexCount, capacity / 3, adjacency.neighbors.length);
      this.view(e, Int32Array, e.offsetsPtr(), adjacency.offsets.length).set(adjacency.offsets);
      this.view(e, Int32Array, e.neighborsPtr(), adjacency.neighbors.length).set(adjacency.neighbors);
      this.topology = { faces: null, solidFaces: null, offsets: adjacency.offsets, neighbors: adjacency.neighbors, capacity };
    }
    const e = this.exports!;
    if (this.topology.faces !== faces) {
      this.view(e, Uint32Array, e.facesPtr(), faces.length).set(faces);
      this.topology.faces = faces;
      this.lastFixed = null;
    }
    if (this.topology.solidFaces !== solidFaces) {
      this.view(e, Uint32Array, e.solidFacesPtr(), solidFaces.length).set(solidFaces);
      this.topology.solidFaces = solidFaces;
      this.lastFixed = null;
    }
    return e;
  }

  /** The push-out; throws a CollisionInputError for an input the oracle refuses too. */
  run(input: PushOutInput, settings: PushOutSettings = PUSH_OUT_DEFAULTS): PushOutResult {
    validatePushOutInput(input, settings);
    return this.guarded(() => {
      const e = this.ensureTopology(input);
      const length = input.free.length;
      this.view(e, Float32Array, e.freePtr(), length).set(input.free);
      const last = this.lastFixed;
      let reuse = last !== null && last.settings === settings && last.fixed.length === length;
      for (let i = 0; reuse && i < length; i++) reuse = last!.fixed[i] === input.fixed[i];
      if (!reuse) this.view(e, Float32Array, e.fixedPtr(), length).set(input.fixed);
      const active = this.view(e, Uint8Array, e.activePtr(), length / 3);
      if (input.active) active.set(input.active);
      else active.fill(1);
      e.pushOut(input.side, settings.marginM, settings.toleranceM, settings.collisionWeight, settings.closeWeight,
        settings.maxRounds, settings.marginM, settings.cellSizeM, settings.cgIterations, settings.cgTolerance, input.faces.length / 3,
        (input.solidFaces ?? input.faces).length / 3, settings.containmentCellM, reuse ? 1 : 0);
      // Kept once the call returned (a call that throws forgets it with the instance).
      if (!reuse) this.lastFixed = { fixed: input.fixed.slice(), settings };
      // Views are made after the call: memory may have grown (and detached old views) inside it.
      const positions = this.view(e, Float32Array, e.outputPtr(), length).slice();
      return { positions, stats: { rounds: e.rounds(), initialViolations: e.initialViolations(),
        finalViolations: e.finalViolations(), projected: e.projected(), anchored: e.anchored(), outside: e.outside(), maxCollisionSet: e.maxCollisionSet() } };
    });
  }

  /** The wrap side of a soft-tissue edit: `clearSkinOverWrap` of src/postprocess/wrapClearance.ts
   * (same contract and result, the same CollisionInputError), in this module. `faces` is the
   * closed skin's triangulation. */
  clearSkinOverWrap(skin: Float32Array, wrap: Float32Array, faces: Uint32Array, active: Uint8Array, adjacency: PushOutInput['adjacency'],
    settings: PushOutSettings = PUSH_OUT_DEFAULTS): WrapClearanceResult {
    validateWrapClearanceInput(skin, wrap, faces, active, adjacency, settings);
    const stopped = this.guarded(() => {
      const e = this.ensureTopology({ free: wrap, fixed: skin, faces, solidFaces: faces, adjacency, side: 1 });
      const length = skin.length;
      this.view(e, Float32Array, e.freePtr(), length).set(wrap);
      // The fixed buffer now holds this skin, moved in place: the push-out's grids are stale.
      this.lastFixed = null;
      this.view(e, Float32Array, e.fixedPtr(), length).set(skin);
      this.view(e, Uint8Array, e.activePtr(), length / 3).set(active);
      const round = e.clearSkinOverWrap(settings.marginM, settings.toleranceM, settings.cellSizeM, faces.length / 3, settings.containmentCellM,
        CLEARANCE_ROUNDS, CLEARANCE_ROUNDS_OUTSIDE, SPREAD_RINGS);
      if (round !== 0) return round;
      const moved = this.view(e, Float32Array, e.outputPtr(), length).slice();
      return { skin: moved, stats: { initialViolations: e.initialViolations(), finalViolations: e.finalViolations(), outside: e.outside(),
        rounds: e.rounds() } };
    });
    // The module stopped where the oracle's checkMovedSkin throws: the same error, and the
    // instance is sound (it only declined to build the grids).
    if (typeof stopped === 'number') throw new CollisionInputError(movedSkinMessage(stopped));
    return stopped;
  }
}
