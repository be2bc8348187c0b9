/** The post-processing on bodies of the committed bundle: random bodies at 2σ whose decoded
 * wrap pierces the skin deep into the thigh crease, where projecting onto the closest point
 * left wrap vertices outside the skin (body 16 of the bench's seed); and soft-tissue edits
 * whose pushed-out skin folds at the armpit, where covering a wrap vertex along the
 * closest-point direction flip-flopped one skin triangle between two wrap vertices round after
 * round. Skipped without the bundle. */
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web/wasm';
import { beforeAll, describe, expect, it } from 'vitest';
import { decodeInt32, decodeUint8 } from '../../src/io/base64';
import type { HeadStitchJson, ModelInfo, TopologyJson } from '../../src/model/bundleTypes';
import { decoderPartFeed } from '../../src/model/decoderParts';
import { codeSampler, sampleCode, seededUniform } from '../../src/model/latentSpace';
import { pointsOutside, solidContainment } from '../../src/postprocess/containment';
import { parseHeadStitch } from '../../src/postprocess/headStitch';
import { ALL_STEPS, postprocessLayers, REFERENCE_COLLISIONS, resolveCollisions } from '../../src/postprocess/postprocessLayers';
import { buildCollisionTopology, buildPostprocessTopology } from '../../src/postprocess/postprocessTopology';
import { wasmKernels, type KernelBackend } from '../../src/wasm/kernelBackend';
import { bundlePath, hasBundleFile, readBundleJson } from './bundleFiles';
import { compileWasm } from './wasmBuild';

const files = ['model.json', 'topology.json', 'head_stitch.json', 'decoder.onnx'];

/** The committed female decoder in onnxruntime-web's WebAssembly backend (one thread). */
async function openFemaleDecoder() {
  ort.env.wasm.numThreads = 1;
  ort.env.wasm.wasmBinary = readFileSync('node_modules/onnxruntime-web/dist/ort-wasm-simd-threaded.wasm');
  const info: ModelInfo = JSON.parse(readFileSync(bundlePath('female/model.json'), 'utf8'));
  const topology: TopologyJson = JSON.parse(readFileSync(bundlePath('female/topology.json'), 'utf8'));
  const session = await ort.InferenceSession.create(readFileSync(bundlePath('female/decoder.onnx')), { executionProviders: ['wasm'], logSeverityLevel: 3 });
  const decode = async (code: number[]): Promise<Float32Array> => {
    const part = decoderPartFeed(info.decoder, 'both', 'female/model.json');
    const results = await session.run({ [info.decoder.input]: new ort.Tensor('float32', Float32Array.from(code), [1, code.length]),
      [part.input]: new ort.Tensor('int64', part.value, []) });
    return (results[session.outputNames[0]].data as Float32Array).slice();
  };
  return { info, topology, session, decode };
}

describe.skipIf(!files.every((f) => hasBundleFile(`female/${f}`)))('post-processing random female bodies at 2σ', () => {
  it.each([16, 20])('body %i of the bench seed: no wrap vertex outside the skin (skin fixed)', async (k) => {
    const { info, topology, session, decode } = await openFemaleDecoder();
    const n = info.vertex_count;
    const post = buildPostprocessTopology(new Uint32Array(decodeInt32(topology.faces_i32_base64!)), n, decodeUint8(topology.e_mask_u8_base64!),
      decodeInt32(topology.mirror_pairs_i32_base64!), parseHeadStitch(readBundleJson<HeadStitchJson>('female/head_stitch.json'), n));
    // The bench's random bodies: scripts/bench-scan.mjs, seed 20261214 + k, every latent at 2σ.
    const decoded = await decode(sampleCode(info.latents, info.latents.map((l) => l.mean), 2, 'all', seededUniform(20261214 + k)));
    const skin = decoded.slice(0, 3 * n), wrap = decoded.slice(3 * n);
    const result = postprocessLayers(skin, wrap, post, { ...ALL_STEPS, stitchHead: false }, 'skin', REFERENCE_COLLISIONS);
    const solid = solidContainment(result.skin, post.faces);
    expect(pointsOutside(solidContainment(skin, post.faces), wrap, post.collisionActive).length).toBeGreaterThan(100);
    expect(pointsOutside(solid, result.wrap, post.collisionActive).length).toBe(0);
    expect(result.pushOut?.outside).toBe(0);
    await session.release();
  }, 120_000);
});

describe.skipIf(!files.every((f) => hasBundleFile(`female/${f}`)))('soft-tissue edits of female bodies (wrap fixed)', () => {
  let wasm: KernelBackend;
  beforeAll(async () => {
    wasm = await wasmKernels(await WebAssembly.compile(compileWasm()));
  }, 60_000);
  // Soft-tissue-only codes as the app samples them (the Playwright test's body is 1σ, seed 703).
  it.each([[1, 703], [2, 3], [2, 6]])('%iσ, seed %i: the WebAssembly collision step equals the oracle', async (sigma, seed) => {
    const { info, topology, session, decode } = await openFemaleDecoder();
    const n = info.vertex_count;
    const inE = decodeUint8(topology.e_mask_u8_base64!);
    const collision = buildCollisionTopology(new Uint32Array(decodeInt32(topology.faces_i32_base64!)), n, inE);
    const code = sampleCode(info.latents, info.mean_code, sigma, 'soft', seededUniform(seed), codeSampler(info.latents, info.code_correlation));
    const decoded = await decode(code);
    const skin = decoded.slice(0, 3 * n), wrap = decoded.slice(3 * n);
    const reference = resolveCollisions(skin, wrap, collision, 'wrap', REFERENCE_COLLISIONS);
    const built = resolveCollisions(skin, wrap, collision, 'wrap', wasm.collisions);
    console.log(`${sigma}σ seed ${seed}: wrap clearance ${JSON.stringify(reference.clearance)}`);
    expect(reference.clearance!.initialViolations).toBeGreaterThan(100);
    expect(built.clearance).toEqual(reference.clearance);
    expect(Array.from(built.skin)).toEqual(Array.from(reference.skin));
    if (sigma === 1) expect(reference.clearance!.outside).toBe(0);
    await session.release();
  }, 120_000);
});
