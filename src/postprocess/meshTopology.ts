/** Vertex adjacency of a triangle mesh in compressed rows (CSR): the one neighbourhood
 * structure shared by smoothing, symmetrization, head stitching and the push-out. */

export interface VertexAdjacency {
  vertexCount: number;
  /** neighbors of v are `neighbors[offsets[v] .. offsets[v+1])`, sorted, no duplicates. */
  offsets: Int32Array;
  neighbors: Int32Array;
}

export function vertexAdjacency(faces: Uint32Array | Int32Array, vertexCount: number): VertexAdjacency {
  const lists: Set<number>[] = Array.from({ length: vertexCount }, () => new Set<number>());
  for (let f = 0; f < faces.length; f += 3) {
    const a = faces[f], b = faces[f + 1], c = faces[f + 2];
    lists[a].add(b); lists[a].add(c);
    lists[b].add(a); lists[b].add(c);
    lists[c].add(a); lists[c].add(b);
  }
  const offsets = new Int32Array(vertexCount + 1);
  for (let v = 0; v < vertexCount; v++) offsets[v + 1] = offsets[v] + lists[v].size;
  const neighbors = new Int32Array(offsets[vertexCount]);
  for (let v = 0; v < vertexCount; v++) {
    neighbors.set([...lists[v]].sort((x, y) => x - y), offsets[v]);
  }
  return { vertexCount, offsets, neighbors };
}
