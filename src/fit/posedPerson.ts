/** The person shown in the pose a raw scan was found in: skin and wrap by linear blend
 * skinning, the bones rigidly with their joints, by the registration's per-joint transforms
 * (rest → scan). The rest pose stays the one edited and measured; this is a view of it, so the
 * readings, the displacement and the timings are the rest person's. */
import { vertexNormals } from '../geometry/normals';
import { blendSkin, poseBones, type PoseTransforms, type SkinningRig } from '../geometry/skinning';
import type { PersonBody } from '../model/protocol';

export interface ScanPose {
  rig: SkinningRig;
  transforms: PoseTransforms;
}

export function posedPerson(person: PersonBody, pose: ScanPose, faces: Uint32Array, boneFaces: Uint32Array): PersonBody {
  const { rig, transforms } = pose;
  const skin = blendSkin(rig, transforms, person.skin, new Float32Array(person.skin.length)) as Float32Array;
  const wrap = blendSkin(rig, transforms, person.wrap, new Float32Array(person.wrap.length)) as Float32Array;
  const scanSkin = blendSkin(rig, transforms, person.scanSkin, new Float32Array(person.scanSkin.length)) as Float32Array;
  const bones = poseBones(rig, transforms, person.bones, new Float32Array(person.bones.length)) as Float32Array;
  return { ...person, skin, wrap, scanSkin, bones, skinNormals: vertexNormals(skin, faces), wrapNormals: vertexNormals(wrap, faces),
    boneNormals: vertexNormals(bones, boneFaces) };
}
