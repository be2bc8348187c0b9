/** The post-processing topology of one sex, built once when its bundle is loaded: everything
 * Section 5's steps need that depends on the triangulation and region masks only, not on a
 * body (so no edit pays for it). */
import { pairsInRegion } from './faceSymmetry';
import type { HeadStitchRegion } from './headStitch';
import { vertexAdjacency } from './meshTopology';
import { facesOutside, type PostprocessTopology } from './postprocessLayers';

/** `eMask`: region E (head, hands, feet); `mirrorPairs`: the bundle's flat P×2 pairs;
 * `headRegion`: head stitching's region and factor (head_stitch.json, parseHeadStitch), whose
 * head is also the face that symmetrization works on. */
export function buildPostprocessTopology(faces: Uint32Array, vertexCount: number, eMask: Uint8Array, mirrorPairs: Int32Array,
  headRegion: HeadStitchRegion): PostprocessTopology {
  const adjacency = vertexAdjacency(faces, vertexCount);
  const head = headRegion.head;
  return {
    faces, adjacency, head, headRegion,
    collisionActive: eMask.map((e) => (e ? 0 : 1)), wrapSurfaceFaces: facesOutside(faces, eMask),
    facePairs: pairsInRegion(mirrorPairs, head),
  };
}
