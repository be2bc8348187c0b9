/** Everything one sex's model needs besides the ONNX graph, parsed from the verified bundle
 * into typed arrays: the shared triangulation, the template bones, the RBF system and the
 * measurement definitions. */
import { decodeFloat32, decodeInt32 } from '../geometry/base64';
import { parseMeasurementDefinitions, type MeasurementDefinitions, type MeasurementDefinitionsJson } from '../geometry/measurements';
import { parseRbfSystem, type RbfJson, type RbfSystem } from '../geometry/rbf';
import { AssetError, VerifiedAssets } from './assets';
import type { ModelInfo, Sex, SkeletonJson, TopologyJson } from './bundleTypes';

export interface BodyAssets {
  info: ModelInfo;
  decoderBytes: ArrayBuffer;
  faces: Uint32Array;
  boneVertices: Float32Array;
  boneFaces: Uint32Array;
  rbf: RbfSystem;
  measurements: MeasurementDefinitions;
}

function requireFile(info: ModelInfo, sex: Sex, key: string): string {
  const name = info.files?.[key];
  if (!name) throw new AssetError(`${sex}/model.json`, `${sex}/model.json names no "${key}" file`);
  return `${sex}/${name}`;
}

export async function loadBodyAssets(assets: VerifiedAssets, sex: Sex): Promise<BodyAssets> {
  const info = await assets.json<ModelInfo>(`${sex}/model.json`);
  if (info.format !== 'tailorme-bundle') {
    throw new AssetError(`${sex}/model.json`, `${sex}/model.json is not a tailorme-bundle (format ${String(info.format)})`);
  }
  const [decoderBytes, topology, skeleton, rbf, measurements] = await Promise.all([
    assets.bytes(requireFile(info, sex, 'decoder')),
    assets.json<TopologyJson>(requireFile(info, sex, 'topology')),
    assets.json<SkeletonJson>(requireFile(info, sex, 'skeleton')),
    assets.json<RbfJson>(requireFile(info, sex, 'rbf')),
    assets.json<MeasurementDefinitionsJson>(requireFile(info, sex, 'measurements')),
  ]);
  const faces = new Uint32Array(decodeInt32(topology.faces_i32_base64));
  if (faces.length !== topology.face_count * 3) {
    throw new AssetError(`${sex}/topology.json`, `${sex}/topology.json: ${faces.length / 3} faces, expected ${topology.face_count}`);
  }
  const boneVertices = decodeFloat32(skeleton.vertices_f32_base64);
  let rbfSystem: RbfSystem;
  try {
    rbfSystem = parseRbfSystem(rbf);
  } catch (error) {
    throw new AssetError(`${sex}/rbf.json`, `${sex}/${error instanceof Error ? error.message : String(error)}`);
  }
  return {
    info, decoderBytes, faces, boneVertices,
    boneFaces: new Uint32Array(decodeInt32(skeleton.faces_i32_base64)),
    rbf: rbfSystem,
    measurements: parseMeasurementDefinitions(measurements),
  };
}
