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

/** Hop distance from `seeds` up to `maxHops` (unreached: -1), by breadth-first search. */
export function hopDistances(adjacency: VertexAdjacency, seeds: ArrayLike<number>, maxHops: number): Int32Array {
  const hops = new Int32Array(adjacency.vertexCount).fill(-1);
  let frontier: number[] = [];
  for (let i = 0; i < seeds.length; i++) {
    if (hops[seeds[i]] < 0) {
      hops[seeds[i]] = 0;
      frontier.push(seeds[i]);
    }
  }
  for (let hop = 1; hop <= maxHops && frontier.length > 0; hop++) {
    const next: number[] = [];
    for (const v of frontier) {
      for (let k = adjacency.offsets[v]; k < adjacency.offsets[v + 1]; k++) {
        const u = adjacency.neighbors[k];
        if (hops[u] < 0) {
          hops[u] = hop;
          next.push(u);
        }
      }
    }
    frontier = next;
  }
  return hops;
}

/** Connected components of the vertices where `mask` is set (edges between masked vertices). */
export function maskedComponents(adjacency: VertexAdjacency, mask: Uint8Array): Int32Array {
  const label = new Int32Array(adjacency.vertexCount).fill(-1);
  let next = 0;
  for (let s = 0; s < adjacency.vertexCount; s++) {
    if (!mask[s] || label[s] >= 0) continue;
    const stack = [s];
    label[s] = next;
    while (stack.length > 0) {
      const v = stack.pop()!;
      for (let k = adjacency.offsets[v]; k < adjacency.offsets[v + 1]; k++) {
        const u = adjacency.neighbors[k];
        if (mask[u] && label[u] < 0) {
          label[u] = next;
          stack.push(u);
        }
      }
    }
    next++;
  }
  return label;
}
