/** The post-processing topology of one sex, built once when its bundle is loaded: everything
 * Section 5's steps need that depends on the triangulation and region masks only, not on a
 * body (so no edit pays for it). */
import { pairsInRegion } from './faceSymmetry';
import type { HeadStitchRegion } from './headStitch';
import { vertexAdjacency } from './meshTopology';
import { facesOutside, type CollisionTopology, type PostprocessTopology } from './postprocessLayers';

/** `eMask`: region E (head, hands, feet); `mirrorPairs`: the bundle's flat P×2 pairs;
 * `headRegion`: head stitching's region and factor (head_stitch.json, parseHeadStitch), whose
 * head is also the face that symmetrization works on. */
export function buildPostprocessTopology(faces: Uint32Array, vertexCount: number, eMask: Uint8Array, mirrorPairs: Int32Array,
  headRegion: HeadStitchRegion): PostprocessTopology {
  const head = headRegion.head;
  return { ...buildCollisionTopology(faces, vertexCount, eMask), head, headRegion, facePairs: pairsInRegion(mirrorPairs, head) };
}

/** The collision step's part alone (the model view needs no head region or mirror pairs). */
export function buildCollisionTopology(faces: Uint32Array, vertexCount: number, eMask: Uint8Array): CollisionTopology {
  return {
    faces, adjacency: vertexAdjacency(faces, vertexCount),
    collisionActive: eMask.map((e) => (e ? 0 : 1)), wrapSurfaceFaces: facesOutside(faces, eMask),
  };
}
