/** The post-processing on bodies of the committed bundle: random bodies at 2σ whose decoded
 * wrap pierces the skin deep into the thigh crease, where projecting onto the closest point
 * left wrap vertices outside the skin (body 16 of the bench's seed). Skipped without the bundle. */
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web/wasm';
import { describe, expect, it } from 'vitest';
import { decodeInt32, decodeUint8 } from '../../src/geometry/base64';
import type { HeadStitchJson, ModelInfo, TopologyJson } from '../../src/model/bundleTypes';
import { sampleCode, seededUniform } from '../../src/model/latentSpace';
import { pointsOutside, solidContainment } from '../../src/postprocess/containment';
import { parseHeadStitch } from '../../src/postprocess/headStitch';
import { ALL_STEPS, postprocessLayers, REFERENCE_COLLISIONS } from '../../src/postprocess/postprocessLayers';
import { buildPostprocessTopology } from '../../src/postprocess/postprocessTopology';
import { bundlePath, hasBundleFile, readBundleJson } from './bundleFiles';

const files = ['model.json', 'topology.json', 'head_stitch.json', 'decoder.onnx'];

describe.skipIf(!files.every((f) => hasBundleFile(`female/${f}`)))('post-processing random female bodies at 2σ', () => {
  it.each([16, 20])('body %i of the bench seed: no wrap vertex outside the skin (skin fixed)', async (k) => {
    ort.env.wasm.numThreads = 1;
    ort.env.wasm.wasmBinary = readFileSync('node_modules/onnxruntime-web/dist/ort-wasm-simd-threaded.wasm');
    const info: ModelInfo = JSON.parse(readFileSync(bundlePath('female/model.json'), 'utf8'));
    const topology: TopologyJson = JSON.parse(readFileSync(bundlePath('female/topology.json'), 'utf8'));
    const session = await ort.InferenceSession.create(readFileSync(bundlePath('female/decoder.onnx')), { executionProviders: ['wasm'], logSeverityLevel: 3 });
    const decode = async (code: number[]): Promise<Float32Array> => {
      const results = await session.run({ [session.inputNames[0]]: new ort.Tensor('float32', Float32Array.from(code), [1, code.length]) });
      return (results[session.outputNames[0]].data as Float32Array).slice();
    };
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
