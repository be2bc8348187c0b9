/** Everything one sex's model needs besides the ONNX graph, parsed from the verified bundle
 * into typed arrays: the shared triangulation, the template bones, the RBF system and the
 * measurement definitions. */
import { decodeFloat32, decodeInt32, decodeUint16, decodeUint8 } from '../io/base64';
import { parseMeasurementDefinitions, type MeasurementDefinitions, type MeasurementDefinitionsJson } from '../geometry/measurements';
import { parseRbfSystem, type RbfJson, type RbfSystem } from '../geometry/rbf';
import { AssetError, type VerifiedAssets } from './assets';
import { codeSampler, editDirections, type CodeSampler, type EditDirections } from './latentSpace';
import type { ModelInfo, Sex, SkeletonJson, TopologyJson } from './bundleTypes';

export interface BodyAssets {
  info: ModelInfo;
  decoderBytes: ArrayBuffer;
  faces: Uint32Array;
  /** Wrap vertices that belong to the skeleton layer proper (outside region E). */
  skeletonWrapVertices: Uint32Array;
  /** Region E (head, hands, feet) per vertex: the complement of `skeletonWrapVertices`. */
  regionE: Uint8Array;
  /** Random bodies with the training codes' correlation (null: the bundle has none). */
  sampler: CodeSampler | null;
  /** What each measurement slider moves the code along (null: the bundle has none). */
  editDirections: EditDirections | null;
  boneVertices: Float32Array;
  boneFaces: Uint32Array;
  rbf: RbfSystem;
  measurements: MeasurementDefinitions;
}

/** Triangles of a bundle mesh, stored as int32 or uint16 indices. */
function meshFaces(mesh: { faces_i32_base64?: string; faces_u16_base64?: string; face_count: number },
  file: string): Uint32Array {
  const faces = mesh.faces_i32_base64 ? new Uint32Array(decodeInt32(mesh.faces_i32_base64))
    : mesh.faces_u16_base64 ? new Uint32Array(decodeUint16(mesh.faces_u16_base64)) : null;
  if (!faces) throw new AssetError(file, `${file} holds no faces (faces_i32_base64 or faces_u16_base64)`);
  if (faces.length !== mesh.face_count * 3) {
    throw new AssetError(file, `${file}: ${faces.length / 3} faces, expected ${mesh.face_count}`);
  }
  return faces;
}

/** The skeleton part of the wrap: the bundle's list, else the complement of region E, else all. */
function skeletonWrapVertices(topology: TopologyJson): Uint32Array {
  if (topology.decoded_wrap_vertices_i32_base64) return new Uint32Array(decodeInt32(topology.decoded_wrap_vertices_i32_base64));
  const all = Array.from({ length: topology.vertex_count }, (_, v) => v);
  if (!topology.e_mask_u8_base64) return Uint32Array.from(all);
  const inE = decodeUint8(topology.e_mask_u8_base64);
  return Uint32Array.from(all.filter((v) => !inE[v]));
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
  let sampler: CodeSampler | null;
  let directions: EditDirections | null;
  try {
    sampler = codeSampler(info.latents, info.code_correlation);
    directions = editDirections(info.latents, info.measurement_edit_directions);
  } catch (error) {
    throw new AssetError(`${sex}/model.json`, `${sex}/model.json: ${error instanceof Error ? error.message : String(error)}`);
  }
  const [decoderBytes, topology, skeleton, rbf, measurements] = await Promise.all([
    assets.bytes(requireFile(info, sex, 'decoder')),
    assets.json<TopologyJson>(requireFile(info, sex, 'topology')),
    assets.json<SkeletonJson>(requireFile(info, sex, 'skeleton')),
    assets.json<RbfJson>(requireFile(info, sex, 'rbf')),
    assets.json<MeasurementDefinitionsJson>(requireFile(info, sex, 'measurements')),
  ]);
  const faces = meshFaces(topology, `${sex}/topology.json`);
  const boneVertices = decodeFloat32(skeleton.vertices_f32_base64);
  let rbfSystem: RbfSystem;
  try {
    rbfSystem = parseRbfSystem(rbf);
  } catch (error) {
    throw new AssetError(`${sex}/rbf.json`, `${sex}/${error instanceof Error ? error.message : String(error)}`);
  }
  const skeletonWrap = skeletonWrapVertices(topology);
  const regionE = new Uint8Array(topology.vertex_count).fill(1);
  for (const v of skeletonWrap) regionE[v] = 0;
  return {
    info, decoderBytes, faces, boneVertices, skeletonWrapVertices: skeletonWrap, regionE, sampler, editDirections: directions,
    boneFaces: meshFaces(skeleton, `${sex}/skeleton.json`),
    rbf: rbfSystem,
    measurements: parseMeasurementDefinitions(measurements),
  };
}
