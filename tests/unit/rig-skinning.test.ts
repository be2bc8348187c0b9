import { beforeAll, describe, expect, it } from 'vitest';
import { decodeFloat32, decodeFloat64, decodeInt32 } from '../../src/io/base64';
import {
  blendSkin, poseBones, poseTransforms, regressJoints, restPose, unblendSkin, unposeBones, vertexCount,
  type SkinningRig,
} from '../../src/geometry/skinning';
import { parseRig } from '../../src/model/rig';
import type { RbfJson } from '../../src/geometry/rbf';
import type { ModelInfo, RigJson, Sex, SkeletonJson } from '../../src/model/bundleTypes';
import { readBundleJson, sexes } from './bundleFiles';

function maxDifference(a: ArrayLike<number>, b: ArrayLike<number>): number {
  expect(a.length).toBe(b.length);
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
  return worst;
}

/** The template skin of the test pose, scattered into a whole skin (only the vertices the
 * regressor reads and the test vertices are shipped; the others stay 0 and are never read). */
function testSkin(rig: SkinningRig, json: RigJson): Float32Array {
  const pose = json.test_pose;
  if (!pose) throw new Error('rig.json has no test_pose');
  const ids = decodeInt32(pose.skin_vertices_i32_base64);
  const values = decodeFloat32(pose.skin_f32_base64);
  const skin = new Float32Array(3 * vertexCount(rig));
  ids.forEach((v, i) => skin.set(values.subarray(3 * i, 3 * i + 3), 3 * v));
  return skin;
}

function gather(points: ArrayLike<number>, ids: readonly number[]): Float64Array {
  const out = new Float64Array(3 * ids.length);
  ids.forEach((v, i) => { for (let a = 0; a < 3; a++) out[3 * i + a] = points[3 * v + a]; });
  return out;
}

function bundleRig(sex: Sex) {
  const file = `${sex}/rig.json`;
  const json = readBundleJson<RigJson>(file);
  const info = readBundleJson<ModelInfo>(`${sex}/model.json`);
  const skeleton = readBundleJson<SkeletonJson>(`${sex}/skeleton.json`);
  const rig = parseRig(json, file, { vertexCount: info.vertex_count, boneVertexCount: skeleton.vertex_count });
  const pose = json.test_pose!;
  const skin = testSkin(rig, json);
  const joints = regressJoints(rig, skin);
  const wrap = decodeFloat32(readBundleJson<RbfJson>(`${sex}/rbf.json`).template_wrap_f32_base64!);
  const bones = decodeFloat32(skeleton.vertices_f32_base64);
  const transforms = poseTransforms(rig.parents, joints, {
    rotations: pose.rotations.flat(), translation: pose.translation as [number, number, number],
  });
  return { info, skeleton, rig, pose, skin, joints, wrap, bones, transforms };
}

