/** The collision steps a worker runs: the WebAssembly build when `npm run build` made it and it
 * instantiates, else the TypeScript reference (same results; the reference is the oracle). */
import { REFERENCE_COLLISIONS, type CollisionSteps } from '../postprocess/postprocessLayers';
import { WasmPushOut } from './pushOutWasm';
import { pushOutWasmUrl } from './wasmAsset';

export interface CollisionEngine {
  steps: CollisionSteps;
  backend: 'wasm' | 'typescript';
  /** The WebAssembly module itself (null on the TypeScript path), for the bench's race. */
  wasm: WasmPushOut | null;
}

export async function loadCollisionEngine(): Promise<CollisionEngine> {
  if (!pushOutWasmUrl) return { steps: REFERENCE_COLLISIONS, backend: 'typescript', wasm: null };
  try {
    const engine = await WasmPushOut.fromUrl(pushOutWasmUrl);
    return { steps: wasmCollisionSteps(engine), backend: 'wasm', wasm: engine };
  } catch {
    return { steps: REFERENCE_COLLISIONS, backend: 'typescript', wasm: null };
  }
}

/** The two collision steps run by one instantiated WebAssembly module. */
export function wasmCollisionSteps(engine: WasmPushOut): CollisionSteps {
  return {
    pushOut: (input) => engine.run(input),
    clearSkinOverWrap: (skin, wrap, faces, active, adjacency) => engine.clearSkinOverWrap(skin, wrap, faces, active, adjacency),
  };
}
