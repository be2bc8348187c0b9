/** The post-processing topology of one sex, built once when its bundle is loaded: everything
 * Section 5's steps need that depends on the triangulation and region masks only, not on a
 * body (so no edit pays for it). */
import { headMask, pairsInRegion } from './headRegion';
import { headStitchRegion } from './headStitch';
import { vertexAdjacency } from './meshTopology';
import { facesOutside, type PostprocessTopology } from './postprocessLayers';

/** `eMask`: region E (head, hands, feet); `mirrorPairs`: the bundle's flat P×2 pairs;
 * `meanSkin`: the mean body's skin, to find the head component (the one at the top). */
export function buildPostprocessTopology(faces: Uint32Array, vertexCount: number, eMask: Uint8Array, mirrorPairs: Int32Array,
  meanSkin: Float32Array): PostprocessTopology {
  const adjacency = vertexAdjacency(faces, vertexCount);
  const head = headMask(eMask, adjacency, meanSkin);
  return {
    faces, adjacency, head, headRegion: headStitchRegion(adjacency, head),
    collisionActive: eMask.map((e) => (e ? 0 : 1)), wrapSurfaceFaces: facesOutside(faces, eMask),
    facePairs: pairsInRegion(mirrorPairs, head),
  };
}