for (const sex of sexes) {
  describe(`the ${sex} rig of the bundle`, () => {
    let loaded: ReturnType<typeof bundleRig>;
    beforeAll(() => { loaded = bundleRig(sex); });

    it('is named in model.json and reads with the model\'s counts', () => {
      const { info, rig, skeleton } = loaded;
      expect(info.files.rig).toBe('rig.json');
      expect(rig.jointNames).toContain('knee.L');
      expect(rig.boneJoints.length).toBe(skeleton.vertex_count);
    });

    it('regresses the joints Python regressed from the same skin', () => {
      const { joints, pose } = loaded;
      expect(maxDifference(joints, decodeFloat64(pose.joints_f64_base64))).toBeLessThan(1e-9);
    });

    it('leaves skin, wrap and bones where they are in the rest pose', () => {
      const { rig, joints, skin, wrap, bones } = loaded;
      const rest = poseTransforms(rig.parents, joints, restPose(rig));
      expect(maxDifference(blendSkin(rig, rest, skin), skin)).toBeLessThan(1e-7);
      expect(maxDifference(blendSkin(rig, rest, wrap), wrap)).toBeLessThan(1e-7);
      expect(maxDifference(poseBones(rig, rest, bones), bones)).toBeLessThan(1e-7);
    });

    it('poses skin, wrap and bones as Python does, to 1e-5 m', () => {
      const { rig, transforms, skin, wrap, bones, pose } = loaded;
      const posedSkin = blendSkin(rig, transforms, skin);
      const posedWrap = blendSkin(rig, transforms, wrap);
      const posedBones = poseBones(rig, transforms, bones);
      expect(maxDifference(gather(posedSkin, pose.vertex_ids), decodeFloat64(pose.posed_skin_f64_base64))).toBeLessThan(1e-5);
      expect(maxDifference(gather(posedWrap, pose.vertex_ids), decodeFloat64(pose.posed_wrap_f64_base64))).toBeLessThan(1e-5);
      expect(maxDifference(gather(posedBones, pose.bone_vertex_ids), decodeFloat64(pose.posed_bones_f64_base64))).toBeLessThan(1e-5);
      // The pose moves them by centimetres: the comparison is not of rest against rest.
      expect(maxDifference(gather(posedSkin, pose.vertex_ids), gather(skin, pose.vertex_ids))).toBeGreaterThan(0.01);
    });

    it('takes a posed body back to its rest', () => {
      const { rig, transforms, wrap, bones } = loaded;
      const posedWrap = blendSkin(rig, transforms, wrap);
      expect(maxDifference(unblendSkin(rig, transforms, posedWrap), wrap)).toBeLessThan(1e-9);
      const posedBones = poseBones(rig, transforms, bones);
      expect(maxDifference(unposeBones(rig, transforms, posedBones), bones)).toBeLessThan(1e-9);
      const asFloat32 = blendSkin(rig, transforms, wrap, new Float32Array(wrap.length));
      expect(maxDifference(unblendSkin(rig, transforms, asFloat32, new Float32Array(wrap.length)), wrap)).toBeLessThan(1e-6);
    });

    it('moves the joints with a moved skin', () => {
      const { rig, skin, joints } = loaded;
      const moved = skin.map((x, i) => x + [0.25, -0.5, 1][i % 3]);
      const shifted = regressJoints(rig, moved);
      expect(maxDifference(shifted.map((x, i) => x - [0.25, -0.5, 1][i % 3]), joints)).toBeLessThan(1e-5);
    });

    it('refuses a skin of another size, naming the counts', () => {
      const { rig, joints } = loaded;
      expect(() => regressJoints(rig, new Float32Array(30))).toThrow(/10 points, the rig expects 13348/);
      expect(() => poseTransforms(rig.parents, joints, { rotations: [0, 0, 0] })).toThrow(/1 rotations/);
    });
  });
}

describe('a corrupt rig.json', () => {
  const file = 'female/rig.json';
  const good = readBundleJson<RigJson>(file);
  const broken = (change: (json: RigJson) => void): RigJson => {
    const json = structuredClone(good) as RigJson;
    change(json);
    return json;
  };
  it('is refused with its name and the problem', () => {
    const cases: [unknown, RegExp][] = [
      ['not an object', /female\/rig\.json: is not a JSON object/],
      [broken((j) => { (j as { format: string }).format = 'other'; }), /female\/rig\.json: is not a tailorme-rig/],
      [broken((j) => { j.joints[3].parent = 7; }), /joint 3 .* has parent 7/],
      [broken((j) => { j.vertex_weights_f32_base64 = j.vertex_weights_f32_base64.slice(0, 400); }), /vertex weights, expected/],
      [broken((j) => { j.regressor.vertices_i32_base64 = '!!'; }), /not base64/],
      [broken((j) => { j.bone_joints_u8_base64 = 'AAAA'; }), /holds 3 bone joints/],
    ];
    for (const [json, message] of cases) {
      expect(() => parseRig(json, file)).toThrow(message);
      try {
        parseRig(json, file);
      } catch (error) {
        expect(error).toMatchObject({ name: 'AssetError', file });
      }
    }
    expect(() => parseRig(good, file, { vertexCount: 100 })).toThrow(/is for 13348 vertices, the model has 100/);
  });

  it('is refused where weights do not sum to 1', () => {
    const weights = decodeFloat32(good.vertex_weights_f32_base64);
    for (let i = 0; i < good.influences; i++) weights[i] *= 0.5;
    const json = broken((j) => { j.vertex_weights_f32_base64 = Buffer.from(weights.buffer).toString('base64'); });
    expect(() => parseRig(json, file)).toThrow(/the weights of vertex 0 sum to 0\.5/);
  });
});
