/** The rig on a body the browser decodes (decoder.onnx in onnxruntime-web, wasm): the joints the
 * regressor finds in its skin stand where a body's joints stand, and a pose moves what it should
 * and nothing else. */
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web/wasm';
import { beforeAll, describe, expect, it } from 'vitest';
import { blendSkin, poseTransforms, regressJoints, restPose, unblendSkin, type SkinningRig } from '../../src/geometry/skinning';
import { decoderPartFeed } from '../../src/model/decoderParts';
import { parseRig } from '../../src/model/rig';
import type { ModelInfo, RigJson } from '../../src/model/bundleTypes';
import { bundlePath, readBundleJson, sexes } from './bundleFiles';

async function decodedSkin(sex: string, info: ModelInfo): Promise<Float32Array> {
  ort.env.wasm.numThreads = 1;
  ort.env.wasm.wasmBinary = readFileSync('node_modules/onnxruntime-web/dist/ort-wasm-simd-threaded.wasm');
  const session = await ort.InferenceSession.create(readFileSync(bundlePath(`${sex}/decoder.onnx`)),
    { executionProviders: ['wasm'], logSeverityLevel: 3 });
  const feed = decoderPartFeed(info.decoder, 'skin', `${sex}/model.json`);
  const code = Float32Array.from(info.mean_code);
  const out = await session.run({ [info.decoder.input]: new ort.Tensor('float32', code, [1, code.length]),
    [feed.input]: new ort.Tensor('int64', feed.value, []) });
  const skin = (out[info.decoder.output].data as Float32Array).slice();
  await session.release();
  return skin;
}

describe.each(sexes)('the %s rig on the decoded mean body', (sex) => {
  let rig: SkinningRig;
  let skin: Float32Array;
  let joints: Float64Array;
  const at = (name: string): [number, number, number] => {
    const j = rig.jointNames.indexOf(name);
    expect(j).toBeGreaterThanOrEqual(0);
    return [joints[3 * j], joints[3 * j + 1], joints[3 * j + 2]];
  };

  beforeAll(async () => {
    const info = readBundleJson<ModelInfo>(`${sex}/model.json`);
    rig = parseRig(readBundleJson<RigJson>(`${sex}/rig.json`), `${sex}/rig.json`, { vertexCount: info.vertex_count });
    skin = await decodedSkin(sex, info);
    joints = regressJoints(rig, skin);
  });

  it('finds joints in the order a standing body has them, left and right mirrored', () => {
    const z = (name: string): number => at(name)[2];
    const chain = ['head', 'neck', 'spine_upper', 'spine_middle', 'spine_lower'];
    for (let i = 1; i < chain.length; i++) expect(z(chain[i - 1])).toBeGreaterThan(z(chain[i]));
    for (const side of ['L', 'R']) {
      expect(z(`hip.${side}`)).toBeGreaterThan(z(`knee.${side}`) + 0.3);
      expect(z(`knee.${side}`)).toBeGreaterThan(z(`ankle.${side}`) + 0.3);
      // The rest A-pose: upper arms about 45° down, forearms forward and down.
      expect(z(`shoulder.${side}`)).toBeGreaterThan(z(`elbow.${side}`) + 0.1);
      expect(z(`elbow.${side}`)).toBeGreaterThan(z(`wrist.${side}`) + 0.05);
      expect(at(`wrist.${side}`)[1]).toBeLessThan(at(`elbow.${side}`)[1] - 0.1);
    }
    // The body stands with its soles at z = 0; its left is +x.
    expect(z('ankle.L')).toBeGreaterThan(0.04);
    expect(z('ankle.L')).toBeLessThan(0.14);
    expect(at('shoulder.L')[0]).toBeGreaterThan(0.1);
    for (const name of ['shoulder', 'elbow', 'wrist', 'hip', 'knee', 'ankle']) {
      const [lx, ly, lz] = at(`${name}.L`), [rx, ry, rz] = at(`${name}.R`);
      expect(Math.hypot(lx + rx, ly - ry, lz - rz)).toBeLessThan(0.015);
    }
  });

  it('lies inside the skin, not on it', () => {
    for (let j = 0; j < rig.jointNames.length; j++) {
      let nearest = Infinity;
      for (let v = 0; v < skin.length / 3; v++) {
        nearest = Math.min(nearest, Math.hypot(skin[3 * v] - joints[3 * j], skin[3 * v + 1] - joints[3 * j + 1],
          skin[3 * v + 2] - joints[3 * j + 2]));
      }
      // anny's head joint, where the head bone starts, lies 7 mm (female) and 13 mm (male) under
      // the template's skin at the throat; the others 18 mm or more.
      expect(nearest, rig.jointNames[j]).toBeGreaterThan(rig.jointNames[j] === 'head' ? 0.003 : 0.01);
      expect(nearest, rig.jointNames[j]).toBeLessThan(0.15);
    }
  });

  it('raises the left arm and leaves the legs where they were', () => {
    const rotations = new Float64Array(3 * rig.jointNames.length);
    rotations[3 * rig.jointNames.indexOf('shoulder.L') + 1] = -20 * Math.PI / 180;
    const transforms = poseTransforms(rig.parents, joints, { rotations });
    const posed = blendSkin(rig, transforms, skin);
    const wrist = rig.jointNames.indexOf('wrist.L'), knee = rig.jointNames.indexOf('knee.R');
    let handRise = Infinity, legMove = 0;
    for (let v = 0; v < skin.length / 3; v++) {
      const lead = rig.vertexJoints[rig.influences * v], weight = rig.vertexWeights[rig.influences * v];
      if (lead === wrist && weight === 1) handRise = Math.min(handRise, posed[3 * v + 2] - skin[3 * v + 2]);
      if (lead === knee) {
        legMove = Math.max(legMove, Math.hypot(posed[3 * v] - skin[3 * v], posed[3 * v + 1] - skin[3 * v + 1],
          posed[3 * v + 2] - skin[3 * v + 2]));
      }
    }
    expect(handRise).toBeGreaterThan(0.08);
    expect(legMove).toBeLessThan(1e-12);
    expect(Math.max(...unblendSkin(rig, transforms, posed).map((x, i) => Math.abs(x - skin[i])))).toBeLessThan(1e-6);
    const rest = blendSkin(rig, poseTransforms(rig.parents, joints, restPose(rig)), skin);
    expect(Math.max(...rest.map((x, i) => Math.abs(x - skin[i])))).toBeLessThan(1e-7);
  });
});
