/** The scan fit on the real bundle's graphs (onnxruntime-web in node): the encoder's start,
 * Adam over fit.onnx, and the post-processing of the fitted layers. Skipped without a bundle. */
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { decodeInt32, decodeUint8 } from '../../src/io/base64';
import type { HeadStitchJson, ModelInfo, TopologyJson } from '../../src/model/bundleTypes';
import type { OrtFitModel } from '../../src/fit/fitModel';
import { fitScan } from '../../src/fit/scanFit';
import { BROWSER_FIT } from '../../src/fit/fitLoop';
import { applyDelta } from '../../src/fit/deltaEdit';
import { parseHeadStitch } from '../../src/postprocess/headStitch';
import { ALL_STEPS, postprocessLayers, REFERENCE_COLLISIONS } from '../../src/postprocess/postprocessLayers';
import { buildPostprocessTopology } from '../../src/postprocess/postprocessTopology';
import { bundlePath, hasBundleFile, readBundleJson } from './bundleFiles';
import { bundleFitModel, FIT_GRAPHS } from './bundleFitModel';

const sex = 'female';
const present = [...FIT_GRAPHS, 'topology.json', 'head_stitch.json'].every((f) => hasBundleFile(`${sex}/${f}`));

describe.skipIf(!present)('scan fit on the bundle', () => {
  let model: OrtFitModel;
  let info: ModelInfo;
  beforeAll(async () => {
    ({ model, info } = await bundleFitModel(sex));
  }, 120_000);

  it('fits a decoded body: the start steps and the fit lower the encoder\'s error, delta editing at z̃ gives the scan back, post-processing clears the wrap', async () => {
    const n = 3 * info.vertex_count;
    const truth = Float32Array.from(info.latents.map((l, i) => info.mean_code[i] + 0.8 * l.sigma * Math.sin(3 * i + 1)));
    const target = (await model.decode(truth)).slice(0, n);
    const progress: number[] = [];
    const fit = await fitScan(model, target, { onProgress: (p) => progress.push(p.loss) }, { ...BROWSER_FIT, maxSteps: 12 });
    expect(fit.steps).toBeGreaterThan(0);
    // The bundle's start steps take the encoder's code closer to the body before Adam starts.
    expect(info.start_step?.steps).toBeGreaterThan(0);
    expect(fit.startMaeMm).toBeLessThan(0.8 * fit.encoderMaeMm);
    expect(fit.maeMm).toBeLessThanOrEqual(fit.startMaeMm);
    expect(fit.maeMm).toBeLessThan(20);
    const edited = applyDelta(target, fit.decoded.subarray(0, n), fit.decoded.subarray(0, n));
    expect(edited).toEqual(target);

    const topology: TopologyJson = JSON.parse(readFileSync(bundlePath(`${sex}/topology.json`), 'utf8'));
    const faces = new Uint32Array(decodeInt32(topology.faces_i32_base64));
    const eMask = decodeUint8(topology.e_mask_u8_base64!);
    const headRegion = parseHeadStitch(readBundleJson<HeadStitchJson>(`${sex}/head_stitch.json`), info.vertex_count);
    const post = buildPostprocessTopology(faces, info.vertex_count, eMask, decodeInt32(topology.mirror_pairs_i32_base64!), headRegion);
    const headCount = post.head.reduce((a, b) => a + b, 0);
    expect(headCount).toBeGreaterThan(200);
    expect(post.facePairs.length).toBeGreaterThan(100);
    const run = () => postprocessLayers(target, fit.decoded.slice(n, 2 * n), post, ALL_STEPS, 'skin', REFERENCE_COLLISIONS, target);
    const result = run();
    const warm = [run(), run(), run()].map((r) => r.ms);
    const median = (key: keyof typeof result.ms) => warm.map((m) => m[key]).sort((a, b) => a - b)[1].toFixed(0);
    console.log(`post-processing, warm median ms: symmetrize ${median('symmetrize')}, smooth ${median('smooth')}, head ${median('stitchHead')}, push-out (TypeScript) ${median('pushOut')}`);
    console.log(`fit: ${fit.steps} steps (${fit.stopReason}), MAE ${fit.startMaeMm.toFixed(2)} → ${fit.maeMm.toFixed(2)} mm in ${fit.ms.toFixed(0)} ms;`,
      `post-processing ms ${JSON.stringify(result.ms)}, push-out ${JSON.stringify(result.pushOut)}; head ${headCount} vertices`);
    expect(result.pushOut?.initialViolations).toBeGreaterThan(0);
    expect(result.pushOut?.outside).toBeLessThanOrEqual(10);
  }, 180_000);
});
