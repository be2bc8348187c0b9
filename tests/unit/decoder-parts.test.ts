/** decoder.onnx's parts as the page runs them: the skin part and the wrap part (with the skin's
 * region-E rows added) give the both-layers output to the bit, and the wrap part reads only the
 * entries model.json names (so the kept wrap of a soft-tissue edit is the right one). */
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web/wasm';
import { describe, expect, it } from 'vitest';
import type { ModelInfo } from '../../src/model/bundleTypes';
import { addSkinInRegionE, decoderPartFeed, sameAt, wrapCodeEntries, type DecoderPart } from '../../src/model/decoderParts';
import { AssetError } from '../../src/model/assets';
import { decodeInt32 } from '../../src/io/base64';
import type { TopologyJson } from '../../src/model/bundleTypes';
import { bundlePath, hasBundleFile, readBundleJson, sexes } from './bundleFiles';

describe('decoder parts (pure)', () => {
  it('adds the skin to the wrap rows of region E only', () => {
    const wrap = Float32Array.from([1, 1, 1, 2, 2, 2]);
    const skin = Float32Array.from([10, 20, 30, 40, 50, 60]);
    expect(Array.from(addSkinInRegionE(wrap, skin, Uint8Array.from([0, 1])))).toEqual([1, 1, 1, 42, 52, 62]);
  });

  it('compares codes at the given entries only', () => {
    const a = Float32Array.from([1, 2, 3]);
    expect(sameAt(a, Float32Array.from([1, 9, 3]), Uint32Array.from([0, 2]))).toBe(true);
    expect(sameAt(a, Float32Array.from([1, 9, 3]), Uint32Array.from([1]))).toBe(false);
  });

  it('names the file when the bundle has no decoder parts', () => {
    const decoder = { input: 'z', input_shape: [1, 103], output: 'vertices', output_shape: [1, 10, 3] };
    expect(() => decoderPartFeed(decoder, 'skin', 'female/model.json')).toThrow(AssetError);
    expect(() => decoderPartFeed(decoder, 'skin', 'female/model.json')).toThrow(/female\/model\.json.*export it again/);
  });
});

const bundled = (sex: string) => ['model.json', 'decoder.onnx', 'topology.json'].every((f) => hasBundleFile(`${sex}/${f}`));

describe.each(sexes.filter(bundled))('the %s bundle decoder by parts (onnxruntime-web, wasm)', (sex) => {
  it('skin part + wrap part (+ the skin in region E) = both layers, to the bit', async () => {
    ort.env.wasm.numThreads = 1;
    ort.env.wasm.wasmBinary = readFileSync('node_modules/onnxruntime-web/dist/ort-wasm-simd-threaded.wasm');
    const info: ModelInfo = readBundleJson(`${sex}/model.json`);
    const topology: TopologyJson = readBundleJson(`${sex}/topology.json`);
    const outside = decodeInt32(topology.decoded_wrap_vertices_i32_base64!);
    const regionE = new Uint8Array(info.vertex_count).fill(1);
    for (const v of outside) regionE[v] = 0;
    const session = await ort.InferenceSession.create(readFileSync(bundlePath(`${sex}/decoder.onnx`)),
      { executionProviders: ['wasm'], logSeverityLevel: 3 });
    const decode = async (code: Float32Array, part: DecoderPart): Promise<Float32Array> => {
      const feed = decoderPartFeed(info.decoder, part, `${sex}/model.json`);
      const out = await session.run({ [info.decoder.input]: new ort.Tensor('float32', code, [1, code.length]),
        [feed.input]: new ort.Tensor('int64', feed.value, []) });
      return (out[info.decoder.output].data as Float32Array).slice();
    };
    const code = Float32Array.from(info.latents, (latent) => latent.mean + 0.8 * latent.sigma * Math.sin(3 * latent.index));
    const n = 3 * info.vertex_count;
    const both = await decode(code, 'both');
    const skin = await decode(code, 'skin');
    const wrap = addSkinInRegionE(await decode(code, 'wrap'), skin, regionE);
    expect(both.length).toBe(2 * n);
    expect(skin).toEqual(both.subarray(0, n));
    expect(wrap).toEqual(both.subarray(n));

    // An edit outside the entries the wrap reads leaves the wrap part as it was.
    const entries = wrapCodeEntries(info);
    expect(entries.length).toBeLessThan(code.length);
    const soft = code.slice();
    for (let i = 0; i < soft.length; i++) if (!entries.includes(i)) soft[i] += info.latents[i].sigma;
    expect(await decode(soft, 'wrap')).toEqual(await decode(code, 'wrap'));
    expect(await decode(soft, 'skin')).not.toEqual(skin);
    await session.release();
  });
});
