/** The RegistrationModel of the committed bundle in node: the scan fit's graphs (bundleFitModel),
 * the template's faces and region E from topology.json, and the rig (src/model/rig.ts). */
import { decodeInt32, decodeUint8 } from '../../src/io/base64';
import type { ModelInfo, RigJson, Sex, TopologyJson } from '../../src/model/bundleTypes';
import { parseRig } from '../../src/model/rig';
import type { RegistrationModel } from '../../src/fit/registration/registrationTypes';
import { hasBundleFile, readBundleJson } from './bundleFiles';
import { bundleFitModel, FIT_GRAPHS } from './bundleFitModel';

export const REGISTRATION_FILES = [...FIT_GRAPHS, 'topology.json', 'rig.json'];

export function hasRegistrationBundle(sex: Sex): boolean {
  return REGISTRATION_FILES.every((file) => hasBundleFile(`${sex}/${file}`));
}

export async function registrationModel(sex: Sex): Promise<{ model: RegistrationModel; info: ModelInfo }> {
  const { model: fit, info } = await bundleFitModel(sex);
  const topology = readBundleJson<TopologyJson>(`${sex}/topology.json`);
  const faces = new Uint32Array(decodeInt32(topology.faces_i32_base64));
  const regionE = topology.e_mask_u8_base64 ? decodeUint8(topology.e_mask_u8_base64) : new Uint8Array(info.vertex_count);
  const rig = parseRig(readBundleJson<RigJson>(`${sex}/rig.json`), `${sex}/rig.json`, { vertexCount: info.vertex_count });
  return { model: { fit, faces, rig, regionE }, info };
}
