/** The weight dial's path (src/model/weightPath.ts): on the committed bundle's decoder, under
 * onnxruntime-web in node, as the model worker runs it; and its search on a body of known size. */
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web/wasm';
import { beforeAll, describe, expect, it } from 'vitest';
import { enclosedVolume, standingHeight } from '../../src/geometry/bodyMetrics';
import { decodeInt32 } from '../../src/io/base64';
import type { LatentInfo, ModelInfo } from '../../src/model/bundleTypes';
import { codeSampler, unpackCorrelation } from '../../src/model/latentSpace';
import { populationWeightDirection, softLatentIndices, WeightPath, type SizeOf } from '../../src/model/weightPath';
import { bundlePath, readBundleJson } from './bundleFiles';

const info = readBundleJson<ModelInfo>('female/model.json');
const topology = readBundleJson<{ faces_i32_base64: string }>('female/topology.json');
const faces = new Uint32Array(decodeInt32(topology.faces_i32_base64));
const n = info.vertex_count;
const SKIN_PART = info.decoder.parts?.skin ?? 1;
const WRAP_PART = info.decoder.parts?.wrap ?? 2;
const direction = populationWeightDirection(info.latents, unpackCorrelation(info.code_correlation!, info.latents.length));

let session: ort.InferenceSession;
const decodePart = async (code: Float32Array, part: number): Promise<Float32Array> => {
  const feeds = { [info.decoder.input]: new ort.Tensor('float32', code, [1, code.length]),
    [info.decoder.part_input!]: new ort.Tensor('int64', BigInt64Array.from([BigInt(part)]), []) };
  const out = await session.run(feeds);
  return (out[info.decoder.output].data as Float32Array).slice(0, 3 * n);
};
const sizeOf: SizeOf = async (code) => {
  const skin = await decodePart(code, SKIN_PART);
  return { volumeM3: enclosedVolume(skin, faces), heightM: standingHeight(skin) };
};
const bmiChange = (size: { volumeM3: number; heightM: number }, base: { volumeM3: number; heightM: number }): number =>
  100 * ((size.volumeM3 / size.heightM ** 2) / (base.volumeM3 / base.heightM ** 2) - 1);

beforeAll(async () => {
  ort.env.wasm.numThreads = 1;
  ort.env.wasm.wasmBinary = readFileSync('node_modules/onnxruntime-web/dist/ort-wasm-simd-threaded.wasm');
  session = await ort.InferenceSession.create(readFileSync(bundlePath('female/decoder.onnx')), { executionProviders: ['wasm'], logSeverityLevel: 3 });
});

describe('the population weight direction', () => {
  it('moves the soft tissue alone, and grows every circumference', () => {
    const soft = new Set(softLatentIndices(info.latents));
    info.latents.forEach((latent, i) => {
      if (!soft.has(i)) expect(direction[i]).toBe(0);
      if (latent.kind === 'measurement' && latent.group === 'soft') expect(direction[i]).toBeGreaterThan(0);
    });
  });
});

describe('the weight path on the bundle decoder', () => {
  const sampler = codeSampler(info.latents, info.code_correlation)!;
  const bodies: [string, Float32Array][] = [['the mean body', Float32Array.from(info.mean_code)]];
  // Two seeded bodies of the population, drawn as the Random button draws them.
  let seed = 7;
  const uniform = (): number => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
  for (const name of ['a random body', 'another random body']) {
    const code = Float32Array.from(info.mean_code);
    const { indices, factor } = sampler.all;
    const k = indices.length;
    const e = Array.from({ length: k }, () => Math.sqrt(-2 * Math.log(1 - uniform())) * Math.cos(2 * Math.PI * uniform()));
    for (let a = 0; a < k; a++) {
      let value = 0;
      for (let b = 0; b <= a; b++) value += factor[a * k + b] * e[b];
      code[indices[a]] += 1.5 * value * (info.latents[indices[a]].sigma || 1);
    }
    bodies.push([name, code]);
  }

  it.each(bodies)('changes the BMI of %s by what is asked, its stature and skeleton kept', async (_, base) => {
    const path = await WeightPath.build(base, info.latents, direction, sizeOf);
    const baseSize = await sizeOf(base);
    const baseWrap = await decodePart(base, WRAP_PART);
    const reachable = [-30, -12.5, 10, 30].filter((asked) => asked >= path.reach.min && asked <= path.reach.max);
    expect(reachable.length).toBeGreaterThanOrEqual(3);
    for (const asked of reachable) {
      const solution = await path.solve(asked);
      const size = await sizeOf(solution.code);
      expect(Math.abs(bmiChange(size, baseSize) - asked)).toBeLessThan(0.1);
      expect(solution.reachedPercent).toBeCloseTo(bmiChange(size, baseSize), 4);
      expect(Math.abs(1000 * (size.heightM - baseSize.heightM))).toBeLessThan(0.5);
      info.latents.forEach((latent: LatentInfo, i) => {
        if (latent.group === 'skeleton') expect(solution.code[i]).toBe(base[i]);
      });
      expect(await decodePart(solution.code, WRAP_PART)).toEqual(baseWrap);
    }
  }, 120_000);
});

describe('the weight path search', () => {
  // A body whose volume grows exponentially along the soft latents and whose stature creeps up
  // with them: the search must hold the stature and hit the BMI asked.
  const latents = info.latents;
  const synthetic: SizeOf = async (code) => {
    let grow = 0, creep = 0;
    latents.forEach((latent, i) => {
      if (latent.group !== 'soft') return;
      const x = (code[i] - latent.mean) / (latent.sigma || 1);
      grow += 0.1 * x * direction[i] / (latent.sigma || 1);
      creep += (i % 7 === 0 ? 0.002 : 0) * x;
    });
    return { volumeM3: 0.06 * Math.exp(grow), heightM: 1.7 + creep };
  };

  it('finds each value within the reach and stops at its end beyond', async () => {
    const base = Float32Array.from(info.mean_code);
    const path = await WeightPath.build(base, latents, direction, synthetic);
    const baseSize = await synthetic(base);
    for (const asked of [-25, -5, 0, 7, 22]) {
      const solution = await path.solve(asked);
      const size = await synthetic(solution.code);
      expect(Math.abs(bmiChange(size, baseSize) - asked)).toBeLessThan(0.06);
      expect(Math.abs(1000 * (size.heightM - baseSize.heightM))).toBeLessThan(0.31);
    }
    const beyond = await path.solve(10_000);
    expect(beyond.reachedPercent).toBeCloseTo(path.reach.max, 6);
    await expect(path.solve(Number.NaN)).rejects.toThrow(/not a number/);
  });
});
