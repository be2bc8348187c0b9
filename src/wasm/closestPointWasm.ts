/** The JS side of the WebAssembly closest-point search (src/wasm/assembly/closestPoint.ts, in the
 * kernels module): the same contract, checks and answers as src/geometry/closestPoint.ts. Each
 * index gets an instance of the compiled module of its own, so a registration can hold the
 * model's mesh and the scan's points at once, and the instance sizes its buffers once (the
 * module's allocator never frees); queries go through in chunks of `QUERY_CHUNK`. A call that
 * traps or aborts leaves that instance in no known state: the index is dropped, a
 * WasmKernelError says so, and the next call on it is refused the same way. */
import type { ClosestPointKernel, ClosestPointSearch, IndexKind, NearestPoints, QueryOptions, SurfacePoints } from '../geometry/closestPoint';
import { checkIndexedMesh, checkIndexedPoints, checkQueries, ClosestPointInputError } from '../geometry/closestPointInput';
import { compileWasmModule, instantiateModuleAsync, WasmKernelError } from './instantiate';

/** The module's raw exports for the search. */
export interface ClosestPointExports {
  memory: WebAssembly.Memory;
  cpSetup(vertexCount: number, triangleCount: number, chunk: number): void;
  cpPositionsPtr(): number;
  cpFacesPtr(): number;
  cpQueriesPtr(): number;
  cpIndexPtr(): number;
  cpDistancePtr(): number;
  cpPointPtr(): number;
  cpBarycentricPtr(): number;
  cpNormalPtr(): number;
  cpOrderPtr(): number;
  cpNodesPtr(): number;
  cpBoundsPtr(): number;
  cpNodeCount(): number;
  cpDepth(): number;
  cpBuild(): void;
  cpNearest(count: number, limit: number): void;
  cpSurface(count: number, limit: number): void;
}

/** Queries per call into the module: its query buffers hold this many (about 1.3 MB). */
export const QUERY_CHUNK = 1 << 15;

const WHAT = 'closest-point search';

/** The tree as the module built it (copies), for comparing it with the TypeScript build. */
export interface BuiltTree {
  order: Int32Array;
  nodes: Int32Array;
  bounds: Float32Array;
  nodeCount: number;
  depth: number;
}

/** The compiled kernels module, from which each index gets its instance. */
export class WasmClosestPoint implements ClosestPointKernel {
  private constructor(private readonly module: WebAssembly.Module) {}

  static async fromBytes(bytes: BufferSource): Promise<WasmClosestPoint> {
    return new WasmClosestPoint(await compileWasmModule(bytes));
  }

  static fromModule(module: WebAssembly.Module): WasmClosestPoint {
    return new WasmClosestPoint(module);
  }

  /** A k-d tree over a point set (xyz triples), as `buildPointIndex`. */
  async buildPointIndex(positions: Float32Array): Promise<WasmSpatialIndex> {
    checkIndexedPoints(positions);
    return this.build('points', positions, new Uint32Array(0));
  }

  /** A bounding-box tree over a mesh's triangles, as `buildTriangleIndex`. */
  async buildTriangleIndex(positions: Float32Array, faces: Uint32Array): Promise<WasmSpatialIndex> {
    checkIndexedMesh(positions, faces);
    return this.build('triangles', positions, faces);
  }

  private async build(kind: IndexKind, positions: Float32Array, faces: Uint32Array): Promise<WasmSpatialIndex> {
    const exports = (await instantiateModuleAsync(this.module, WHAT)) as unknown as ClosestPointExports;
    const index = new WasmSpatialIndex(kind, kind === 'points' ? positions.length / 3 : faces.length / 3, exports);
    index.callRaw((e) => {
      e.cpSetup(positions.length / 3, faces.length / 3, QUERY_CHUNK);
      // Views after setup: it grew (and detached) the memory. Pointers are unsigned.
      new Float32Array(e.memory.buffer, e.cpPositionsPtr() >>> 0, positions.length).set(positions);
      if (faces.length > 0) new Uint32Array(e.memory.buffer, e.cpFacesPtr() >>> 0, faces.length).set(faces);
      e.cpBuild();
    });
    return index;
  }
}

/** One built index in its own instance. */
export class WasmSpatialIndex implements ClosestPointSearch {
  /** Null once a call trapped: the index is gone. */
  private exports: ClosestPointExports | null;

  constructor(readonly kind: IndexKind, readonly itemCount: number, exports: ClosestPointExports) {
    this.exports = exports;
  }

