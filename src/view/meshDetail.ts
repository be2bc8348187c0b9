/** Coarser copies of a mesh whose vertices move every update and whose triangles never do, for
 * drawing it small on a software renderer: vertex clustering on a grid, where every cluster is
 * represented by one of its own vertices. A coarse copy is then a subset of the mesh's vertices
 * with triangles of its own, so an update is a gather of the moved vertices (and of their
 * normals, computed on the full mesh) and never a new simplification.
 *
 * Cells are per connected part (each bone is its own part), so two bones that come close, like
 * ribs and vertebrae, are never joined by a cluster that spans both. */

export interface ReducedMesh {
  /** The grid's cell edge (metres) this copy was made with. */
  cellSize: number;
  /** Per vertex of the copy, the mesh vertex it is. */
  vertices: Uint32Array;
  /** Triangles over the copy's vertices, wound as the mesh's triangles they came from. */
  faces: Uint32Array;
}

/** Connected parts by shared vertices: per vertex, the index of its part (0, 1, …). */
export function connectedParts(vertexCount: number, faces: Uint32Array): Int32Array {
  const parent = new Int32Array(vertexCount);
  for (let i = 0; i < vertexCount; i++) parent[i] = i;
  const root = (i: number): number => {
    while (parent[i] !== i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  for (let f = 0; f < faces.length; f += 3) {
    const a = root(faces[f]);
    for (let k = 1; k < 3; k++) {
      const b = root(faces[f + k]);
      if (a !== b) parent[b] = a;
    }
  }
  const part = new Int32Array(vertexCount).fill(-1);
  let parts = 0;
  for (let i = 0; i < vertexCount; i++) {
    const r = root(i);
    if (part[r] < 0) part[r] = parts++;
    part[i] = part[r];
  }
  return part;
}

/** The mesh clustered on a grid of `cellSize` metres (positions: 3 per vertex, in the pose the
 * clusters are made in). Each cluster keeps the vertex nearest its centroid; triangles whose
 * corners fall into fewer than three clusters, that turn to face away, or that repeat another
 * are dropped. */
export function reduceMesh(positions: Float32Array, faces: Uint32Array, cellSize: number,
  parts: Int32Array = connectedParts(positions.length / 3, faces)): ReducedMesh {
  if (!(cellSize > 0)) throw new Error(`reduceMesh: the cell size must be positive (got ${cellSize})`);
  const vertexCount = positions.length / 3;
  const low = [Infinity, Infinity, Infinity];
  const high = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      low[k] = Math.min(low[k], positions[i + k]);
      high[k] = Math.max(high[k], positions[i + k]);
    }
  }
  const cells = low.map((l, k) => Math.floor((high[k] - l) / cellSize) + 1);
  // One number per (part, cell): exact in a double for any body-sized grid.
  const clusterOf = new Int32Array(vertexCount);
  const clusterIds = new Map<number, number>();
  const sums: number[] = [];
  for (let v = 0; v < vertexCount; v++) {
    const ix = Math.floor((positions[3 * v] - low[0]) / cellSize);
    const iy = Math.floor((positions[3 * v + 1] - low[1]) / cellSize);
    const iz = Math.floor((positions[3 * v + 2] - low[2]) / cellSize);
    const key = ((parts[v] * cells[0] + ix) * cells[1] + iy) * cells[2] + iz;
    let cluster = clusterIds.get(key);
    if (cluster === undefined) {
      cluster = clusterIds.size;
      clusterIds.set(key, cluster);
      sums.push(0, 0, 0, 0);
    }
    clusterOf[v] = cluster;
    sums[4 * cluster] += positions[3 * v];
    sums[4 * cluster + 1] += positions[3 * v + 1];
    sums[4 * cluster + 2] += positions[3 * v + 2];
    sums[4 * cluster + 3] += 1;
  }
  const clusters = clusterIds.size;
  const representative = new Int32Array(clusters).fill(-1);
  const bestDistance = new Float64Array(clusters).fill(Infinity);
  for (let v = 0; v < vertexCount; v++) {
    const c = clusterOf[v];
    const n = sums[4 * c + 3];
    const dx = positions[3 * v] - sums[4 * c] / n;
    const dy = positions[3 * v + 1] - sums[4 * c + 1] / n;
    const dz = positions[3 * v + 2] - sums[4 * c + 2] / n;
    const d = dx * dx + dy * dy + dz * dz;
    if (d < bestDistance[c]) {
      bestDistance[c] = d;
      representative[c] = v;
    }
  }
  // Only clusters that a kept triangle uses become vertices of the copy.
  // A triangle's three clusters as one number, exact in a double below 2^53.
  if (clusters ** 3 >= 2 ** 53) throw new Error(`reduceMesh: ${clusters} clusters are more than a triangle key can hold`);
  const kept: number[] = [];
  const seen = new Set<number>();
  for (let f = 0; f < faces.length; f += 3) {
    const a = clusterOf[faces[f]];
    const b = clusterOf[faces[f + 1]];
    const c = clusterOf[faces[f + 2]];
    if (a === b || b === c || a === c) continue;
    // A cluster's vertex can lie across its neighbours: drop a triangle that then faces away.
    if (facing(positions, faces[f], faces[f + 1], faces[f + 2], representative[a], representative[b], representative[c]) <= 0) continue;
    const lo = Math.min(a, b, c);
    const hi = Math.max(a, b, c);
    const mid = a + b + c - lo - hi;
    const key = (lo * clusters + mid) * clusters + hi;
    if (seen.has(key)) continue;
    seen.add(key);
    kept.push(a, b, c);
  }
  const index = new Int32Array(clusters).fill(-1);
  const vertices: number[] = [];
  const out = new Uint32Array(kept.length);
  for (let i = 0; i < kept.length; i++) {
    const c = kept[i];
    if (index[c] < 0) {
      index[c] = vertices.length;
      vertices.push(representative[c]);
    }
    out[i] = index[c];
  }
  return { cellSize, vertices: Uint32Array.from(vertices), faces: out };
}

