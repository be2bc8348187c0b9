/** The JS side of the WebAssembly push-out: instantiates the module, copies the topology in
 * once, then per call writes the two layers into wasm memory through typed-array views and
 * reads the result back. Same contracts as `pushOutReference` (src/postprocess/pushOut.ts) and
 * `clearSkinOverWrap` (src/postprocess/wrapClearance.ts), their TypeScript oracles. */
import type { PushOutInput, PushOutResult, PushOutSettings } from '../postprocess/pushOut';
import { PUSH_OUT_DEFAULTS } from '../postprocess/pushOut';
import { CLEARANCE_ROUNDS, CLEARANCE_ROUNDS_OUTSIDE, SPREAD_RINGS, type WrapClearanceResult } from '../postprocess/wrapClearance';
import { fetchWasmBytes, instantiateWasm } from './instantiate';

interface PushOutExports {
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
  clearSkinOverWrap(margin: number, tolerance: number, cellSize: number, triangleCount: number, containmentCell: number,
    marginRounds: number, outsideRounds: number, spreadRings: number): void;
}

export class WasmPushOut {
  private topology: { faces: Uint32Array | null; solidFaces: Uint32Array | null; offsets: Int32Array; capacity: number } | null = null;
  /** The fixed layer and settings of the last call, whose normals and grids the module keeps. */
  private lastFixed: { fixed: Float32Array; settings: PushOutSettings } | null = null;

  private constructor(private readonly exports: PushOutExports) {}

  static async fromBytes(bytes: BufferSource): Promise<WasmPushOut> {
    return new WasmPushOut((await instantiateWasm(bytes, 'push-out')) as unknown as PushOutExports);
  }

  static async fromUrl(url: string): Promise<WasmPushOut> {
    return WasmPushOut.fromBytes(await fetchWasmBytes(url, 'push-out'));
  }

  private view<T extends Float32Array | Uint32Array | Int32Array>(Kind: new (buffer: ArrayBuffer, offset: number, length: number) => T,
    pointer: number, length: number): T {
    return new Kind(this.exports.memory.buffer, pointer, length);
  }

  /** Buffers for this topology (re-made only for another mesh or more triangles), then the
   * fixed surface's triangles when they differ from the last call's. */
  private ensureTopology(input: PushOutInput): void {
    const { faces, adjacency } = input;
    const solidFaces = input.solidFaces ?? faces;
    const e = this.exports;
    const capacity = Math.max(faces.length, solidFaces.length);
    if (this.topology?.offsets !== adjacency.offsets || capacity > this.topology.capacity) {
      e.setup(adjacency.vertexCount, capacity / 3, adjacency.neighbors.length);
      this.view(Int32Array, e.offsetsPtr(), adjacency.offsets.length).set(adjacency.offsets);
      this.view(Int32Array, e.neighborsPtr(), adjacency.neighbors.length).set(adjacency.neighbors);
      this.topology = { faces: null, solidFaces: null, offsets: adjacency.offsets, capacity };
      this.lastFixed = null;
    }
    if (this.topology.faces !== faces) {
      this.view(Uint32Array, e.facesPtr(), faces.length).set(faces);
      this.topology.faces = faces;
      this.lastFixed = null;
    }
    if (this.topology.solidFaces !== solidFaces) {
      this.view(Uint32Array, e.solidFacesPtr(), solidFaces.length).set(solidFaces);
      this.topology.solidFaces = solidFaces;
      this.lastFixed = null;
    }
  }

  run(input: PushOutInput, settings: PushOutSettings = PUSH_OUT_DEFAULTS): PushOutResult {
    this.ensureTopology(input);
    const e = this.exports;
    const length = input.free.length;
    this.view(Float32Array, e.freePtr(), length).set(input.free);
    const last = this.lastFixed;
    let reuse = last !== null && last.settings === settings && last.fixed.length === length;
    for (let i = 0; reuse && i < length; i++) reuse = last!.fixed[i] === input.fixed[i];
    if (!reuse) {
      this.view(Float32Array, e.fixedPtr(), length).set(input.fixed);
      this.lastFixed = { fixed: input.fixed.slice(), settings };
    }
    const active = new Uint8Array(this.exports.memory.buffer, e.activePtr(), length / 3);
    if (input.active) active.set(input.active);
    else active.fill(1);
    e.pushOut(input.side, settings.marginM, settings.toleranceM, settings.collisionWeight, settings.closeWeight,
      settings.maxRounds, settings.marginM, settings.cellSizeM, settings.cgIterations, settings.cgTolerance, input.faces.length / 3,
      (input.solidFaces ?? input.faces).length / 3, settings.containmentCellM, reuse ? 1 : 0);
    // Views are made after the call: memory may have grown (and detached old views) inside it.
    const positions = this.view(Float32Array, e.outputPtr(), length).slice();
    return { positions, stats: { rounds: e.rounds(), initialViolations: e.initialViolations(),
      finalViolations: e.finalViolations(), projected: e.projected(), anchored: e.anchored(), outside: e.outside(), maxCollisionSet: e.maxCollisionSet() } };
  }

  /** The wrap side of a soft-tissue edit: `clearSkinOverWrap` of src/postprocess/wrapClearance.ts
   * (same contract and result), in this module. `faces` is the closed skin's triangulation. */
  clearSkinOverWrap(skin: Float32Array, wrap: Float32Array, faces: Uint32Array, active: Uint8Array, adjacency: PushOutInput['adjacency'],
    settings: PushOutSettings = PUSH_OUT_DEFAULTS): WrapClearanceResult {
    this.ensureTopology({ free: wrap, fixed: skin, faces, solidFaces: faces, adjacency, side: 1 });
    const e = this.exports;
    const length = skin.length;
    this.view(Float32Array, e.freePtr(), length).set(wrap);
    this.view(Float32Array, e.fixedPtr(), length).set(skin);
    // The fixed buffer now holds this skin, moved in place: the push-out's grids are stale.
    this.lastFixed = null;
    new Uint8Array(e.memory.buffer, e.activePtr(), length / 3).set(active);
    e.clearSkinOverWrap(settings.marginM, settings.toleranceM, settings.cellSizeM, faces.length / 3, settings.containmentCellM, CLEARANCE_ROUNDS,
      CLEARANCE_ROUNDS_OUTSIDE, SPREAD_RINGS);
    const moved = this.view(Float32Array, e.outputPtr(), length).slice();
    return { skin: moved, stats: { initialViolations: e.initialViolations(), finalViolations: e.finalViolations(), outside: e.outside(),
      rounds: e.rounds() } };
  }
}
