/** Reading one sex's rig.json (training/export/rig.py) into the typed arrays of
 * geometry/skinning.ts, with every field checked: a file that does not hold a usable rig is an
 * AssetError naming it, as the bundle's other files are. */
import { decodeFloat32, decodeInt32, decodeUint8 } from '../io/base64';
import type { SkinningRig } from '../geometry/skinning';
import { AssetError, type VerifiedAssets } from './assets';
import type { ModelInfo, RigJson, Sex } from './bundleTypes';

/** How far a vertex's weights may sum away from 1 (they are stored as float32). */
const WEIGHT_SUM_TOLERANCE = 1e-5;

export interface RigExpectations {
  /** Skin (and wrap) vertices of the model. */
  vertexCount?: number;
  /** skeleton.json's vertices. */
  boneVertexCount?: number;
}

function isObject(value: unknown): value is Record<string, unknown> {
  return typeof value === 'object' && value !== null && !Array.isArray(value);
}

function isCount(value: unknown): value is number {
  return typeof value === 'number' && Number.isInteger(value) && value > 0;
}

/** Checks a parsed rig.json and turns it into typed arrays; `file` names it in every message. */
export function parseRig(json: unknown, file: string, expect: RigExpectations = {}): SkinningRig {
  const fail = (problem: string): never => { throw new AssetError(file, `${file}: ${problem}`); };
  if (!isObject(json)) return fail('is not a JSON object');
  const rig = json as unknown as RigJson;
  if (rig.format !== 'tailorme-rig') fail(`is not a tailorme-rig (format ${String(rig.format)})`);
  if (rig.units !== 'meters') fail(`gives its units as ${String(rig.units)}, not meters`);
  if (!Array.isArray(rig.joints) || rig.joints.length === 0) fail('lists no joints');
  const count = rig.joints.length;
  if (rig.joint_count !== count) fail(`joint_count is ${String(rig.joint_count)} but ${count} joints are listed`);
  if (count > 255) fail(`has ${count} joints; vertex joints are bytes`);
  const parents = new Int32Array(count);
  const names: string[] = [];
  rig.joints.forEach((joint, j) => {
    if (!isObject(joint) || typeof joint.name !== 'string' || !Number.isInteger(joint.parent)) {
      fail(`joint ${j} has no name or parent`);
    }
    if (j === 0 ? joint.parent !== -1 : joint.parent < 0 || joint.parent >= j) {
      fail(`joint ${j} (${joint.name}) has parent ${joint.parent}; the first joint is the root (−1) and parents come before children`);
    }
    parents[j] = joint.parent;
    names.push(joint.name);
  });
  if (!isCount(rig.vertex_count)) fail('has no vertex_count');
  if (expect.vertexCount !== undefined && rig.vertex_count !== expect.vertexCount) {
    fail(`is for ${rig.vertex_count} vertices, the model has ${expect.vertexCount}`);
  }
  if (!isCount(rig.influences)) fail('has no influences count');
  const arrays = (): Omit<SkinningRig, 'jointNames' | 'parents' | 'influences'> => {
    if (!isObject(rig.regressor)) fail('has no regressor');
    return {
      vertexJoints: decodeUint8(rig.vertex_joints_u8_base64),
      vertexWeights: decodeFloat32(rig.vertex_weights_f32_base64),
      regressorOffsets: decodeInt32(rig.regressor.offsets_i32_base64),
      regressorVertices: decodeInt32(rig.regressor.vertices_i32_base64),
      regressorWeights: decodeFloat32(rig.regressor.weights_f32_base64),
      boneJoints: decodeUint8(rig.bone_joints_u8_base64),
    };
  };
  let decoded: ReturnType<typeof arrays>;
  try {
    decoded = arrays();
  } catch (error) {
    if (error instanceof AssetError) throw error;
    return fail(`an array is missing or not base64 (${error instanceof Error ? error.message : String(error)})`);
  }
  const { vertexJoints, vertexWeights, regressorOffsets, regressorVertices, regressorWeights, boneJoints } = decoded;
  const slots = rig.vertex_count * rig.influences;
  if (vertexJoints.length !== slots) fail(`holds ${vertexJoints.length} vertex joints, expected ${slots}`);
  if (vertexWeights.length !== slots) fail(`holds ${vertexWeights.length} vertex weights, expected ${slots}`);
  for (let v = 0; v < rig.vertex_count; v++) {
    let sum = 0;
    for (let i = 0; i < rig.influences; i++) {
      const s = v * rig.influences + i, w = vertexWeights[s];
      if (!(w >= 0 && w <= 1)) fail(`vertex ${v} has weight ${w}, outside 0…1`);
      if (vertexJoints[s] >= count) fail(`vertex ${v} names joint ${vertexJoints[s]}; there are ${count}`);
      sum += w;
    }
    if (Math.abs(sum - 1) > WEIGHT_SUM_TOLERANCE) fail(`the weights of vertex ${v} sum to ${sum}, not 1`);
  }
  if (regressorOffsets.length !== count + 1 || regressorOffsets[0] !== 0) {
    fail(`the regressor has ${regressorOffsets.length} offsets, expected ${count + 1} starting at 0`);
  }
  const entries = regressorOffsets[count];
  if (regressorVertices.length !== entries || regressorWeights.length !== entries || rig.regressor.entry_count !== entries) {
    fail(`the regressor's offsets end at ${entries}, its arrays hold ${regressorVertices.length} vertices and ${regressorWeights.length} weights`);
  }
  for (let j = 0; j < count; j++) {
    if (regressorOffsets[j + 1] <= regressorOffsets[j]) fail(`the regressor reads no vertex for joint ${names[j]}`);
    let sum = 0;
    for (let k = regressorOffsets[j]; k < regressorOffsets[j + 1]; k++) {
      const v = regressorVertices[k];
      if (!(v >= 0 && v < rig.vertex_count)) fail(`the regressor of joint ${names[j]} reads vertex ${v}; there are ${rig.vertex_count}`);
      if (!Number.isFinite(regressorWeights[k])) fail(`the regressor of joint ${names[j]} has a weight that is not a number`);
      sum += regressorWeights[k];
    }
    // Weights summing to 1 keep a joint with its body when the body moves.
    if (Math.abs(sum - 1) > WEIGHT_SUM_TOLERANCE) fail(`the regressor weights of joint ${names[j]} sum to ${sum}, not 1`);
  }
  if (rig.bone_vertex_count !== boneJoints.length) {
    fail(`holds ${boneJoints.length} bone joints, bone_vertex_count says ${String(rig.bone_vertex_count)}`);
  }
  if (expect.boneVertexCount !== undefined && boneJoints.length !== expect.boneVertexCount) {
    fail(`is for ${boneJoints.length} bone vertices, skeleton.json has ${expect.boneVertexCount}`);
  }
  const badBone = boneJoints.findIndex((j) => j >= count);
  if (badBone >= 0) fail(`bone vertex ${badBone} names joint ${boneJoints[badBone]}; there are ${count}`);
  return {
    jointNames: names, parents, influences: rig.influences, vertexJoints, vertexWeights,
    regressorOffsets, regressorVertices, regressorWeights, boneJoints,
  };
}

/** The rig of a sex from the verified bundle, checked against the model's vertex counts. */
export async function loadRig(assets: VerifiedAssets, sex: Sex, info: ModelInfo,
  boneVertexCount?: number): Promise<SkinningRig> {
  const name = info.files?.rig;
  if (!name) throw new AssetError(`${sex}/model.json`, `${sex}/model.json names no "rig" file`);
  const file = `${sex}/${name}`;
  return parseRig(await assets.json<unknown>(file), file, { vertexCount: info.vertex_count, boneVertexCount });
}