/** The dot product of triangle (a, b, c)'s normal with that of (p, q, r), all of `positions`. */
function facing(positions: Float32Array, a: number, b: number, c: number, p: number, q: number, r: number): number {
  const normal = (i: number, j: number, k: number): [number, number, number] => {
    const ux = positions[3 * j] - positions[3 * i], uy = positions[3 * j + 1] - positions[3 * i + 1], uz = positions[3 * j + 2] - positions[3 * i + 2];
    const vx = positions[3 * k] - positions[3 * i], vy = positions[3 * k + 1] - positions[3 * i + 1], vz = positions[3 * k + 2] - positions[3 * i + 2];
    return [uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx];
  };
  const n = normal(a, b, c);
  const m = normal(p, q, r);
  return n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
}

/** `source` (itemSize values per vertex of the full mesh) at the copy's vertices, into `out`. */
export function gatherVertices(source: Float32Array, vertices: Uint32Array, out: Float32Array, itemSize = 3): Float32Array {
  for (let i = 0; i < vertices.length; i++) {
    const from = itemSize * vertices[i];
    for (let k = 0; k < itemSize; k++) out[itemSize * i + k] = source[from + k];
  }
  return out;
}

/** Of copies ordered finest first, the coarsest whose cell spans at most `maxCellPixels` on
 * screen at `distance` metres from a perspective camera of vertical field of view `fovDegrees`
 * drawing `viewportPixels` device pixels high; the finest (index 0, the full mesh) when none is
 * that small. */
export function chooseDetail(cellSizes: readonly number[], distance: number, fovDegrees: number, viewportPixels: number,
  maxCellPixels: number): number {
  const metresPerPixel = (2 * Math.max(distance, 1e-6) * Math.tan((fovDegrees * Math.PI) / 360)) / Math.max(1, viewportPixels);
  let choice = 0;
  for (let i = 1; i < cellSizes.length; i++) {
    if (cellSizes[i] / metresPerPixel <= maxCellPixels) choice = i;
  }
  return choice;
}