  /** Runs `work` on the raw exports; if it throws (a trap, an abort), the instance is dropped and
   * a WasmKernelError is thrown instead. Tests drive the raw exports through it too. */
  callRaw<T>(work: (exports: ClosestPointExports) => T): T {
    if (!this.exports) throw new WasmKernelError('the closest-point index was lost after an earlier failure; build it again');
    try {
      return work(this.exports);
    } catch (error) {
      this.exports = null;
      throw new WasmKernelError('the closest-point search failed; build the index again', { cause: error });
    }
  }

  private requireKind(kind: IndexKind): void {
    if (this.kind !== kind) {
      throw new ClosestPointInputError(kind === 'points'
        ? 'this index is over triangles: ask it for the closest points on its surface'
        : 'this index is over points: ask it for the nearest points');
    }
  }

  /** The nearest indexed point to each query, as `nearestPoints`. */
  nearestPoints(queries: Float32Array, options?: QueryOptions): NearestPoints {
    this.requireKind('points');
    const maxDistance = options?.maxDistance ?? Infinity;
    checkQueries(queries, maxDistance);
    const count = queries.length / 3;
    const result: NearestPoints = { index: new Int32Array(count), distanceSquared: new Float64Array(count) };
    this.callRaw((e) => {
      const buffer = e.memory.buffer;
      const input = new Float32Array(buffer, e.cpQueriesPtr() >>> 0, 3 * QUERY_CHUNK);
      const index = new Int32Array(buffer, e.cpIndexPtr() >>> 0, QUERY_CHUNK);
      const distance = new Float64Array(buffer, e.cpDistancePtr() >>> 0, QUERY_CHUNK);
      for (let start = 0; start < count; start += QUERY_CHUNK) {
        const n = Math.min(QUERY_CHUNK, count - start);
        input.set(queries.subarray(3 * start, 3 * (start + n)));
        e.cpNearest(n, maxDistance * maxDistance);
        result.index.set(index.subarray(0, n), start);
        result.distanceSquared.set(distance.subarray(0, n), start);
      }
    });
    return result;
  }

  /** The closest point on the indexed surface to each query, as `closestPointsOnSurface`. */
  closestPointsOnSurface(queries: Float32Array, options?: QueryOptions): SurfacePoints {
    this.requireKind('triangles');
    const maxDistance = options?.maxDistance ?? Infinity;
    checkQueries(queries, maxDistance);
    const count = queries.length / 3;
    const result: SurfacePoints = {
      triangle: new Int32Array(count), distanceSquared: new Float64Array(count),
      point: new Float32Array(3 * count), barycentric: new Float32Array(3 * count), normal: new Float32Array(3 * count),
    };
    this.callRaw((e) => {
      const buffer = e.memory.buffer;
      const input = new Float32Array(buffer, e.cpQueriesPtr() >>> 0, 3 * QUERY_CHUNK);
      const triangle = new Int32Array(buffer, e.cpIndexPtr() >>> 0, QUERY_CHUNK);
      const distance = new Float64Array(buffer, e.cpDistancePtr() >>> 0, QUERY_CHUNK);
      const point = new Float32Array(buffer, e.cpPointPtr() >>> 0, 3 * QUERY_CHUNK);
      const barycentric = new Float32Array(buffer, e.cpBarycentricPtr() >>> 0, 3 * QUERY_CHUNK);
      const normal = new Float32Array(buffer, e.cpNormalPtr() >>> 0, 3 * QUERY_CHUNK);
      for (let start = 0; start < count; start += QUERY_CHUNK) {
        const n = Math.min(QUERY_CHUNK, count - start);
        input.set(queries.subarray(3 * start, 3 * (start + n)));
        e.cpSurface(n, maxDistance * maxDistance);
        result.triangle.set(triangle.subarray(0, n), start);
        result.distanceSquared.set(distance.subarray(0, n), start);
        result.point.set(point.subarray(0, 3 * n), 3 * start);
        result.barycentric.set(barycentric.subarray(0, 3 * n), 3 * start);
        result.normal.set(normal.subarray(0, 3 * n), 3 * start);
      }
    });
    return result;
  }

  /** Copies of the built tree. */
  tree(): BuiltTree {
    return this.callRaw((e) => {
      const buffer = e.memory.buffer;
      const nodeCount = e.cpNodeCount();
      return {
        order: new Int32Array(buffer, e.cpOrderPtr() >>> 0, this.itemCount).slice(),
        nodes: new Int32Array(buffer, e.cpNodesPtr() >>> 0, 3 * nodeCount).slice(),
        bounds: new Float32Array(buffer, e.cpBoundsPtr() >>> 0, 6 * nodeCount).slice(),
        nodeCount,
        depth: e.cpDepth(),
      };
    });
  }
}
