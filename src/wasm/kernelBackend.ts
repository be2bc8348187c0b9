/** The one switch between the two builds of every kernel that has both: the collision steps
 * (push-out, wrap clearance), the RBF point warp and the closest-point search of registration. The TypeScript references are the oracles
 * and the fallback; the WebAssembly builds give the same results, faster. Which one runs is
 * decided here alone: the built module when `npm run build:wasm` made it and it instantiates,
 * else the references.
 *
 * Importing this module fetches and compiles nothing: a thread that runs kernels asks for
 * `kernelBackend()` once (the model and collision workers do, as they load), and the module is
 * fetched and compiled at that first call. Callers pass the backend's kernels to the steps
 * (`postprocessLayers`, `warpPoints`, `embedBones`), which default to the references. */
import { REFERENCE_CLOSEST_POINTS, type ClosestPointKernel } from '../geometry/closestPoint';
import { REFERENCE_POINT_WARP, type PointWarpKernel } from '../geometry/rbf';
import { REFERENCE_COLLISIONS, type CollisionSteps } from '../postprocess/postprocessLayers';
import { WasmClosestPoint } from './closestPointWasm';
import { compileWasmModule, fetchWasmBytes } from './instantiate';
import { WasmPushOut } from './pushOutWasm';
import { WasmRbfWarp } from './rbfWarpWasm';
import { kernelsWasmUrl } from './wasmAsset';

export type KernelBackendName = 'wasm' | 'typescript';

export interface KernelBackend {
  readonly name: KernelBackendName;
  readonly collisions: CollisionSteps;
  readonly pointWarp: PointWarpKernel;
  readonly closestPoints: ClosestPointKernel;
}

export const TYPESCRIPT_KERNELS: KernelBackend = {
  name: 'typescript', collisions: REFERENCE_COLLISIONS, pointWarp: REFERENCE_POINT_WARP, closestPoints: REFERENCE_CLOSEST_POINTS,
};

/** The WebAssembly kernels of one compiled module (each JS side holds an instance of its own,
 * each closest-point index too: a trap replaces or drops that instance alone). */
export async function wasmKernels(module: WebAssembly.Module): Promise<KernelBackend> {
  const [pushOut, pointWarp] = await Promise.all([WasmPushOut.fromModule(module), WasmRbfWarp.fromModule(module)]);
  return {
    name: 'wasm',
    collisions: {
      pushOut: (input) => pushOut.run(input),
      clearSkinOverWrap: (skin, wrap, faces, active, adjacency) => pushOut.clearSkinOverWrap(skin, wrap, faces, active, adjacency),
    },
    pointWarp,
    closestPoints: WasmClosestPoint.fromModule(module),
  };
}

/** The built module's kernels, or the references when there is no built module, no fetch
 * (node), or it fails to load. */
async function loadKernels(url: string | null): Promise<KernelBackend> {
  if (!url || typeof fetch !== 'function') return TYPESCRIPT_KERNELS;
  try {
    return await wasmKernels(await compileWasmModule(await fetchWasmBytes(url, 'kernels')));
  } catch {
    return TYPESCRIPT_KERNELS;
  }
}

let chosen: Promise<KernelBackend> | null = null;

/** This thread's kernels, chosen at the first call and kept. */
export function kernelBackend(): Promise<KernelBackend> {
  chosen ??= loadKernels(kernelsWasmUrl);
  return chosen;
}
