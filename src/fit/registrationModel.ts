/** What registering a raw scan needs of the loaded model beyond the fit's graphs, gathered once
 * per model: the template's triangles, the rig (rig.json, checked against the model's vertex
 * and bone counts) and region E from topology.json's E mask. */
import { AssetError, type VerifiedAssets } from '../model/assets';
import type { BodyAssets } from '../model/bodyAssets';
import type { Sex, TopologyJson } from '../model/bundleTypes';
import { loadRig } from '../model/rig';
import { decodeUint8 } from '../io/base64';
import type { FitModel } from './fitModel';
import type { RegistrationModel } from './registration/registrationTypes';

export async function loadRegistrationModel(fit: FitModel, verified: VerifiedAssets, assets: BodyAssets, sex: Sex): Promise<RegistrationModel> {
  const topologyFile = `${sex}/${assets.info.files.topology ?? 'topology.json'}`;
  const [rig, topology] = await Promise.all([
    loadRig(verified, sex, assets.info, assets.boneVertices.length / 3),
    verified.json<TopologyJson>(topologyFile),
  ]);
  if (!topology.e_mask_u8_base64) throw new AssetError(topologyFile, `${topologyFile} has no E mask (needed to register a raw scan)`);
  const regionE = decodeUint8(topology.e_mask_u8_base64);
  const n = assets.info.vertex_count;
  if (regionE.length !== n) throw new AssetError(topologyFile, `${topologyFile}: the E mask has ${regionE.length} entries, the model ${n} vertices`);
  return { fit, faces: assets.faces, rig, regionE };
}
